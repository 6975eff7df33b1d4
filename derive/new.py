"""``zmpkit new NAME``: a commented declaration file, derive/models/NAME.py, with every optional
part filled (joints, ankle height, joint losses, sample ranges and limits, a whole Gait, labels), which derives
and walks as written: the start of a new geometry (README, "Adding a geometry: one file")."""
from __future__ import annotations

import argparse
import keyword
import os
import re
import sys
from pathlib import Path

NAME = re.compile(r"[a-z][a-z0-9_]*")

TEMPLATE = '''"""{name}: a two-link leg with a relative knee, written by zmpkit new. Edit it, then run
zmpkit regenerate (which says what a declaration lacks) and zmpkit simulate {name}."""
import sympy as sp

from ..geometry import Coordinate, Gait, LegGeometry, Parameter

# The coordinates (generalised forces tau1, tau2) and the parameters, as SymPy symbols.
phi, kappa = sp.symbols("phi kappa", real=True)
m, l1, l2, e, h, g = sp.symbols("m l1 l2 e h g", positive=True)

# Forward kinematics in the stance-ankle frame (x forward, y up, angles from the vertical).
thigh = phi + kappa  # kappa is relative: the thigh's absolute angle
knee = (l1 * sp.sin(phi), l1 * sp.cos(phi))
hip = (knee[0] + l2 * sp.sin(thigh), knee[1] + l2 * sp.cos(thigh))

GEOMETRY = LegGeometry(
    name="{name}",  # names the model, its C symbols and its files: keep it the file's name
    section="",  # the paper's section, if any (a label)
    description="shank phi from the vertical, knee kappa relative to the shank, trunk ahead of the hip",
    coordinates=(
        # unit "rad" or "m" says what is an angle; sample: the working range the tests sample, away
        # from singular poses (the straight knee, kappa = 0); limits=(lo, hi): the physical range
        # (leaving it is the event out_of_range; MuJoCo holds it, a joint's range or a tendon)
        Coordinate(phi, "rad", note="shank from the vertical", sample=(0.1, 0.9), limits=(-0.6, 1.5)),
        Coordinate(kappa, "rad", note="knee, thigh relative to shank", sample=(-1.6, -0.4), limits=(-2.5, -0.05)),
    ),
    parameters=(  # symbol, unit, value, note
        Parameter(m, "kg", 1.2, "the whole robot, lumped at the trunk: the legs are massless"),
        Parameter(l1, "m", 0.15, "shank"),
        Parameter(l2, "m", 0.12, "thigh"),
        Parameter(e, "m", 0.02, "trunk ahead of the hip, across the thigh"),
        Parameter(h, "m", 0.01, "ankle above the sole"),
        Parameter(g, "m/s^2", 9.81, "gravity"),
    ),
    trunk=(hip[0] + e * sp.cos(thigh), hip[1] - e * sp.sin(thigh)),
    joints=(knee, hip),  # the points between ankle and trunk: the animation's links, MuJoCo's chain
    ankle_height=h,  # the ZMP lies on the ground, h below the ankle (0: the ankle on the sole)
    # the MuJoCo export's joint losses, per joint of the chain derived from the skeleton (the manifest's
    # mjcf.joints: hinge0 the ankle, hinge1 the knee): viscous damping [N m s/rad], Coulomb friction [N m]
    damping={{"hinge0": 0.0, "hinge1": 0.0}},
    frictionloss={{"hinge0": 0.0, "hinge1": 0.0}},
    mass=m,
    gravity=g,
    # Walking defaults, every field given; any left out (None) is derived: k_px = 9 y_ref / g,
    # k_vx = 6 y_ref / g, k_py = 400 c, k_vy = 28 c (c the derived vertical scale), y_min = 0.6 y_ref,
    # q_guess mid-sample.
    gait=Gait(v_ref=0.12, y_ref=0.22, step_length=0.10, heel=-0.03, toe=0.05,
              k_px=0.2, k_vx=0.13, k_py=480.0, k_vy=33.6, y_min=0.13, singular_min=0.1, q_guess=(0.5, -1.0)),
    equations={{}},  # result -> the paper's equation numbers (labels; unlabelled results say "derived")
)
'''


class NewError(ValueError):
    """Why no file was written, as the one line ``zmpkit new`` prints."""


def write(root, name):
    """Write derive/models/NAME.py under the checkout ``root``; its path. Refuses a name that is not
    a model name, and an existing file (never overwritten)."""
    if not isinstance(name, str) or not NAME.fullmatch(name) or keyword.iskeyword(name):
        raise NewError(f"{name!r} is not a model name: lower-case letters, digits and _, beginning with a letter "
                       "(it names a Python module and C symbols)")
    path = Path(root) / "derive" / "models" / f"{name}.py"
    try:
        fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)  # exclusive: never overwrite
    except FileExistsError:
        raise NewError(f"{path} exists: not overwritten (choose another name, or remove it first)") from None
    with os.fdopen(fd, "w") as f:
        f.write(TEMPLATE.format(name=name))
    return path


def main(argv=None):
    from .codegen.regenerate import RegenerateError, find_root
    parser = argparse.ArgumentParser(prog="zmpkit new", description=__doc__.split("\n\n")[0])
    parser.add_argument("name", help="the new model's name (lower case, digits, _)")
    parser.add_argument("--root", help="the checkout (default: the current directory)")
    parser.error = lambda message: parser.exit(2, f"zmpkit new: error: {message}\n")
    args = parser.parse_args(argv)
    try:
        path = write(find_root(args.root), args.name)
    except (NewError, RegenerateError, OSError) as exc:
        print(f"zmpkit new: error: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {path}: edit it, then zmpkit regenerate and zmpkit simulate {args.name}")
    return 0
