"""The table of generated functions: for each model, its inputs, outputs and the paper
equations they implement, as SymPy expressions. This is the only place that decides what
is generated; the C, the wrappers and the manifest all follow from it."""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from .. import model, models, point_mass
from ..pointmass import PARAMETERS as POINT_MASS_PARAMETERS
from .. import pointmass as P
from ..spec import Port, Spec


@dataclass(frozen=True)
class ModelSpec:
    name: str
    coordinates: tuple  # (name, unit, limits, note)
    parameters: tuple  # (name, unit, value, note)
    functions: tuple
    section: str


def _vec(matrix):
    return tuple(matrix) if hasattr(matrix, "shape") else (matrix,)


def leg_spec(name):
    leg = model(name)
    geometry = leg.geometry
    eqs = geometry.equations
    q = Port("q", leg.coordinates)
    dq = Port("dq", leg.velocities)
    p = Port("p", leg.parameters)
    delta = Port("delta", (leg.delta,))
    law = leg.control
    J = leg.jacobian
    fns = (
        Spec(f"{name}_trunk", (q, p), (Port("pos", _vec(leg.trunk)),), "kinematics",
             "trunk position (x, y) in the stance-foot frame"),
        Spec(f"{name}_trunk_jacobian", (q, p), (Port("J", tuple(J[i, j] for i in range(2) for j in range(2))),),
             "kinematics", "d(x, y)/dq, row-major"),
        Spec(f"{name}_inverse_dynamics", (q, dq, Port("ddq", leg.accelerations), p),
             (Port("tau", _vec(leg.inverse_dynamics)),), eqs["dynamics"], "tau(q, dq, ddq) by Lagrange"),
        Spec(f"{name}_forward_dynamics", (q, dq, Port("tau", leg.torques), p),
             (Port("ddq", _vec(leg.forward_dynamics)),), eqs["dynamics"], "ddq(q, dq, tau)"),
        Spec(f"{name}_zmp", (q, dq, Port("tau", leg.torques), p), (Port("delta", (leg.zmp,)),),
             eqs["zmp"], "the ZMP of the joint torques"),
        Spec(f"{name}_zmp_constraint", (q, delta, p), (Port("a", _vec(leg.zmp_constraint)),),
             eqs["constraint"], "row a with a . tau = 0 iff the ZMP is at delta"),
        Spec(f"{name}_input_map", (q, delta, p), (Port("b", _vec(leg.input_map)),),
             eqs["input_map"], "tau = b u"),
        Spec(f"{name}_reduced_dynamics", (q, delta, Port("u", (leg.u,)), p),
             (Port("acc", _vec(leg.reduced_dynamics)),), eqs["reduced_dynamics"],
             "trunk acceleration under the ZMP constraint"),
        Spec(f"{name}_control", (q, dq, Port("ref", law.references), Port("gains", law.gains),
                                  Port("sole", law.sole), p),
             (Port("tau", _vec(law.tau)), Port("delta", (law.delta_saturated,)), Port("u", (law.u,))),
             eqs["control"], "feedback law, delta saturated to the sole [heel, toe]"),
    )
    coords = tuple((c.name, c.unit, c.limits, c.note) for c in geometry.coordinates)
    params = tuple((x.name, x.unit, x.value, x.note) for x in geometry.parameters)
    return ModelSpec(name, coords, params, fns, geometry.section)


def point_mass_spec():
    pm = point_mass()
    state = Port("state", (P.x, P.y, P.xd, P.yd))
    p = Port("p", pm.parameters)
    fy = sp.Symbol("f_y", real=True)
    accel = sp.Matrix([(P.x - P.delta) / P.y * fy / P.m, fy / P.m - P.g])  # eqs 1-2 with eqs 3-6 (eq 11)
    fns = (
        Spec("point_mass_zmp", (Port("pos", (P.x, P.y)), Port("acc", (P.xdd, P.ydd)), p),
             (Port("delta", (pm.zmp,)),), "7", "the ZMP of the point mass"),
        Spec("point_mass_dynamics", (state, Port("delta", (P.delta,)), Port("f_y", (fy,)), p),
             (Port("acc", tuple(accel)),), "1-6, 11", "acceleration for a ZMP and a vertical reaction"),
        Spec("point_mass_vertical_law", (state, Port("h_ref", (P.h_ref,)), p),
             (Port("f_y", (pm.vertical_law,)),), "9", "vertical reaction law"),
        Spec("point_mass_velocity_law", (state, Port("v_ref", (P.v_ref,)), p),
             (Port("delta", (pm.velocity_law,)),), "14", "ZMP law for a velocity reference"),
        Spec("point_mass_regulation_law", (state, Port("x_ref", (P.x_ref,)), p),
             (Port("delta", (pm.regulation_law,)),), "18", "ZMP law for a position reference"),
    )
    params = tuple((x.name, x.unit, x.value, x.note) for x in POINT_MASS_PARAMETERS)
    coords = tuple((s.name, "m" if i < 2 else "m/s", None, "") for i, s in enumerate(state.symbols))
    return ModelSpec("point_mass", coords, params, fns, "2-3")


def all_specs(names=None):
    """The specs of the named models (default all), derived one at a time as iterated."""
    for n in names or model_names():
        if n not in model_names():
            raise ValueError(f"unknown model {n!r}; known models: {', '.join(model_names())}")
        yield point_mass_spec() if n == "point_mass" else leg_spec(n)


def model_names():
    return sorted(models() + ["point_mass"])
