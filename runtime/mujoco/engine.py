"""MuJoCo itself: imported on first use (the ``mujoco`` extra), and its warnings heard while a loop runs."""
from __future__ import annotations

import contextlib


def import_mujoco():
    try:
        import mujoco
    except ImportError:
        raise ImportError("zmpkit's MuJoCo export needs the mujoco extra: pip install 'zmpkit[mujoco]'") from None
    return mujoco


@contextlib.contextmanager
def warnings_kept(kept):
    """MuJoCo's warnings (an unstable simulation, which it resets) appended to ``kept`` instead of
    printed and logged to MUJOCO_LOG.TXT in the working directory; the previous handler restored."""
    mujoco = import_mujoco()
    previous = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(kept.append)
    try:
        yield kept
    finally:
        mujoco.set_mju_user_warning(previous)


def unstable(warned):
    """MuJoCo said the simulation went unstable (and reset it): the run is over (event not_finite)."""
    return any("unstable" in w.lower() or "nan" in w.lower() for w in warned)
