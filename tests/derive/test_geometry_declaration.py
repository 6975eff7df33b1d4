"""A wrongly declared geometry fails at declaration, naming the problem."""
import sys

import pytest
import sympy as sp

from zmpkit import derive
from zmpkit.derive import Coordinate, Gait, GeometryError, LegGeometry, Parameter

a, b = sp.symbols("a b", real=True)
m, l, g = sp.symbols("m l g", positive=True)
PARAMS = (Parameter(m, "kg", 1.0), Parameter(l, "m", 0.1), Parameter(g, "m/s^2", 9.81))


def declare(**overrides):
    spec = dict(name="test_leg", section="-", coordinates=(Coordinate(a, "rad"), Coordinate(b, "rad")),
                parameters=PARAMS, trunk=(l * (sp.sin(a) + sp.sin(b)), l * (sp.cos(a) + sp.cos(b))),
                mass=m, gravity=g, gait=Gait(v_ref=0.1, y_ref=0.15, step_length=0.05))
    spec.update(overrides)
    return LegGeometry(**spec)


def test_valid_declaration_derives():
    leg = derive.Leg(declare())
    assert leg.zmp_constraint.shape == (1, 2)


def test_a_leg_without_bodies_carries_its_mass_at_the_trunk_as_a_body_named_trunk():
    """The paper's massless legs: the one body is the trunk, a point mass where the trunk is (the
    MuJoCo chain and the manifest name it so); forces named tau1, tau2 unless declared."""
    geometry = declare()
    (body,) = geometry.bodies
    assert (body.name, body.mass, body.position) == ("trunk", m, tuple(geometry.trunk))
    assert [c.force for c in geometry.coordinates] == ["tau1", "tau2"]


def test_missing_coordinate():
    with pytest.raises(GeometryError, match=r"coordinate\(s\) \['b'\] do not appear"):
        declare(trunk=(l * sp.sin(a), l * sp.cos(a)))


def test_duplicate_name():
    with pytest.raises(GeometryError, match="duplicate symbol name"):
        declare(parameters=PARAMS + (Parameter(sp.Symbol("a"), "m", 1.0),))


def test_force_named_like_a_parameter():
    with pytest.raises(GeometryError, match=r"duplicate symbol name\(s\) \['m'\]"):
        declare(coordinates=(Coordinate(a, "rad", force="m"), Coordinate(b, "rad")))


def test_kinematics_not_expressions():
    with pytest.raises(GeometryError, match="trunk x must be a sympy expression"):
        declare(trunk=("l*sin(a)", l * sp.cos(b)))


def test_kinematics_with_undeclared_symbol():
    with pytest.raises(GeometryError, match=r"undeclared symbol\(s\) \['z'\]"):
        declare(trunk=(sp.Symbol("z") * sp.sin(a), l * sp.cos(b)))


def test_wrong_number_of_coordinates():
    with pytest.raises(GeometryError, match="exactly 2 coordinates"):
        declare(coordinates=(Coordinate(a, "rad"),), trunk=(l * sp.sin(a), l * sp.cos(a)))


def test_singular_kinematics():
    with pytest.raises(GeometryError, match="singular Jacobian"):
        declare(trunk=(l * sp.sin(a + b), l * sp.cos(a + b)))


def test_mass_must_be_a_parameter():
    with pytest.raises(GeometryError, match="mass"):
        declare(mass=sp.Symbol("M", positive=True))


def test_unknown_model_lists_known():
    with pytest.raises(ValueError, match="known models: .*articulated.*point_mass.*prismatic"):
        derive.model("hopper")


@pytest.mark.parametrize("field", ["trunk", "mass", "gravity", "coordinates", "parameters"])
def test_missing_required_field_is_named(field):
    with pytest.raises(GeometryError, match=f"missing required field '{field}'"):
        declare(**{field: None})


def test_optional_labels_default_to_derived():
    leg = derive.Leg(declare(section="", equations={}))
    assert {f.equations for f in leg.functions()} == {"kinematics", "derived"}
    assert all(label in ("", "21", "derived") for _, label, _ in leg.results())


def test_default_force_names_are_resolved_in_the_declaration():
    with pytest.raises(GeometryError, match=r"duplicate symbol name\(s\) \['tau1'\]"):
        declare(parameters=PARAMS + (Parameter(sp.Symbol("tau1", positive=True), "m", 1.0),))


def test_angles_are_what_the_declaration_says():
    """A coordinate in metres is not an angle even where sin/cos of it would be legal sympy; a
    biped's angles are its coordinates in rad as a leg's are."""
    leg = derive.Leg(declare())
    assert leg.ring.angles == (a, b)
    metres = derive.Leg(declare(coordinates=(Coordinate(a, "rad"), Coordinate(b, "m")),
                                trunk=(b * sp.sin(a), b * sp.cos(a))))
    assert metres.ring.angles == (a,)
    # a biped's too: the prismatic biped's leg lengths l, l_s are no angles
    assert [str(q) for q in derive.model("prismatic_biped").ring.angles] == ["theta", "theta_s"]
    assert [str(q) for q in derive.model("articulated_biped").ring.angles] == ["theta1", "theta2", "theta3", "theta4"]


def test_gait_fields_left_out_are_derived():
    """Gains from the derived closed loop: k_px = 9 y_ref / g, k_py = 400 c with c = m l here."""
    gait = derive.Leg(declare()).gait()
    assert gait["k_px"] == pytest.approx(9 * 0.15 / 9.81) and gait["k_vx"] == pytest.approx(6 * 0.15 / 9.81)
    assert gait["k_py"] == pytest.approx(400 * 1.0 * 0.1) and gait["k_vy"] == pytest.approx(28 * 1.0 * 0.1)
    assert gait["y_min"] == pytest.approx(0.6 * 0.15) and gait["q_guess"] == [0.0, 0.0]


def test_ankle_height_puts_the_zmp_on_the_ground():
    """With the ankle h above the sole, eq 21 takes moments about the ground point: the ZMP of a
    point mass moves by -h xdd / (ydd + g) against the ankle-plane formula."""
    h = sp.Symbol("h", positive=True)
    raised = derive.Leg(declare(parameters=PARAMS + (Parameter(h, "m", 0.02),), ankle_height=h))
    flat = derive.Leg(declare())
    x, y = flat.trunk
    xdd, ydd = flat.trunk_acceleration
    assert raised.ring.is_zero(raised.zmp_motion - (flat.zmp_motion - h * xdd / (ydd + g)))
    assert not raised.ring.is_zero(raised.zmp - flat.zmp)


def test_broken_declaration_file_is_named(tmp_path, monkeypatch):
    import importlib
    models = importlib.import_module("zmpkit.derive.models")
    bad = tmp_path / "broken_leg.py"
    bad.write_text("GEOMETRY = (\n")
    monkeypatch.setattr(models, "__path__", [str(tmp_path)])
    models.geometries.cache_clear()
    try:
        with pytest.raises(GeometryError, match=r"broken_leg.py:\d+: syntax error"):
            models.geometries()
        bad.write_text("X = 1\n")
        with pytest.raises(GeometryError, match=r"broken_leg.py:1: declares no GEOMETRY"):
            models.geometries()
        # an error raised deep in the file is placed at its innermost line in that file, and named
        monkeypatch.delitem(sys.modules, "zmpkit.derive.models.broken_leg")  # imported as X = 1
        bad.write_text("def inner():\n    raise ValueError('no mass')\ndef outer():\n    inner()\nouter()\n")
        with pytest.raises(GeometryError) as raised:
            models.geometries()
        assert str(raised.value) == f"{bad}:2: ValueError: no mass"
        assert (raised.value.filename, raised.value.lineno, raised.value.msg) == (str(bad), 2, "ValueError: no mass")
    finally:
        monkeypatch.undo()
        models.geometries.cache_clear()


# What a declaration file may not do while it is imported (derive/models/__init__.py): its source,
# the line named and the words of the error.
MISDEEDS = {
    "exits 0": ("import sys\nsys.exit(0)\n", 2, "SystemExit(0): exits while it is imported"),
    "exits bare": ("raise SystemExit\n", 1, "SystemExit(None): exits while it is imported"),
    "other BaseException": ("raise GeneratorExit('odd')\n", 1, "GeneratorExit: odd"),
    "prints": ("X = 1\nprint('hello')\n", 2, "writes to stdout ('hello')"),
    "warns": ("import warnings\nwarnings.warn('careful')\n", 2, "warns (UserWarning: careful)"),
    "writes a file, caught": ("try:\n    open({marker!r}, 'w')\nexcept OSError:\n    pass\n", 2,
                              "open {marker} to write"),
    "removes a file": ("import os\nos.remove({marker!r})\n", 2, "remove {marker}"),
    "starts a process": ("import subprocess\nsubprocess.run(['true'])\n", 2, "start a process (subprocess.Popen)"),
    "declares nothing": ("X = 1\n", 1, "declares no GEOMETRY"),
}


@pytest.mark.parametrize("misdeed", sorted(MISDEEDS))
def test_a_declaration_that_does_more_than_declare_is_named_with_its_line(tmp_path, monkeypatch, capfd, misdeed):
    """Issue 35, defect 3: the one rule for a declaration file. Anything it does besides declaring
    GEOMETRY (exiting, any BaseException but Ctrl-C, output, a write to the filesystem even if it
    catches the refusal, a process) is a GeometryError naming the file and line; the write is not
    made, the output not shown, and the file is not left imported (asked again, the same error)."""
    import importlib
    models = importlib.import_module("zmpkit.derive.models")
    marker = tmp_path / "marker"
    if misdeed == "removes a file":
        marker.write_text("kept")
    source, line, words = (part.format(marker=str(marker)) if isinstance(part, str) else part
                           for part in MISDEEDS[misdeed])
    declaration = tmp_path / "zz_misdeed.py"
    declaration.write_text(source)
    monkeypatch.setattr(models, "__path__", [str(tmp_path)])
    models.geometries.cache_clear()
    try:
        for _ in range(2 if misdeed != "declares nothing" else 1):
            with pytest.raises(GeometryError) as raised:
                models.geometries()
            assert str(raised.value).startswith(f"{declaration}:{line}: {words}"), str(raised.value)
            assert (raised.value.filename, raised.value.lineno) == (str(declaration), line)
            assert "zmpkit.derive.models.zz_misdeed" not in sys.modules or misdeed == "declares nothing"
        assert marker.exists() == (misdeed == "removes a file") and capfd.readouterr() == ("", "")
    finally:
        monkeypatch.undo()
        sys.modules.pop("zmpkit.derive.models.zz_misdeed", None)
        models.geometries.cache_clear()


def test_a_ctrl_c_while_a_declaration_is_imported_stays_a_ctrl_c(tmp_path, monkeypatch):
    import importlib
    models = importlib.import_module("zmpkit.derive.models")
    (tmp_path / "zz_interrupted.py").write_text("raise KeyboardInterrupt\n")
    monkeypatch.setattr(models, "__path__", [str(tmp_path)])
    models.geometries.cache_clear()
    try:
        with pytest.raises(KeyboardInterrupt):
            models.geometries()
        open(tmp_path / "after", "w").close()  # the hook is idle once no declaration is imported
        print("shown")
    finally:
        monkeypatch.undo()
        models.geometries.cache_clear()


def test_a_trig_function_of_a_parameter_derives():
    """cos of a parameter (a tilted link) is a symbol to the trig normal form, not a PolynomialError."""
    phi = sp.Symbol("phi", positive=True)
    leg = derive.Leg(declare(parameters=PARAMS + (Parameter(phi, "rad", 0.1),),
                             trunk=(l * (sp.sin(a) + sp.cos(phi) * sp.sin(b)), l * (sp.cos(a) + sp.cos(b)))))
    tau = leg.input_map.xreplace({leg.u: 1})
    assert leg.ring.is_zero(leg.zmp.xreplace(dict(zip(leg.torques, tau))) - leg.delta)


@pytest.mark.parametrize("unit, bound", [("kg", "positive"), ("m", "positive"), ("m/s^2", "positive"),
                                         ("kg m^2", "positive"), ("rad", ""), ("N m/rad", "")])
def test_a_parameter_of_a_mass_length_inertia_or_gravity_is_positive_unless_declared_otherwise(unit, bound):
    """A parameter's bound defaults by its unit (a mass, length, inertia or gravity must be positive;
    anything else, an offset angle or a stiffness, is unbounded); a declared one is kept; any other
    is refused naming the parameter."""
    assert Parameter(m, unit, 1.0).bound == bound
    assert Parameter(m, unit, 1.0, bound="nonnegative").bound == "nonnegative"
    with pytest.raises(GeometryError) as error:
        Parameter(m, unit, 1.0, bound="small")
    assert str(error.value) == "parameter m: bound must be 'positive', 'nonnegative' or '', got 'small'"


def test_a_bipeds_forces_are_tau1_to_taun_over_stance_then_swing_unless_named():
    """As a leg's: a coordinate declared without a force has tau<k>, k counting the stance chain's
    coordinates first and then the swing chain's; a named force is kept."""
    import dataclasses

    from zmpkit.derive.models.articulated_biped import GEOMETRY as BIPED
    unnamed = [dataclasses.replace(c, force=None) for c in BIPED.coordinates]
    n = len(BIPED.stance)
    biped = dataclasses.replace(BIPED, stance=tuple(unnamed[:n]), swing=tuple(unnamed[n:]))
    assert [c.force for c in biped.coordinates] == [f"tau{k + 1}" for k in range(len(unnamed))]
    named = dataclasses.replace(BIPED, stance=tuple(unnamed[:n]),
                                swing=(dataclasses.replace(unnamed[n], force="hip"), *unnamed[n + 1:]))
    assert [c.force for c in named.coordinates] == ["tau1", "tau2", "hip"] + [f"tau{k + 1}" for k in range(n + 1, len(unnamed))]


k = sp.Symbol("k", positive=True)


@pytest.mark.parametrize("unit", ["kg", "m", "m/s^2", "kg m^2"])
def test_a_mass_length_acceleration_or_inertia_is_positive_by_default(unit):
    """A parameter in kg, m, m/s^2 or kg m^2 is bounded positive unless told otherwise."""
    assert Parameter(k, unit, 1.0).bound == "positive"


@pytest.mark.parametrize("unit", ["N m/rad", "", "rad"])
def test_other_units_take_any_real_by_default(unit):
    """A parameter in any other unit takes any real value unless told otherwise."""
    assert Parameter(k, unit, 1.0).bound == ""
