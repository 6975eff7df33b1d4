"""Issue 31, the declaration's plant in the export: its joint losses written (the damping and
frictionloss options overriding them), and the trunk's inertia, which the stance-rooted export
leaves out (rooted at the stance foot it would turn with the thigh, unlike the model's trunk)."""
import copy
import xml.etree.ElementTree as ET

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco", reason="the mujoco extra is in dev: pip install -e '.[dev]'")

from zmpkit import runtime  # noqa: E402
from zmpkit.runtime import mujoco as zm  # noqa: E402
from support.mujoco_patch import everywhere  # noqa: E402

# the models with a skeleton that declare a trunk inertia (the shipped ones do: tests/derive/test_declared_losses_and_trunk.py)
HELD_TRUNKS = [n for n, e in runtime.manifest()["models"].items()
               if "error" not in e["mjcf"] and "I_trunk" in [p["name"] for p in e["parameters"]]]


def _joints(text):
    return {j.get("name"): j.attrib for j in ET.fromstring(text).iter("joint")}


def test_the_export_writes_the_declared_joint_losses_and_the_options_override_them(monkeypatch):
    entry = copy.deepcopy(zm.catalog.model_entry("articulated"))
    assert entry["mjcf"]["damping"] == entry["mjcf"]["frictionloss"] == [0.0, 0.0]  # declared none
    shipped = zm.model("articulated", base="stance")
    entry["mjcf"].update(damping=[0.0, 0.01], frictionloss=[0.02, 0.0])
    everywhere(monkeypatch, "model_entry", lambda _: entry)
    declared = _joints(zm.model("articulated", base="stance"))
    assert "damping" not in declared["hinge0"] and declared["hinge1"]["damping"] == "0.01"
    assert declared["hinge0"]["frictionloss"] == "0.02" and "frictionloss" not in declared["hinge1"]
    given = _joints(zm.model("articulated", base="stance", damping=[0.5, 0.0]))  # the option's vector in place of the declared
    assert given["hinge0"]["damping"] == "0.5" and "damping" not in given["hinge1"]
    assert given["hinge0"]["frictionloss"] == "0.02"
    mj = mujoco.MjModel.from_xml_string(zm.model("articulated", base="stance"))
    assert mj.dof_damping[mj.joint("hinge1").dofadr[0]] == 0.01
    monkeypatch.undo()
    assert zm.model("articulated", base="stance") == shipped


@pytest.mark.parametrize("name", HELD_TRUNKS)
def test_the_trunks_inertia_is_declared_but_the_stance_rooted_export_leaves_it_out(name):
    """The manifest's parameters hold I_trunk and NAME_mjcf_geometry gives it as the trunk body's
    inertia (for an export whose trunk is a body of its own); the stance-rooted export is the same
    text whatever I_trunk is, so its figures are today's."""
    entry = runtime.manifest()["models"][name]
    leg = runtime.load(name)
    bodies = entry["mjcf"]["bodies"]
    [k] = [i for i, b in enumerate(bodies) if b["name"] == "trunk"]
    assert bodies[k]["upright"] and leg.parameters["I_trunk"] > 0
    inertia = np.atleast_1d(leg.mjcf_geometry()[3])
    assert inertia[k] == leg.parameters["I_trunk"]
    heavy = runtime.load(name, I_trunk=10 * leg.parameters["I_trunk"])
    assert np.atleast_1d(heavy.mjcf_geometry()[3])[k] == 10 * leg.parameters["I_trunk"]
    assert zm.model(name, base="stance", I_trunk=10 * leg.parameters["I_trunk"]) == zm.model(name, base="stance")


@pytest.mark.parametrize("name", HELD_TRUNKS)
def test_the_trunks_inertia_changes_none_of_the_models_dynamics(name):
    """Held upright, the trunk does not turn: the ZMP of a state and torques is the same whatever
    I_trunk is (the compiled dynamics do not read it)."""
    leg, heavy = runtime.load(name), runtime.load(name, I_trunk=7.0)
    rng = np.random.default_rng(3)
    n = len(leg.coordinates)
    for _ in range(5):
        q, dq, tau = rng.uniform(-0.5, 0.5, n) + 0.2, rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)
        assert heavy.zmp(q, dq, tau) == leg.zmp(q, dq, tau)
