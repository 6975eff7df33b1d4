"""The MuJoCo side's options checked (runtime.options does every check): the MJCF's sole, contact
and per-joint friction, the export's options taken out of a walk's, and a MuJoCo walk's rows."""
from __future__ import annotations

import numpy as np

from .. import options as checks, walk
from .settings import CONES, CONTACTS, INT_MAX, MAX_IMPEDANCE, MIN_FRICTION, MIN_IMPEDANCE, SOLIMP_TAIL


def sole_bounds(entry, heel, toe):
    gait = entry["gait"]
    heel = gait.get("heel") if heel is None else heel
    toe = gait.get("toe") if toe is None else toe
    for key, value in (("heel", heel), ("toe", toe)):
        if value is None:
            raise ValueError(f"{key!r}: the model declares no sole; give heel and toe")
        checks.number(key, value, -1.0, 1.0, False)
    if not heel < toe:
        raise ValueError(f"option 'heel' ({heel}) must be less than option 'toe' ({toe})")
    return float(heel), float(toe)


def contact_options(contact, cone, solref, solimp, noslip_iterations, friction):
    """The contact as the MJCF writes it: {solref, solimp, noslip_iterations, friction, cone}, the
    named ``contact`` (CONTACTS: "default" writes none of the four, so MuJoCo's own defaults apply;
    "stiff" the tuned CONTACT) with each one given (not None) in its place, and the friction ``cone``
    (CONES). Each value is checked against MuJoCo's ranges (its XML reference, option and geom
    solref/solimp/friction, and the Computation chapter's solver parameters): ``solref``
    (timeconst, dampratio) both > 0, or the direct form (-stiffness, -damping) both < 0; ``solimp``
    (dmin, dmax, width[, midpoint, power]) with MIN_IMPEDANCE <= dmin <= dmax <= MAX_IMPEDANCE,
    width > 0, midpoint in [MIN_IMPEDANCE, MAX_IMPEDANCE], power >= 1; ``noslip_iterations`` a whole
    number >= 0; ``friction`` (sliding) >= MIN_FRICTION. A value the MJCF leaves out is None."""
    contact = checks.choice("contact", contact, tuple(CONTACTS))
    cone = checks.choice("cone", cone, CONES)
    given = dict(solref=solref, solimp=solimp, noslip_iterations=noslip_iterations, friction=friction)
    out = {**dict.fromkeys(given), **CONTACTS[contact], **{k: v for k, v in given.items() if v is not None}}
    if out["solref"] is not None:
        solref = out["solref"] = checks.vector("solref", out["solref"], 2)
        if not (min(solref) > 0 or max(solref) < 0):  # mixed signs: a negative damping or stiffness
            raise ValueError(f"option 'solref' must be (timeconst, dampratio) both > 0 or (-stiffness, -damping) "
                             f"both < 0, got {tuple(solref)}")
    if out["solimp"] is not None:
        solimp = out["solimp"]
        count = len(solimp) if isinstance(solimp, (list, tuple, np.ndarray)) else 0
        # MuJoCo's midpoint and power, or its defaults
        solimp = out["solimp"] = checks.vector("solimp", solimp, 5 if count == 5 else 3)
        dmin, dmax, width, mid, power = (solimp + list(SOLIMP_TAIL))[:5]
        checks.number("solimp dmin", dmin, MIN_IMPEDANCE, MAX_IMPEDANCE)
        checks.number("solimp dmax", dmax, dmin, MAX_IMPEDANCE)  # the impedance grows with penetration
        checks.number("solimp width", width, 0.0, None, strict=True)
        checks.number("solimp midpoint", mid, MIN_IMPEDANCE, MAX_IMPEDANCE)
        checks.number("solimp power", power, 1.0)
    if out["noslip_iterations"] is not None:
        out["noslip_iterations"] = checks.whole("noslip_iterations", out["noslip_iterations"], 0, INT_MAX)
    if out["friction"] is not None:
        out["friction"] = checks.number("friction", out["friction"], MIN_FRICTION)
    return {**out, "cone": cone}


def per_joint(name, value, joints):
    """``value`` (MuJoCo's damping or frictionloss: None for none) as one number >= 0 for each
    derived joint (one number serves all)."""
    return None if value is None else checks.vector(name, value, len(joints), low=0.0)


def export_options(options):
    keys = ("link_mass", "foot_mass", "contact", "cone", "solref", "solimp", "noslip_iterations", "friction")
    return {k: options.pop(k) for k in keys if k in options}


def walk_rows(table, opts, substeps=1):
    """The rows of a MuJoCo walk: the compiled rollout's (walk.horizon: the same walks refused in
    the same line, at the manifest's max_samples); with ``substeps``, MuJoCo's steps, dt / substeps
    apart, are held to the same cap and dt / substeps to dt's range."""
    rows = walk.horizon(table, opts)
    if substeps > 1:
        dt = next(o for o in table["options"] if o["name"] == "dt")
        step = checks.number("dt / substeps", opts["dt"] / substeps, dt["low"], dt["high"], dt["strict"])
        try:
            walk.horizon(table, {**opts, "dt": step})
        except ValueError as error:
            raise ValueError(f"options 'dt', 'substeps': MuJoCo's steps: {error}") from None
    return rows
