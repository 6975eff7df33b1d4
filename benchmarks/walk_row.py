"""What the MuJoCo walk benchmarks print of a walk (robot_baseline.py, mujoco_walk.py, lipm_baseline.py):
how it ended and its CoP - delta figures in mm, each script choosing its columns."""


def ending(r):
    """"none", or the event and its time."""
    return "none" if r.event is None else f"{r.event[0]} at {r.event[1]:.4f} s"


def millimetres(r, *keys, width=7):
    """The summary's figures ``keys`` (metres) in mm, each ``width`` wide, space-separated."""
    return " ".join(f"{r.summary[key] * 1e3:{width}.4f}" for key in keys)
