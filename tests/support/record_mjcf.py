"""The record of the MJCF export, tests/support/fixtures/mjcf_recorded.json: every numeric array of
the MuJoCo model each exported model compiles to, per option set, so that any change of the export
is seen and made on purpose (tests/runtime/mujoco/test_mjcf_export.py compares against it).

Re-record after a deliberate change of the export, from the checkout's root, and say in the commit
which arrays changed and why:

    .venv/bin/python tests/support/record_mjcf.py
"""
import json
import sys
from pathlib import Path

import numpy as np

RECORDED = Path(__file__).parent / "fixtures" / "mjcf_recorded.json"
# the option sets the models are exported with (a foot_mass only where the declaration has none)
# (the stiff contact, contact="stiff", where they were recorded on it before MuJoCo's own became the default)
STIFF = dict(contact="stiff")
OPTION_SETS = {"defaults": STIFF, "sole": dict(heel=-0.02, toe=0.07, **STIFF),
               "masses": dict(link_mass=0.002, foot_mass=0.005, **STIFF),
               "contact": dict(solref=(-1e4, -10), solimp=(0.9, 0.95, 1e-3, 0.4, 3), noslip_iterations=3,
                               friction=0.6, timestep=1e-3),
               "joint_friction": dict(damping=0.1, frictionloss=0.02, **STIFF),
               "mujoco_contact": {}, "elliptic": dict(cone="elliptic")}
PREFIXES = ("body_", "geom_", "jnt_", "dof_", "site_", "eq_", "tendon_", "wrap_", "actuator_", "key_", "sensor_")
SIZES = ("nq", "nv", "nu", "nbody", "njnt", "ngeom", "nsite", "neq", "ntendon", "nwrap", "nkey", "nsensor",
         "nsensordata")
POSES = ("qpos0", "qpos_spring")  # the joints' reference values (ref) and their springs' rest


BASE = "stance"  # the recorded export: the stance-rooted tree (as first recorded; not the default, the floating one)


def cases(models):
    """{"NAME/LABEL": (NAME, options)} of every exported model of the manifest's ``models`` and option
    set, each with base BASE."""
    exported = sorted(n for n, e in models.items() if "error" not in e["mjcf"])
    return {f"{name}/{label}": (name, {"base": BASE, **{k: v for k, v in options.items()
                                                       if k != "foot_mass" or models[name]["mjcf"]["foot"] is None}})
            for name in exported for label, options in OPTION_SETS.items()}


def recorded_arrays(mj):
    """Every numeric array of the compiled model's bodies, geoms, joints, dofs, sites, equalities,
    tendons and their wraps, actuators and keys, its reference poses, its sizes and every number of
    mj.opt, by name."""
    out = {k: np.array(getattr(mj, k)) for k in dir(mj) if k.startswith(PREFIXES)
           and isinstance(getattr(mj, k), np.ndarray) and getattr(mj, k).dtype.kind in "fiub"}
    out.update({k: np.array(getattr(mj, k)) for k in SIZES + POSES})
    out.update({f"opt.{k}": np.array(getattr(mj.opt, k)) for k in dir(mj.opt) if not k.startswith("_")
                and isinstance(getattr(mj.opt, k), (int, float, np.ndarray))})
    return out


def record():
    """Every case's arrays of today's export, as the JSON file holds them."""
    import mujoco

    from zmpkit import runtime
    from zmpkit.runtime import mujoco as zm

    out = {}
    for case, (name, options) in cases(runtime.manifest()["models"]).items():
        mj = mujoco.MjModel.from_xml_string(zm.model(name, **options))
        out[case] = {k: v.tolist() for k, v in sorted(recorded_arrays(mj).items())}
    return {"cases": out, "made_by": "tests/support/record_mjcf.py (runtime/mujoco/mjcf.py's export)",
            "mujoco": mujoco.__version__}


if __name__ == "__main__":
    RECORDED.write_text(json.dumps(record(), sort_keys=True) + "\n")
    print(f"wrote {RECORDED}", file=sys.stderr)
