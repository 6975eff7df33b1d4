"""A new model is one file (issue 34, "one file, true"): what its tests and tools need comes from
its declaration or the manifest, and what it lacks is said once, in one line."""
import re

import sympy as sp

from zmpkit.derive.codegen import c_emit
from zmpkit.derive.spec import Port, Spec


def test_a_subexpression_only_a_sin_or_cos_argument_uses_is_not_declared_in_the_typed_c():
    """A relative angle (the thigh's phi + kappa) is a shared subexpression whose only use is as
    the argument of sin and cos: those calls are computed from the inputs (zk_t), so declaring it
    too was an unused variable, which -Werror refuses (the trap of issue 34: unequal.c:1372)."""
    phi, kappa, m = sp.symbols("phi kappa m", real=True)
    thigh = phi + kappa
    out = (m * sp.sin(thigh) * sp.cos(thigh) + m * sp.sin(thigh) ** 2, m * sp.cos(thigh) + sp.sin(phi))
    spec = Spec("f", (Port("q", (phi, kappa)), Port("p", (m,))), (Port("out", out),), "", "")
    body = c_emit.function_body(spec)
    assert "ZK_SIN(q[1] + q[0])" in body["trig"]  # the call computed from the inputs
    declared = [re.match(r"const zk_real (\w+) =", line).group(1) for line in body["locals"]]
    later = body["locals"] + body["assignments"]
    for i, name in enumerate(declared):
        assert any(re.search(rf"\b{name}\b", line) for line in later[i + 1:]), f"{name} is never read: {body}"
    assert declared, body
