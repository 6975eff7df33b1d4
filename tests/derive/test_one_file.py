"""A new model is one file (issue 34, "one file, true"): what its tests and tools need comes from
its declaration or the manifest, and what it lacks is said once, in one line."""
import re

import pytest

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


def test_every_option_a_model_without_a_gait_lacks_is_named_in_one_error(monkeypatch):
    """A declaration with no Gait has no default for any of the gait's options: simulate names them
    all in one line (issue 34: one a run took nine runs to learn them)."""
    from zmpkit import runtime
    from zmpkit.runtime import rollout_options, walk
    manifest = runtime.manifest()
    name = next(n for n, e in manifest["models"].items() if (e["rollout"] or {}).get("kind") == "leg")
    gait = manifest["models"][name]["gait"]
    compiled = rollout_options.defaults(name)
    # as a declaration without a Gait compiles: NAME_defaults leaves the gait's options NaN (None here)
    monkeypatch.setattr(rollout_options, "defaults", lambda n: {k: None if k in gait else v for k, v in compiled.items()})
    given = {"v_ref": gait["v_ref"], "k_px": gait["k_px"]}
    with pytest.raises(ValueError) as info:
        walk.walk_options(name, **given)
    lacking = [o["name"] for o in walk.option_table(name) if o["name"] in set(gait) - set(given)]  # the table's order
    assert len(lacking) >= 8 and str(info.value) == f"{name}: options {', '.join(map(repr, lacking))} have no default: give them"
    with pytest.raises(ValueError, match=rf"^{name}: option 'k_vy' has no default: give it$"):
        walk.walk_options(name, **{k: v for k, v in gait.items() if k != "k_vy"})
    assert walk.walk_options(name, **gait)["k_vy"] == gait["k_vy"]


def _render_progress(declared, names):
    """render's progress lines for ``names`` among ``declared`` declarations, through render's own loop
    (the derivations stubbed: only the report is tested)."""
    from zmpkit.derive.codegen import generate
    lines = []
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(generate, "geometries", lambda: declared)
        mp.setattr(generate, "render_models", lambda names: [(n, ({}, {}, 3, 0.5)) for n in names])
        mp.setattr(generate, "render_shared", lambda entries: {"manifest.json": "{}"})
        mp.setattr(generate, "seal_manifest", lambda files: files)
        generate.render(names, progress=lines.append)
    return lines


def test_regenerate_says_which_optional_parts_a_leg_lacks_and_what_each_costs():
    """A leg declared with only the required fields derives; render's progress names each optional
    part it lacks (Gait, joints, sample) and its cost, one line each; a full declaration, none (nor
    does a single-link telescopic leg without joints, or a coordinate whose limits serve as its sample)."""
    from zmpkit.derive import Coordinate, LegGeometry, Parameter, geometries

    a, b, l, m, g = sp.symbols("a b l m g", positive=True)
    bare = LegGeometry(name="bare_leg", coordinates=(Coordinate(a, "rad", limits=(0.1, 0.9)), Coordinate(b, "rad")),
                       parameters=(Parameter(m, "kg", 1.0), Parameter(l, "m", 0.1), Parameter(g, "m/s^2", 9.81)),
                       trunk=(l * (sp.sin(a) + sp.sin(b)), l * (sp.cos(a) + sp.cos(b))), mass=m, gravity=g)
    lines = _render_progress({"bare_leg": bare, **geometries()}, ["bare_leg", "articulated"])
    assert lines[1:4] == [
        "    bare_leg: no Gait: no walk at the defaults: zmpkit simulate needs every walking option given (it names them)",
        "    bare_leg: no joints: one segment from ankle to trunk for 2 angles: the animation is one stick, and "
        "there is no MuJoCo export",
        "    bare_leg: no sample or limits of b: the tests sample [-1, 1], through any singular pose there (a straight knee)"]
    assert lines[0].startswith("  bare_leg") and lines[4].startswith("  articulated") and len(lines) == 5


def test_regenerate_says_which_optional_parts_a_biped_or_the_point_mass_lacks_and_what_each_costs():
    """The report of every kind: a biped without its Gait, the joints of either leg or its samples is
    told each, as a leg is (a leg's joints per leg: stance ankle to trunk, trunk to swing foot); the
    point mass, each entry of its gait that one of its rollout's options needs. A shipped biped with
    two angles a leg, and the shipped point mass, lack none."""
    import dataclasses

    from zmpkit.derive import geometries

    shipped = geometries()
    kind = {n: g.derive().rollout for n, g in shipped.items()}  # each system's kind: constructors only

    def angles(coordinates):
        return sum(c.unit == "rad" for c in coordinates)
    biped = next(g for n, g in sorted(shipped.items())
                 if kind[n] == "biped" and angles(g.stance) > 1 and angles(g.swing) > 1)
    point = next(g for n, g in sorted(shipped.items()) if kind[n] == "point_mass")
    bare = lambda group: tuple(dataclasses.replace(c, sample=None, limits=None) for c in group)  # noqa: E731
    bare_biped = dataclasses.replace(biped, name="bare_biped", gait=None, joints=(), swing_joints=(),
                                     stance=bare(biped.stance), swing=bare(biped.swing))
    bare_point = dataclasses.replace(point, name="bare_point", gait=dict(law="velocity", v_ref=0.3))
    declared = {**shipped, "bare_biped": bare_biped, "bare_point": bare_point}
    lines = _render_progress(declared, ["bare_biped", biped.name, "bare_point", point.name])
    unsampled = ", ".join(c.name for c in bare_biped.coordinates)
    reported = [line.strip() for line in lines if line.startswith("    ")]
    assert reported == [
        "bare_biped: no Gait: no walk at the defaults: zmpkit simulate needs every walking option given (it names them)",
        "bare_biped: no joints: one segment from the stance ankle to the trunk for 2 angles: the animation is one "
        "stick, and there is no MuJoCo export",
        "bare_biped: no swing_joints: one segment from the trunk to the swing foot for 2 angles: the animation is "
        "one stick, and there is no MuJoCo export",
        f"bare_biped: no sample or limits of {unsampled}: the tests sample [-1, 1], through any singular pose there "
        "(a straight knee)",
        "bare_point: no gait entries x_ref, h_ref, duration, y0: no run at the defaults: zmpkit simulate needs each "
        "given (it names them)"]
    assert [line.split()[0] for line in lines if not line.startswith("    ")] == [
        "bare_biped", biped.name, "bare_point", point.name]


def _checkout(tmp_path):
    (tmp_path / "derive" / "models").mkdir(parents=True)
    (tmp_path / "derive" / "__init__.py").write_text("")
    (tmp_path / "pyproject.toml").write_text('[project]\nname = "zmpkit"\n')
    return tmp_path


def test_zmpkit_new_writes_a_declaration_with_every_optional_part_and_refuses_to_overwrite_or_a_bad_name(
        tmp_path, capsys):
    import ast
    from zmpkit.runtime import cli
    root = _checkout(tmp_path)
    assert cli.main(["new", "knee_leg", "--root", str(root)]) == 0
    path = root / "derive" / "models" / "knee_leg.py"
    assert capsys.readouterr().out.startswith(f"wrote {path}")
    text = path.read_text()
    call = next(n for n in ast.walk(ast.parse(text)) if isinstance(n, ast.Call) and getattr(n.func, "id", "") == "LegGeometry")
    fields = {k.arg for k in call.keywords}
    assert {"joints", "ankle_height", "gait", "section", "description", "equations"} <= fields
    coordinates = [n for n in ast.walk(call) if isinstance(n, ast.Call) and getattr(n.func, "id", "") == "Coordinate"]
    assert 'name="knee_leg"' in text and coordinates
    assert all({"sample", "note", "limits"} <= {k.arg for k in c.keywords} for c in coordinates)
    gait = next(n for n in ast.walk(call) if isinstance(n, ast.Call) and getattr(n.func, "id", "") == "Gait")
    from zmpkit.derive.geometry import GAIT_FIELDS
    assert sorted(k.arg for k in gait.keywords) == sorted(GAIT_FIELDS)
    path.write_text("kept")
    assert cli.main(["new", "knee_leg", "--root", str(root)]) == 2
    assert path.read_text() == "kept"
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"zmpkit new: error: {path} exists: not overwritten (choose another name, or remove it first)"]
    for bad in ("Knee", "2leg", "knee-leg", "class", ""):
        assert cli.main(["new", bad, "--root", str(root)]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith(f"zmpkit new: error: {bad!r} is not a model name"), err
    assert sorted(p.name for p in (root / "derive" / "models").iterdir()) == ["knee_leg.py"]
