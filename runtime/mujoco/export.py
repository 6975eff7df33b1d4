"""The MuJoCo export of a model, either base: its MJCF text (:func:`model`) or MuJoCo's compiled model
(:func:`compile_model`), the keyframe at the walk's start written into both. "floating" (the
default) is the robot as one free planar tree (runtime/mujoco/floating.py), "stance" the tree rooted
at the stance foot (runtime/mujoco/mjcf.py), the model-exact plant; both share mjcf.py's options,
header and helpers."""
from __future__ import annotations

import xml.etree.ElementTree as ET

from .. import options as checks
from . import floating, mjcf
from .bridge import set_state
from .engine import import_mujoco
from .mjcf import _f


def model(name, **options):
    """The MJCF text of model ``name`` with its parameters (any overridden by name, as
    :func:`zmpkit.runtime.load`), deterministic. See the package's docstring for what it holds.
    Options (each checked first, runtime.options; the contact's against MuJoCo's ranges,
    :func:`inputs.contact_options`: a value out of range is a ValueError naming it): ``heel`` and ``toe``
    (the sole, default the gait's), ``link_mass``, ``foot_mass``, ``timestep``, the ``contact``
    ("default": MuJoCo's own, none of its settings written; "stiff": the tuned CONTACT) and each of
    its ``solref``, ``solimp``, ``noslip_iterations`` and ``friction`` given in its place, the
    friction ``cone`` ("pyramidal", MuJoCo's default, or "elliptic"), ``damping``
    and ``frictionloss`` (one number >= 0 per derived joint, or one for all: MuJoCo's viscous and
    Coulomb joint friction, default the declaration's, the manifest's ``mjcf`` entry; left out where
    zero), ``stance`` and ``base`` (BASES: "floating", the default where its layout holds the chain
    (:func:`default_base`), the robot as one free planar
    tree, runtime/mujoco/floating.py; "stance", the tree rooted at the stance foot, model-exact).
    ``foot_mass`` is the feet's mass
    where the declaration has none (default FOOT_MASS); a biped that declares its foot (a body
    centred at the swing foot) has both feet of its mass (they swap roles at every landing),
    centred at the ankle.

    A walking model's MJCF holds the keyframe ``stance``: ``stance`` = (q, dq) as MuJoCo's state
    (:func:`set_state`), by default the driver's start at the rollout's default options
    (:func:`start_state`); so MuJoCo's viewer (or mj_resetDataKeyframe) begins where the walk does, not
    straight up at qpos = 0; MuJoCo's qpos0 (the joints' ref) is that pose too. Every declared
    coordinate's limits hold (the contact's solref, the stiff one's under MuJoCo's default contact:
    they hold the declared robot, they are not its contact; MuJoCo's hardest impedance LIMIT_SOLIMP): a
    joint's range where the coordinate is the joint's value, else a fixed tendon
    (:func:`coordinate_limits`)."""
    root, leg, stance, setter = _document(name, **options)
    if stance is not None:
        _compiled(root, leg, stance, setter)  # MuJoCo's state at the stance, written into the key
    return _text(root)


def compile_model(name, **options):
    """(mujoco.MjModel, mujoco.MjData, the bound zmpkit model) of :func:`model`'s MJCF, compiled
    once: the keyframe's state is written into the compiled model as into the text."""
    mujoco = import_mujoco()
    root, leg, stance, setter = _document(name, **options)
    try:
        mj = mujoco.MjModel.from_xml_string(_text(root)) if stance is None else _compiled(root, leg, stance, setter)
    except ValueError as error:  # what zmpkit's checks let through and MuJoCo refuses (a mass below its mjMINVAL)
        given = sorted(key for key, value in options.items() if value is not None)
        raise ValueError(f"options {given}: MuJoCo refuses the model of {name}: "
                         f"{' '.join(str(error).split())}") from None
    return mj, mujoco.MjData(mj), leg


BASES = ("floating", "stance")  # the export's plants, the default first: the robot; the model-exact tree


def default_base(name):
    """The base model ``name`` is exported and walked on where none is given: the robot, "floating",
    where the floating layout holds its chain (:func:`floating.holds`); else "stance", the tree rooted
    at the stance foot, which holds every chain (a leg segment welded to the one below, as a trunk
    offset from the hip, is one the floating layout does not build yet)."""
    return BASES[0] if floating.holds(name) is None else BASES[1]


def _document(name, base=None, **options):
    """(the <mujoco> element, the bound model, the keyframe's (q, dq), the function setting MuJoCo's
    state of zmpkit's) of the export with base ``base``: "floating" (default, :func:`floating.document`,
    the free planar tree) or "stance" (:func:`mjcf.document`, rooted at the stance foot, model-exact)."""
    base = default_base(name) if base is None else checks.choice("base", base, BASES)
    if base == "floating":
        return (*floating.document(name, **options), floating.set_state)
    return (*mjcf.document(name, **options), set_state)


def _text(root):
    return ET.tostring(root, encoding="unicode") + "\n"


def _compiled(root, leg, stance, setter=set_state):
    """The MuJoCo model of ``root``, whose key ``stance`` is still empty, with that key set to
    MuJoCo's state at zmpkit's (q, dq) = ``stance`` (:func:`set_state`, on this compiled model), in
    the compiled model and in ``root``'s <key> (shortest decimals: the text reads back the same)."""
    mujoco = import_mujoco()
    mj = mujoco.MjModel.from_xml_string(_text(root))
    data = mujoco.MjData(mj)
    setter(mj, data, leg, *stance)
    key = mj.key("stance").id
    mj.key_qpos[key], mj.key_qvel[key] = data.qpos, data.qvel
    element = root.find("keyframe/key")
    element.set("qpos", _f(*data.qpos))
    element.set("qvel", _f(*data.qvel))
    return mj
