"""The code generation, run in this process (as `zmpkit regenerate` runs it in a child process,
which the mutation tool's coverage does not see): the C and headers of the quick models, every
shared wrapper and the sealed manifest are rendered here byte for byte as generated/ holds them.
(test_regenerate.py proves the same of the whole tree through the CLI, in minutes.) One test, not
one per model: mutmut runs, for a mutant, the tests that first called its function, and a shared
fixture is called by the first test only."""
import json
import re

import pytest
import sympy as sp

from zmpkit.derive.codegen import generate
from zmpkit.derive.codegen.functions import all_specs
from zmpkit import derive, runtime

from support import kinds
from support.paths import GENERATED



def _manifest():
    return json.loads((GENERATED / "manifest.json").read_text())
QUICK = ["point_mass", "prismatic", "articulated"]  # 1-5 s each; the bipeds take 20-30 s


def test_the_quick_models_shared_wrappers_and_manifest_are_rendered_as_generated():
    """Rendering the quick models, the shared wrappers and the sealed manifest here reproduces generated/ byte for
    byte."""
    manifest = _manifest()
    files = {name: (GENERATED / name).read_text() for name in manifest["sources"]}
    entries = dict(manifest["models"])
    for name in QUICK:
        sources, entries[name] = generate.render_model(next(all_specs([name])))
        assert sorted(sources) == [f"{name}.c", f"{name}.h"]
        for file, text in sources.items():
            assert text == files[file], f"generated/{file} differs from its rendering here"
    assert json.loads(json.dumps(entries)) == manifest["models"]  # the quick models' entries, rederived
    shared = generate.render_shared(entries)
    for file, text in shared.items():
        if file != "manifest.json":
            assert text == files[file], f"generated/{file} differs from its rendering here"
    assert generate.seal_manifest({**files, **shared})["manifest.json"] == (GENERATED / "manifest.json").read_text()


def test_render_rederives_the_models_named_in_workers_and_keeps_the_others_entries(monkeypatch):
    """generate.render (what zmpkit regenerate --model writes, before the kept files are added): the
    named models rendered, in forked workers or in this process, as generated/ holds them, the
    others' manifest entries as they were, and one progress line per model in the order named."""
    manifest = _manifest()
    for cores in (2, 1):
        monkeypatch.setattr(generate.os, "cpu_count", lambda: cores)
        progress = []
        files = generate.render(["prismatic", "point_mass"], previous=manifest, progress=progress.append)
        assert sorted(files) == sorted(["prismatic.c", "prismatic.h", "point_mass.c", "point_mass.h",
                                        *generate.render_shared(manifest["models"])])
        for name, text in files.items():
            if name != "manifest.json":
                assert text == (GENERATED / name).read_text(), name
        assert json.loads(files["manifest.json"])["models"] == manifest["models"]
        assert [line.split()[0] for line in progress] == ["prismatic", "point_mass"]
        assert all(re.fullmatch(r"  \S+ +\d+ functions derived and generated +\d+\.\d\d s", line) for line in progress)


def test_render_takes_the_entries_of_the_models_it_renders_and_the_manifests_of_the_others(monkeypatch):
    """With no manifest (a full run), or one without models, every entry is of a model rendered."""
    monkeypatch.setattr(generate, "render_models",
                        lambda names: iter([(n, ({f"{n}.c": "x"}, {"e": n}, 3, 0.5)) for n in names]))
    seen = []
    monkeypatch.setattr(generate, "render_shared", lambda entries: seen.append(dict(entries)) or {})
    monkeypatch.setattr(generate, "seal_manifest", lambda files: files)
    assert generate.render(["a", "b"], previous=None, progress=None) == {"a.c": "x", "b.c": "x"}
    assert seen == [{"a": {"e": "a"}, "b": {"e": "b"}}]
    generate.render(["a"], previous={"models": {"old": 1, "a": 0}}, progress=None)
    assert seen[-1] == {"old": 1, "a": {"e": "a"}}
    generate.render(["a"], previous={}, progress=None)
    assert seen[-1] == {"a": {"e": "a"}}


def test_a_rendered_model_reports_its_function_count_and_the_seconds_it_took():
    """A rendered model reports its own sources, its function count and a duration in seconds, not a clock reading."""
    sources, entry, count, seconds = generate.render_timed("point_mass")
    assert sorted(sources) == ["point_mass.c", "point_mass.h"] and count == len(entry["functions"]) == 5
    assert 0 <= seconds < 60  # a duration, not a clock reading


@pytest.mark.parametrize("name", sorted(_manifest()["models"]))
def test_every_models_declaration_and_derivation_are_the_manifests(name):
    """What the manifest says of a model, but for its code, is what declaring and deriving it gives
    now: the bipeds too (their C takes 20-30 s to render; this takes about a second). Each
    function's ``derivation`` digest is of its derived expressions, so any change to what the
    derivation gives shows here."""
    spec, entry = next(all_specs([name])), _manifest()["models"][name]
    assert (spec.section, f"{spec.name}.h") == (entry["section"], entry["header"])
    assert [tuple(c) for c in spec.coordinates] == [
        (c["name"], c["unit"], tuple(c["limits"]) if c["limits"] else None, c["note"], c["force"])
        for c in entry["coordinates"]]
    assert [tuple(p) for p in spec.parameters] == [
        (p["name"], p["unit"], p["value"], p["note"], p["bound"]) for p in entry["parameters"]]
    assert json.loads(json.dumps(spec.gait)) == entry["gait"]
    assert json.loads(json.dumps(spec.mjcf)) == entry["mjcf"]
    assert [(f.name, f.doc, f.equations, f.digest) for f in spec.functions] == [
        (f["symbol"], f["doc"], f["equations"], f["derivation"]) for f in entry["functions"]]
    assert [[port.name for port in f.inputs] for f in spec.functions] == [
        [port["name"] for port in f["inputs"]] for f in entry["functions"]]


# --- What only the bipeds' expressions reach (sqrt, Piecewise, functions too big to expand, a
# parameter-sized option), on small cases here: the bipeds' rendering takes 20-30 s.

def test_sqrt_and_piecewise_translate_to_casadi_as_sympy_evaluates_them():
    """The Translator's sqrt and Piecewise (first true condition wins; the last branch is the
    otherwise) against SymPy's own numbers, at every branch and on each boundary."""
    import casadi as ca
    import numpy as np
    import sympy as sp

    from zmpkit.derive.codegen.to_casadi import Translator, UnsupportedNode

    x, y = sp.symbols("x y", real=True)
    exprs = [sp.sqrt(x**2 + y**2),
             sp.Piecewise((-x, x < -1), (x**2 * y, x <= 1), (sp.sqrt(x + 2) + y, True)),
             sp.Max(x, y) * sp.sqrt(1 + sp.Piecewise((y, x >= 0), (0, True)) ** 2)]
    sx, sy = ca.SX.sym("x"), ca.SX.sym("y")
    tr = Translator({x: sx, y: sy})
    f = ca.Function("f", [sx, sy], [ca.vertcat(*[tr(e) for e in exprs])])
    ref = sp.lambdify((x, y), exprs, "numpy")
    for xv, yv in [(-2.0, 0.5), (-1.0, 0.3), (-0.5, -1.2), (0.0, 2.0), (1.0, -0.7), (3.5, 0.25)]:
        # achieved: equal to the last bit or 1 ulp (same operations in double)
        np.testing.assert_allclose(np.array(f(xv, yv)).ravel(), ref(xv, yv), rtol=1e-14, atol=0)
    with pytest.raises(UnsupportedNode, match="Piecewise without an otherwise branch"):
        Translator({x: sx})(sp.Piecewise((x, x < 0)))


def test_each_power_and_constant_translates_to_its_own_casadi_operation():
    """A square root is sqrt, x**-1 a division, a positive integer power constpow, any other power
    pow (a cube root too); pi and E their values; x > y a comparison; a symbol with no input is named, and a node with no translation by
    its type."""
    import casadi as ca
    import sympy as sp

    from zmpkit.derive.codegen.to_casadi import Translator, UnsupportedNode

    x, y = sp.symbols("x y", real=True)
    sx, sy = ca.SX.sym("x"), ca.SX.sym("y")
    tr = Translator({x: sx, y: sy})
    assert [str(tr(e)) for e in (sp.sqrt(x), 1 / x, x**3, x**-2, x**y)] == [
        "sqrt(x)", "(1./x)", "(x*sq(x))", "(1./sq(x))", "pow(x,y)"]
    exprs = (x**sp.Float(0.3), sp.pi * x, sp.E + y, sp.cbrt(x), sp.Piecewise((x, x > y), (y, True)))
    f = ca.Function("f", [sx, sy], [ca.vertcat(*[tr(e) for e in exprs])])
    assert [float(v) for v in f(1.7, 0.4).full().ravel()] == [1.7**0.3, 3.141592653589793 * 1.7, 2.718281828459045 + 0.4,
                                                              1.7**(1 / 3), 1.7]
    assert float(f(0.2, 0.4)[4]) == 0.4  # x > y false: the otherwise branch
    with pytest.raises(UnsupportedNode, match=r"^free symbol z has no CasADi input$"):
        tr(x + sp.Symbol("z"))
    with pytest.raises(UnsupportedNode, match=r"^no CasADi translation for SymPy node gamma: gamma\(x\)$"):
        tr(sp.gamma(x) + 1)


def test_a_parameter_sized_option_gets_the_model_s_parameter_count():
    """Every model's rollout layout, laid out from its coordinate and parameter counts, is the one
    in generated/manifest.json that its C was compiled against: a biped's p_ctl (the controller's
    parameters) has one slot per parameter, so its n_opt differs with the model's parameters."""
    from zmpkit.derive.codegen import layouts

    manifest = _manifest()
    for name, entry in manifest["models"].items():
        n, n_p = len(entry["coordinates"]), len(entry["parameters"])
        layout = layouts.model_layout(entry["rollout"]["kind"], n, n_p)
        assert layout == entry["rollout"], name
        packed = {o["name"]: o for o in layout["options"]}
        if "p_ctl" in packed:
            assert packed["p_ctl"]["size"] == n_p > 0
        assert sum(o["size"] for o in layout["options"]) == layout["n_opt"]
    bipeds = [e for e in manifest["models"].values() if e["rollout"]["kind"] == "biped"]
    assert len({len(e["parameters"]) for e in bipeds}) == 2  # the two bipeds: 5 and 4 parameters


def test_offsets_lay_the_packed_options_and_the_columns_end_to_end_sized_1_n_or_n_p():
    """offsets lays the packed options and columns end to end, sizing each 1, n, n_p or its literal size, and skips
    unpacked ones."""
    from zmpkit.derive.codegen.layouts import Column, Option, offsets
    items = [Option("a", ""), Option("skip", "", packed=False), Column("q", "", size="n"), Option("p", "", size="n_p"),
             Column("b", "", size=2)]
    assert offsets(items, 3, 5) == ([{"name": "a", "offset": 0, "size": 1}, {"name": "q", "offset": 1, "size": 3},
                                     {"name": "p", "offset": 4, "size": 5}, {"name": "b", "offset": 9, "size": 2}], 11)
    assert offsets([], 3, 5) == ([], 0)


def test_a_function_too_big_to_expand_keeps_its_derived_form_among_the_candidates():
    """Past MAX_NODES tree nodes (the bipeds' LDL^T factors), candidates() offers the derived form
    shared by cse and as it is, the latter named "normal form" as for every function (what
    benchmarks/compact_forms.py prints); the chosen form computes the outputs exactly."""
    import sympy as sp

    from zmpkit.derive.codegen import compact

    x, y = sp.symbols("x y", real=True)
    e = x
    for _ in range(10):  # a deep graph of shared subtrees: 8185 tree nodes, 52 distinct
        e = sp.sin(e) * y + sp.cos(e) * x
    outputs = [e, e * x]
    assert compact.tree_nodes(outputs, compact.MAX_NODES) > compact.MAX_NODES
    forms = compact.candidates(outputs)
    assert sorted(forms) == ["normal form", "normal form, shared"]
    assert forms["normal form"] == ([], outputs)
    replacements, shared = forms["normal form, shared"]
    assert replacements and [s.subs(list(reversed(replacements))) for s in shared] == outputs
    small = compact.candidates([sp.sin(x) * y])
    assert "normal form" in small and small["normal form"] == ([], [sp.sin(x) * y])
    chosen = compact.compact_function(outputs)
    assert [s.subs(list(reversed(chosen[0]))) for s in chosen[1]] == outputs


def _typed_c(expr, symbols):
    """The typed C that function_body writes for ``expr``, its one output, read from the input port ``q``
    holding ``symbols``."""
    from zmpkit.derive.codegen import c_emit
    (line,) = c_emit.function_body(_spec(("q", symbols), ("out", (expr,))), ([], [expr]))["assignments"]
    return line.removeprefix("out[0] = ").removesuffix(";")


def test_pi_e_and_every_other_number_symbol_is_a_zk_real_literal_in_the_typed_c():
    """Not C's M_PI or M_E (not C99), nor a `const double E = ...;` declared ahead of the
    expression (C99CodePrinter's way with a constant it has no macro for); and what C cannot
    write is refused (strict), not printed as a comment."""
    import sympy as sp

    x = sp.Symbol("x", real=True)
    assert _typed_c(sp.pi * x, (x,)) == "ZK_C(3.141592653589793)*q[0]"
    for constant in (sp.E, sp.GoldenRatio, sp.EulerGamma, sp.Catalan, sp.TribonacciConstant):
        assert _typed_c(constant, (x,)) == f"ZK_C({float(constant)!r})"
    with pytest.raises(sp.printing.codeprinter.PrintMethodNotImplementedError):
        _typed_c(sp.Integral(x, x), (x,))


def test_each_power_has_its_typed_c_and_any_other_is_refused_naming_it():
    """A square root is ZK_SQRT; a whole power a product of its base (in parentheses), a negative one
    1 over that; a cube root has no typed C: EmitError names it."""
    import sympy as sp

    from zmpkit.derive.codegen import c_emit
    x, y = sp.symbols("x y", real=True)
    assert _typed_c(sp.sqrt(x + y), (x, y)) == "ZK_SQRT(q[0] + q[1])"
    assert _typed_c(x**3, (x, y)) == "(q[0]*q[0]*q[0])"
    assert _typed_c((x + y)**2, (x, y)) == "((q[0] + q[1])*(q[0] + q[1]))"
    assert _typed_c(1 / (x + y)**2, (x, y)) == "(ZK_C(1.0)/(((q[0] + q[1])*(q[0] + q[1]))))"
    with pytest.raises(c_emit.EmitError, match=r"^no typed C for the power x\*\*\(1/3\)$"):
        _typed_c(x**sp.Rational(1, 3), (x, y))
    for power in (x**y, x**sp.Rational(-1, 2)):  # a symbolic exponent, a negative root
        with pytest.raises(c_emit.EmitError, match=r"^no typed C for the power "):
            _typed_c(power, (x, y))
    assert _typed_c(sp.tan(x), (x, y)) == "ZK_TAN(q[0])"
    with pytest.raises(c_emit.EmitError, match=r"^no typed C for the function atan2 in atan2\(x, y\)$"):
        _typed_c(sp.atan2(x, y), (x, y))


def test_a_sin_or_cos_of_a_state_angle_is_read_from_the_state_trig_array_and_no_other():
    """A sin or cos of a state angle is read from its own slot of the state trig array, and any other trig call is not."""
    import sympy as sp

    from zmpkit.derive.codegen import c_emit
    x, y = sp.symbols("x y", real=True)
    outputs = (sp.sin(x), sp.cos(x), sp.sin(x + y), sp.cos(y))
    spec = _spec(("q", (x, y)), ("out", outputs))
    body = c_emit.function_body(spec, ([], list(outputs)), angles={x: (4, 5)})  # sc[4] = sin(x), sc[5] = cos(x)
    assert body["trig"] == ["ZK_SIN(q[0])", "ZK_COS(q[0])", "ZK_SIN(q[0] + q[1])", "ZK_COS(q[1])"]
    assert body["trig_at"] == [f"{c_emit.STATE_TRIG}[4]", f"{c_emit.STATE_TRIG}[5]", *body["trig"][2:]]
    assert c_emit.function_body(spec, ([], list(outputs)))["trig_at"] == body["trig"]  # no angles: none read


def test_form_counts_counts_a_forms_arithmetic_and_trig():
    """x y + sin x and 2 cos x: a product, a sum and a doubling; sin and cos of one angle, one call
    (the sin/cos pair), as benchmarks/compact_forms.py reports them."""
    import sympy as sp

    from zmpkit.derive.codegen import compact
    x, y = sp.symbols("x y", real=True)
    form = compact.compact_function([x * y + sp.sin(x), 2 * sp.cos(x)])
    counts = compact.form_counts(form)
    assert (counts["arithmetic"], counts["trig"], counts["trig_calls"]) == (3, 2, 1)


def test_render_models_farms_the_models_out_largest_first_and_renders_a_failed_one_here(monkeypatch):
    """With 2 cores: a pool of min(models, cores) forked workers, the models submitted by their
    number of coordinates (most first), the results yielded in the order named, a model whose
    worker failed rendered again in this process, the pool shut down with its futures cancelled.
    With 1 core (or a count os.cpu_count cannot tell), or one model, all in this process."""
    import concurrent.futures
    from types import SimpleNamespace

    pools, calls = [], []

    class Pool:
        def __init__(self, jobs, mp_context):
            self.jobs, self.method, self.submitted, self.cancelled = jobs, mp_context.get_start_method(), [], None
            pools.append(self)

        def submit(self, fn, name):
            self.submitted.append(name)
            future = concurrent.futures.Future()
            try:
                future.set_result(fn(name, worker=True))
            except Exception as exc:  # noqa: BLE001
                future.set_exception(exc)
            return future

        def shutdown(self, cancel_futures):
            self.cancelled = cancel_futures

    def rendered(name, worker=False):
        calls.append((name, worker))
        if name == "bad" and worker:
            raise RuntimeError("the worker died")
        return f"{name} by {'a worker' if worker else 'this process'}"
    declared = {n: SimpleNamespace(coordinates=(0,) * k) for n, k in (("a", 1), ("bad", 3), ("c", 2))}
    monkeypatch.setattr(generate, "ProcessPoolExecutor", Pool)
    monkeypatch.setattr(generate, "render_timed", rendered)
    monkeypatch.setattr(generate, "geometries", lambda: declared)
    monkeypatch.setattr(generate.os, "cpu_count", lambda: 2)
    contexts, get_context = [], generate.multiprocessing.get_context
    # forked by name, not the platform's default (spawn on macOS: fresh interpreters, other modules)
    monkeypatch.setattr(generate.multiprocessing, "get_context", lambda method=None: contexts.append(method)
                        or get_context(method))
    assert list(generate.render_models(["a", "bad", "c"])) == [
        ("a", "a by a worker"), ("bad", "bad by this process"), ("c", "c by a worker")]
    ((pool,),) = [pools]
    assert (pool.jobs, pool.method, pool.submitted, pool.cancelled) == (2, "fork", ["bad", "c", "a"], True)
    assert contexts == ["fork"]
    assert calls[-1] == ("bad", False) and calls.count(("bad", False)) == 1
    pools.clear()
    calls.clear()
    for cores, names in ((1, ["a", "c"]), (None, ["a", "c"]), (4, ["a"])):  # None: os cannot tell
        monkeypatch.setattr(generate.os, "cpu_count", lambda: cores)
        assert [n for n, _ in generate.render_models(names)] == names
        assert not pools and all(not worker for _, worker in calls)


def _spec(inputs, outputs):
    """A Spec of one input port and one output port, each (name, symbols)."""
    from zmpkit.derive.spec import Port, Spec
    return Spec("f", (Port(*inputs),), (Port(*outputs),), "", "")


def test_function_body_refuses_port_names_that_repeat_or_are_the_batch_loops_own():
    """Port names that repeat or clash with the batch loop's own C names are refused in one message listing them."""
    import sympy as sp
    from zmpkit.derive.codegen import c_emit
    x = sp.Symbol("x")
    reserved = sorted(c_emit.RESERVED)
    for names in (("q", "q"), ("q", "n"), ("k", "out")):
        message = f"f: port names {list(names)} must differ, and differ from {reserved}, to be C parameters"
        with pytest.raises(c_emit.EmitError, match="^" + re.escape(message) + "$"):
            c_emit.function_body(_spec((names[0], (x,)), (names[1], (x + 1,))))


def test_function_body_writes_a_given_form_else_compacts_the_outputs_and_its_trig_is_in_the_inputs():
    """function_body writes a given form as it is, else compacts the outputs into locals, and writes its trig calls in
    the inputs alone."""
    import sympy as sp
    from zmpkit.derive.codegen import c_emit
    x, y = sp.symbols("x y")
    outputs = [sp.sin(x * y + 1) * (x * y + 1), sp.cos(x * y + 1) * (x * y + 1)]
    spec = _spec(("q", (x, y)), ("out", tuple(outputs)))
    trig = ["ZK_SIN(q[0]*q[1] + ZK_C(1.0))", "ZK_COS(q[0]*q[1] + ZK_C(1.0))"]
    # compacted: x*y + 1 is a local, and the trig calls of that local are written in q alone
    assert c_emit.function_body(spec) == {
        "trig": trig, "trig_at": trig, "locals": ["const zk_real zk_0 = q[0]*q[1] + ZK_C(1.0);"],
        "assignments": [f"out[{i}] = zk_0*{c_emit.TRIG_ARRAY}[{i}];" for i in range(2)]}
    assert c_emit.function_body(spec, ([], outputs)) == {
        "trig": trig, "trig_at": trig, "locals": [],
        "assignments": [f"out[{i}] = (q[0]*q[1] + ZK_C(1.0))*{c_emit.TRIG_ARRAY}[{i}];" for i in range(2)]}


def test_render_model_compacts_each_function_once_for_its_casadi_c_and_its_typed_c(monkeypatch):
    """The CasADi C and the typed C are written from one form a function (and compacting is the
    slow part of rendering): no path compacts a function again."""
    from zmpkit.derive.codegen import c_emit, compact
    spec = next(all_specs(["point_mass"]))
    calls, original = [], compact.compact_function

    def counted(exprs):
        calls.append(len(exprs))
        return original(exprs)
    for module in (generate, compact, c_emit):  # each module that calls it
        monkeypatch.setattr(module, "compact_function", counted)
    sources, _ = generate.render_model(spec)
    assert calls == [sum(p.size for p in f.outputs) for f in spec.functions]
    assert sorted(sources) == ["point_mass.c", "point_mass.h"]
    assert all(text == (GENERATED / file).read_text() for file, text in sources.items())


def test_a_casadi_function_with_no_form_given_is_compacted_from_its_outputs():
    """A CasADi function with no form given is built from its outputs, keeps its port names and evaluates them to
    1e-15."""
    import sympy as sp
    x, y = sp.symbols("x y")
    outputs = (sp.sin(x * y + 1) * (x * y + 1), sp.cos(x * y + 1) * (x * y + 1))
    f = generate.casadi_function(_spec(("q", (x, y)), ("out", outputs)))
    assert f.name_in() == ["q"] and f.name_out() == ["out"]
    value = [float(v) for v in f(q=[0.5, 3.0])["out"].full().ravel()]
    assert value == pytest.approx([float(e.subs({x: 0.5, y: 3.0})) for e in outputs], rel=1e-15)


def test_the_template_environment_refuses_a_name_its_context_does_not_hold():
    """The template environment fails on a name missing from its context instead of rendering it empty, and keeps the
    trailing newline."""
    import jinja2
    env = generate.template_environment()
    assert env.from_string("{{ a }}\n").render(a=1) == "1\n"  # and the trailing newline kept
    with pytest.raises(jinja2.UndefinedError, match="'b' is undefined"):
        env.from_string("{{ a }}{{ b }}").render(a=1)


def test_render_model_lays_out_the_rollout_for_the_models_coordinate_and_parameter_counts():
    """A stand-in biped of 2 coordinates and 3 parameters, one small function: its manifest entry's
    rollout is its kind's layout for those counts (the controller's parameters p_ctl, 3 slots)."""
    import sympy as sp
    from zmpkit.derive.codegen import layouts
    from zmpkit.derive.codegen.functions import ModelSpec
    from zmpkit.derive.spec import Port, Spec
    x, y, a, b, c = sp.symbols("x y a b c")
    f = Spec("toy_f", (Port("q", (x, y)), Port("p", (a, b, c))), (Port("out", (a * x + b * y * c,)),), "1", "a toy")
    spec = ModelSpec("toy", (("x", "rad", None, "", None), ("y", "m", (0.1, 0.2), "", None)),
                     tuple((s.name, "m", 1.0, "", "") for s in (a, b, c)), (f,), "", "biped", {}, {})
    sources, entry = generate.render_model(spec)
    assert sorted(sources) == ["toy.c", "toy.h"]
    assert entry["rollout"] == layouts.model_layout("biped", 2, 3)
    assert {o["name"]: o["size"] for o in entry["rollout"]["options"]}["p_ctl"] == 3


def test_all_specs_refuses_an_unknown_model_naming_the_known_ones():
    """An unknown model name is refused in one line naming every known model."""
    from zmpkit.derive import models
    with pytest.raises(ValueError, match="^" + re.escape(f"unknown model 'nope'; known models: {', '.join(models())}") + "$"):
        next(all_specs(["nope"]))
    assert "point_mass" in models() and "articulated" in models()


def test_a_gaitless_model_defaults_its_gaits_options_to_nan_and_its_defaults_function_says_so(monkeypatch):
    """default_options of a model that declares no gait (the articulated leg's entry without one): an
    option the gait would give is NaN, one per entry of its size (q_guess: one per coordinate); one
    that is a factor of another is not there (NAME_resolve computes it in C); the others keep their
    own default. Rendered, its
    NAME_defaults fills them in and returns ZK_EVENT_NOT_FINITE; with its gait it returns nothing
    early. An option sized by the parameters gets one value per parameter (none is a user's yet)."""
    import math

    from zmpkit.derive.codegen import layouts
    shipped = _manifest()["models"]["articulated"]
    gaitless = dict(shipped, gait={})
    values, full = generate.default_options("leg", gaitless), generate.default_options("leg", shipped)
    options = {o.name: o for o in layouts.KINDS["leg"]["options"]}
    assert values.keys() == full.keys()
    for name, vs in values.items():
        o = options[name]
        nan = o.default is None
        assert len(vs) == len(full[name]) == (2 if o.size == "n" else o.size)
        assert all(math.isnan(v) for v in vs) if nan else vs == full[name], name
    assert {"q_guess", "v_ref"} <= {n for n, vs in values.items() if math.isnan(vs[0])}
    assert not {n for n, o in options.items() if isinstance(o.default, tuple)} & values.keys()
    marker = "return ZK_EVENT_NOT_FINITE;  /* no gait declared"
    for entry, early in ((gaitless, True), (shipped, False)):
        c = generate.render_shared({"articulated": entry})["articulated_rollout.c"]
        body = c[c.index("int articulated_defaults("):]
        assert (marker in body[:body.index("\n}\n")]) is early
        opt0 = next(line for line in body.splitlines() if "opt0[" in line)
        packed = [v for o in entry["rollout"]["options"] for v in values.get(o["name"], ())]  # the C's opt vector
        expected = sum(map(math.isnan, packed)) if early else 0
        assert opt0.count("ZK_C(NAN)") == expected and (expected > 0) is early
        written = re.findall(r"ZK_C\(([^)]*)\)", opt0)  # every other default as its shortest exact literal
        assert [float(w) for w in written if w != "NAN"] and written[0] == repr(full["dt"][0]) == "0.001"
    w = layouts.Option("w", "a weight per parameter", kind="vector", default=0.5, size="n_p")
    monkeypatch.setitem(layouts.KINDS, "leg", dict(layouts.KINDS["leg"], options=(*options.values(), w)))
    assert generate.default_options("leg", shipped)["w"] == [0.5] * len(shipped["parameters"]) == [0.5] * 4


k = sp.Symbol("k", positive=True)


BIPED_FUNCTION_KEYS = {"inverse_dynamics": "dynamics", "forward_dynamics": "dynamics", "zmp": "zmp",
                       "ground_reaction": "zmp", "zmp_reaction": "zmp", "zmp_constraint": "constraint",
                       "control": "control"}


BIPED_FIXED_LABELS = {"massless_control": "29-30", "swing_path": "swing"}  # the rest: "kinematics"


@pytest.mark.parametrize("name", kinds.declared("biped"))
def test_each_generated_biped_function_names_the_equations_its_declaration_labels_or_none(name):
    """Each biped function carries the equation label its declaration gives it, or none when the declaration labels
    nothing."""
    import dataclasses

    from zmpkit.derive.biped import Biped

    biped = derive.model(name)

    def labels(system):
        return {spec.name.removeprefix(f"{name}_"): spec.equations for spec in system.functions()}
    fixed = {f: BIPED_FIXED_LABELS.get(f, "kinematics") for f in labels(biped) if f not in BIPED_FUNCTION_KEYS}
    assert labels(biped) == {**fixed, **{f: biped.geometry.equations[k] for f, k in BIPED_FUNCTION_KEYS.items()}}
    unlabelled = Biped(dataclasses.replace(biped.geometry, equations={}))
    assert labels(unlabelled) == {**fixed, **{f: "" for f in BIPED_FUNCTION_KEYS}}


def test_a_generated_functions_doc_names_its_equations_and_ports():
    """A generated function's Python doc names its equations and its ports with their sizes, leaving out the bound
    parameter vector."""
    m = runtime.load("articulated")
    for spec in runtime.manifest()["models"]["articulated"]["functions"]:
        doc = getattr(m, spec["name"]).__doc__
        ports = lambda group: ", ".join(f"{p['name']}[{p['size']}]" for p in group)  # noqa: E731
        assert doc.startswith(f"{spec['doc']} (eq {spec['equations']}): ({ports(spec['inputs'][:-1])}) -> "
                              f"{ports(spec['outputs'])}. "), spec["name"]
        assert f"{spec['inputs'][-1]['name']}[" not in doc  # p is bound, not an argument
