"""The compiled biped rollout against an independent Python rollout over the same compiled calls
(tests/support/reference_biped.py, written from issue 9's specification and the manifest), sample by sample:
every record column, the event, the step and the time it ends at.

The two differ only by rounding: the Python binding calls the typed C kernels, the rollout the CasADi
C of the same expressions. Achieved over these runs: at most 5.2e-12 of a column's largest value (vy
of prismatic_biped at steps=2; the slip run 3.3e-12); the bound is 1e-10, ~20x that. (The paper's
massless law at its default gait is left out: between its 150th and 300th sample its estimate of the stance
accelerations by difference quotients amplifies a rounding difference tenfold every 10 samples, to
2 % of a column, so that stretch of it is rounding, in either rollout.)"""
import numpy as np
import pytest

from support import reference_biped
from zmpkit.runtime import walk

REL_TOL = 1e-10

RUNS = [
    ("articulated_biped", {"steps": 2}, None),
    ("prismatic_biped", {"steps": 2}, None),
    # non-default options: the sole margin, the clearance, joint friction in the plant
    ("articulated_biped", {"steps": 2, "margin": 0.005, "clearance": 0.03, "viscous": 0.002, "coulomb": 0.01}, None),
    # (no Coulomb friction here: the prismatic leg's length rate starts at zero and chatters through
    # it, where a rounding difference flips the friction's sign)
    ("prismatic_biped", {"steps": 2, "margin": 0.005, "clearance": 0.03, "viscous": [0.002, 0.01, 0.002, 0.01]}, None),
    # runs ending in an event: the controller's parameters differ from the plant's; the paper's law
    ("articulated_biped", {"controller_params": {"m_link": 0.12}}, "scuff"),
    ("prismatic_biped", {"controller_params": {"m_leg": 0.1}}, "scuff"),
    ("articulated_biped", {"controller": "massless", "margin": 0.01, "controller_params": {"m_link": 0.1}}, "scuff"),
    ("prismatic_biped", {"controller": "massless"}, "tip"),
    ("articulated_biped", {"mu": 0.1}, "slip"),
]


@pytest.mark.parametrize("name, options, expected", RUNS, ids=[f"{n}-{i}" for i, (n, _, _) in enumerate(RUNS)])
def test_compiled_rollout_equals_the_python_reference(name, options, expected):
    r = walk.simulate(name, **options)
    columns, event, at = reference_biped.rollout(name, r.options)
    assert (r.event[0] if r.event else "none") == event == (expected or "none")
    assert (r.event[1] if r.event else None) == at
    assert r.steps == int(np.sum(columns["stepped"]))
    assert set(columns) == set(r.columns) == set(walk.record_names(name))
    assert len(columns["t"]) == len(r.t)
    for key, compiled in r.columns.items():
        compiled = np.asarray(compiled, dtype=float)
        scale = max(np.max(np.abs(compiled)), 1e-300)
        error = np.max(np.abs(compiled - columns[key])) / scale
        assert error <= REL_TOL, f"{key}: {error:.2e} of its largest value {scale:.3g}"


def test_reference_refuses_an_unreachable_start():
    """The reference is a rollout of its own, not a replay: a start out of reach is its error."""
    options = walk.simulate("articulated_biped", steps=1).options
    with pytest.raises(ValueError, match="no initial support posture"):
        reference_biped.rollout("articulated_biped", {**options, "y0": 0.5})
