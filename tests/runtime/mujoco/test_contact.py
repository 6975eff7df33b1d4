"""Issue 31, the contact: MuJoCo's own by default (what a user's robot file has), the tuned stiff one
a named option, each setting given overriding either, and both friction cones."""
import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco", reason="the mujoco extra is in dev: pip install -e '.[dev]'")

from zmpkit.runtime import cli  # noqa: E402
from zmpkit.runtime import mujoco as zm  # noqa: E402

# MuJoCo's own defaults, read from a model that sets none: what the export's default contact must be
BARE = mujoco.MjModel.from_xml_string('<mujoco><worldbody><geom type="plane" size="1 1 1"/></worldbody></mujoco>')


def _compiled(**options):
    return mujoco.MjModel.from_xml_string(zm.model("articulated_biped", **options))


def _sole(mj):
    g = mj.geom("left_sole").id  # the default plant's (the floating robot's) stance sole
    return mj.geom_solref[g].tolist(), mj.geom_solimp[g].tolist(), mj.geom_friction[g].tolist()


def test_the_default_contact_is_mujocos_own():
    text = zm.model("articulated_biped")
    assert all(key not in text.split("<worldbody>")[0] for key in ("solref", "solimp", "noslip", "friction"))
    mj = _compiled()
    assert _sole(mj) == (BARE.geom_solref[0].tolist(), BARE.geom_solimp[0].tolist(), BARE.geom_friction[0].tolist())
    assert mj.opt.noslip_iterations == BARE.opt.noslip_iterations == 0
    assert mj.opt.cone == BARE.opt.cone == mujoco.mjtCone.mjCONE_PYRAMIDAL
    assert zm.model("articulated_biped", contact="default") == text


def test_the_stiff_contact_is_the_tuned_setting_and_each_setting_given_overrides_either():
    stiff = _compiled(contact="stiff")
    solimp = list(zm.CONTACT["solimp"]) + list(zm.SOLIMP_TAIL)
    assert _sole(stiff) == (list(zm.CONTACT["solref"]), solimp, [zm.CONTACT["friction"], 0.005, 0.0001])
    assert stiff.opt.noslip_iterations == zm.CONTACT["noslip_iterations"]
    given = _compiled(contact="stiff", friction=0.6, noslip_iterations=3)
    assert _sole(given) == (list(zm.CONTACT["solref"]), solimp, [0.6, 0.005, 0.0001])
    assert given.opt.noslip_iterations == 3
    default = _compiled(solref=(0.01, 0.9))
    assert _sole(default) == ([0.01, 0.9], BARE.geom_solimp[0].tolist(), BARE.geom_friction[0].tolist())
    assert default.opt.noslip_iterations == 0
    # the declaration's own constraints hold as stiffly under either contact: its coordinate limits, its couplings
    for mj in (mujoco.MjModel.from_xml_string(zm.model("prismatic_biped", **c)) for c in ({}, dict(contact="stiff"))):
        limited = [j for j in range(mj.njnt) if mj.jnt_limited[j]]
        assert limited and all(mj.jnt_solref[j].tolist() == list(zm.CONTACT["solref"]) for j in limited)
        assert mj.neq and all(mj.eq_solref[i].tolist() == list(zm.CONTACT["solref"]) for i in range(mj.neq))
        assert all(mj.eq_solimp[i].tolist() == solimp for i in range(mj.neq))


def test_the_elliptic_cone_is_written_to_the_option():
    assert _compiled(cone="elliptic").opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC
    assert _compiled(cone="pyramidal", contact="stiff").opt.cone == mujoco.mjtCone.mjCONE_PYRAMIDAL


@pytest.mark.parametrize("options, says", [
    (dict(contact="soft"), "option 'contact' must be one of ('default', 'stiff'), got 'soft'"),
    (dict(cone="round"), "option 'cone' must be one of ('pyramidal', 'elliptic'), got 'round'"),
    (dict(contact="stiff", solref=(0.01, -1)), "option 'solref' must be (timeconst, dampratio) both > 0"),
])
def test_a_contact_or_cone_not_known_is_refused_in_one_line(options, says):
    for run in (lambda: zm.model("articulated", **options), lambda: zm.compile_model("articulated", **options),
                lambda: zm.simulate("articulated_biped", steps=1, **options)):
        with pytest.raises(ValueError) as error:
            run()
        assert str(error.value).startswith(says) and "\n" not in str(error.value)


@pytest.mark.parametrize("cone", ["pyramidal", "elliptic"])
def test_the_biped_steps_in_mujoco_on_either_cone_of_the_default_contact(cone):
    """Stepped at least 0.2 s, finite, on the cone asked (on MuJoCo's default contact the mass-aware
    law walks 1 step, pyramidal, or ends scuff at 0.44 s, elliptic: benchmarks/robot_baseline.py)."""
    r = zm.simulate("articulated_biped", steps=1, cone=cone, margin=1e-3)
    assert r.t[-1] >= 0.2 and (r.event is None or r.event[0] != "not_finite")
    assert np.all(np.isfinite(r.cop[:-1]))


def test_the_cli_exports_and_walks_on_the_contact_and_cone_asked(capsys, tmp_path, monkeypatch):
    assert cli.main(["export-mjcf", "articulated_biped", "--contact", "stiff", "--cone", "elliptic"]) == 0
    assert capsys.readouterr().out == zm.model("articulated_biped", contact="stiff", cone="elliptic")
    got = {}
    monkeypatch.setattr(zm, "simulate", lambda name, **o: got.update(o) or (_ for _ in ()).throw(KeyboardInterrupt))
    assert cli.main(["simulate", "articulated_biped", "--engine", "mujoco", "--contact", "stiff", "--cone",
                     "elliptic", "--steps", "1"]) == 130
    assert got["contact"] == "stiff" and got["cone"] == "elliptic"
    capsys.readouterr()
    assert cli.main(["simulate", "articulated_biped", "--contact", "stiff"]) == 2
    assert capsys.readouterr().err == "zmpkit: error: option(s) --contact set MuJoCo's plant: give --engine mujoco\n"
    with pytest.raises(SystemExit):
        cli.main(["export-mjcf", "articulated", "--cone", "round"])
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--cone: invalid choice: 'round' (choose from 'pyramidal', 'elliptic')" in err


def test_the_cli_exports_and_walks_the_base_asked(capsys, monkeypatch):
    """--base: export-mjcf writes that plant's MJCF (the default's, floating, is not asked for), simulate
    walks it; a --base without --engine mujoco is one line."""
    assert cli.main(["export-mjcf", "articulated_biped", "--base", "stance"]) == 0
    assert capsys.readouterr().out == zm.model("articulated_biped", base="stance") != zm.model("articulated_biped")
    got = {}
    monkeypatch.setattr(zm, "simulate", lambda name, **o: got.update(o) or (_ for _ in ()).throw(KeyboardInterrupt))
    assert cli.main(["simulate", "articulated_biped", "--engine", "mujoco", "--base", "stance", "--steps", "1"]) == 130
    assert got["base"] == "stance"
    capsys.readouterr()
    assert cli.main(["simulate", "articulated_biped", "--base", "stance"]) == 2
    assert capsys.readouterr().err == "zmpkit: error: option(s) --base set MuJoCo's plant: give --engine mujoco\n"
