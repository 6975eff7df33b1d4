"""The controller's own rate (issue 31): the compiled step every ``control_dt`` s, MuJoCo every ``dt``
s in between, the step's joint forces held over the sample (a zero-order hold)."""
from __future__ import annotations

from .. import options as checks

RELATIVE = 1e-9  # how near control_dt must be to a whole multiple of dt


def control_substeps(dt, control_dt):
    """The MuJoCo steps of ``dt`` in one control sample of ``control_dt``: a whole number k >= 1 with
    |control_dt - k dt| <= RELATIVE control_dt, else a ValueError naming both."""
    dt = checks.number("dt", dt, 0.0, 1.0, strict=True)
    control_dt = checks.number("control_dt", control_dt, 0.0, 1.0, strict=True)
    k = round(control_dt / dt)
    if k < 1 or abs(control_dt - k * dt) > RELATIVE * control_dt:
        raise ValueError(f"options 'control_dt' ({control_dt:g}) and 'dt' ({dt:g}): the control period must be "
                         "a whole multiple of MuJoCo's step")
    return k
