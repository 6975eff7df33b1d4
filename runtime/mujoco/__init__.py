"""The models in MuJoCo (issue 10): the MJCF export, and the compiled controller walking against real contact.

Needs the ``mujoco`` extra (``pip install 'zmpkit[mujoco]'``); the rest of the runtime never imports
it. Everything the export knows of a model comes from the manifest (its ``mjcf`` entry: the joint
chain derived from the declared skeleton, derive/chain.py) and the generated functions
``NAME_joint_map``, ``NAME_joint_jacobian``, ``NAME_joint_forces`` and ``NAME_mjcf_geometry``; the
state is read back through the compiled ``NAME_joint_state`` (the rollouts' Newton on the joint map).

The MJCF model, planar in MuJoCo's x-z plane (zmpkit's y is MuJoCo's z):

- the ground is a plane; the stance foot is a box spanning the sole [heel, toe] from the ankle, its
  underside ``ankle_height`` below the ankle hinge, free to slide in x and z and to pitch (three
  planar joints ``foot_x``, ``foot_z``, ``foot_pitch``) so that MuJoCo measures whether it holds;
- two bodies per segment k of the chain, ``link{k}`` at its start and ``end{k}`` at its end: a hinge
  about y where a segment's relative angle varies, a slide along the link where its length does,
  each driven by a motor (``ctrl`` = the joint force), and, where the length is fixed, a capsule
  between them to see (it collides with nothing);
- each declared body with mass is merged into the inertia of the link that carries it; a body at a
  fixed share of a telescopic segment (the prismatic biped's mid-leg masses) rides a slide of its
  own, held at that share of the segment's slide by an equality constraint (``couplings``, derived);
- MuJoCo refuses a moving body without mass: a link carrying no declared mass gets ``link_mass`` at
  its joint (default 1 g for the massless legs, the issue's "1 g links"; ``FILLER_MASS`` 1e-6 kg for
  a biped, whose declared bodies carry its mass), and every inertia is at least ``INERTIA_FLOOR``;
- a massless leg's stance foot has ``foot_mass`` (1 g: its weight goes straight to the ground and is
  taken off the CoP; lighter, MuJoCo's contact softens, its regularisation growing with the inverse
  inertia), its centre of mass at the sole box's centre;
- a biped's swing foot is the stance foot's twin on a hinge (``swing_ankle``, MuJoCo's only joint,
  servoed level) at the end of its swing chain. Its mass is the declaration's: the body centred at
  the swing foot (the manifest's ``mjcf.foot``; ``m_foot`` = 3 g in both bipeds), so the
  controller's model holds it; the stance foot, its twin, has the same (their roles swap at each
  landing), both centred at the ankle as declared. (With 1 g feet MuJoCo's contact flickers at the
  sole's lightly loaded end and the foot, light against the ankle torque, flips: foot_lift.) At
  each landing the tree is rerooted at the landing foot (:func:`chains.reroot`), so the
  stance foot is always the body ``foot``.

The floating base (issue 31, ``base="floating"``, the default of model, compile_model and simulate):
the robot as one free planar tree, the trunk on a
planar root and both legs built from the chain's stance part (floating: the MJCF; legs: the leg read
off the chain, the swing part checked its mirror; floating_map: zmpkit's (q, dq) with either stance
leg <-> the tree's qpos/qvel). Support passes by contact alone; the trunk's pitch, which the paper's
point-mass trunk lacks, is held by the hips (plants: the two plants behind the one driver loop; the
pitch servo's reaction at the stance hip leaves the CoP, set by the ankle torque, changed only
through the vertical force). ``base="stance"`` is the model-exact, stance-rooted plant (the layout above).

The package, one job a module: settings (the fixed figures), engine (MuJoCo imported, its warnings),
catalog (a model's entry), inputs (the options checked), export (either base's MJCF and compiled
model), mjcf (the stance-rooted MJCF, and the options and helpers both bases share), floating (the
floating base's MJCF), bridge (state, contact,
sensors), chains (the start, a biped's chains, the support exchange), driver (the one loop over the
compiled step: what differs between models is the manifest's data), closed_loop (the models that walk),
figures (the CoP figures, rows and plot), attach (any user's MJCF mapped onto the floating layout's roles
and checked against the declaration);
the robot's senses (issue 31): mjcf_sensors (the MJCF's
sensors), sensors (their models: resolution, noise, latency), measurement (what the controller reads
each sample), control_rate (the controller's period in MuJoCo steps).
"""
from .attach import attach
from .bridge import contact_pressure, hinges, joints, pitch, read_state, set_state, settle, swing_foot_pitch
from .chains import start_state
from .closed_loop import simulate
from .figures import (after_changes, contact_changes, cop_errors, cop_summary, plot_cop, saturation_changes,
                      summary_rows)
from .driver import walk_in_mujoco
from .export import BASES, compile_model, model
from .sensors import Sensors
from .settings import (BASE, CONTACT, CONTACT_SETTLE, FILLER_MASS, FOOT_MASS, INERTIA_FLOOR, INT_MAX, LANDING_LOAD,
                       LANDING_PHASE, LANDING_SETTLE, LINK_MASS, MAX_IMPEDANCE, MIN_FRICTION, MIN_IMPEDANCE,
                       SINK, SLIP, SOLE_HALF_WIDTH, SOLE_THICKNESS, SOLIMP_TAIL, SWING_ANKLE, SWING_FOOT_OMEGA,
                       TIMESTEP, TIP_PITCH)

__all__ = ["model", "compile_model", "simulate", "attach", "Sensors", "set_state", "read_state", "contact_pressure", "cop_summary",
           "CONTACT", "TIMESTEP", "LINK_MASS", "FOOT_MASS", "INERTIA_FLOOR"]
