"""A MuJoCo run's figures: the centre of pressure against the commanded delta, the CLI's rows and
the plot."""
from __future__ import annotations

import math

import numpy as np

from .settings import CONTACT_SETTLE, LANDING_SETTLE


def after_changes(t, changed, window):
    """Samples within ``window`` s after a sample where ``changed`` is True (the first sample counts)."""
    near = np.zeros(len(t), bool)
    for t0 in t[np.flatnonzero(changed)]:
        near |= (t >= t0) & (t <= t0 + window + 1e-12)
    return near


def cop_errors(r, exclude=None):
    """|cop - delta| [m] of a MuJoCo run, without the samples ``exclude`` marks: MuJoCo's CoP, the
    plant's (``cop_true`` where the controller sensed and ``cop`` is its sole sensor's)."""
    err = np.abs(r.columns.get("cop_true", r.cop) - r.delta)
    return err if exclude is None else err[~exclude]


def contact_changes(r):
    changed = np.ones(len(r.t), bool)
    changed[1:] = r.contacts[1:] != r.contacts[:-1]
    return changed


def saturation_changes(r):
    changed = np.ones(len(r.t), bool)
    changed[1:] = r.delta_saturated[1:] != r.delta_saturated[:-1]
    return changed


def cop_summary(r):
    """max, RMS and 99th percentile of |cop - delta|: over the samples outside the LANDING_SETTLE s
    after each landing (a biped's start, double support, counts as one; a leg has none), and
    ``_settled`` also without the CONTACT_SETTLE s after each change of the set of contact points
    (the start included); ``cop_error_max_all`` over every sample. The stance foot's largest pitch
    and slip."""
    landed = r.columns.get("landing")
    landing = np.zeros(len(r.t), bool) if landed is None else after_changes(r.t, landed, LANDING_SETTLE)
    settling = landing | after_changes(r.t, contact_changes(r), CONTACT_SETTLE)
    out = {"cop_error_max_all": error_figures(cop_errors(r))[0]}
    for label, exclude in (("", landing), ("_settled", settling)):
        for key, value in zip(("max", "rms", "p99"), error_figures(cop_errors(r, exclude))):
            out[f"cop_error_{key}{label}"] = value
    out["foot_pitch_max"] = float(np.abs(r.foot_pitch).max())
    out["foot_slip_max"] = float(np.abs(r.foot_slip).max())
    return out


def error_figures(err):
    """(max, RMS, 99th percentile) of the finite errors, NaN if none."""
    err = err[np.isfinite(err)]
    if not err.size:
        return math.nan, math.nan, math.nan
    return float(err.max()), float(np.sqrt(np.mean(err ** 2))), float(np.percentile(err, 99))


def summary_rows(r):
    """The CoP rows `zmpkit simulate --engine mujoco` adds to the table."""
    s = r.summary
    landings = f" (without {LANDING_SETTLE * 1e3:g} ms after each landing)" if "landing" in r.columns else ""
    return {
        "CoP - delta max, every sample [mm]": f"{s['cop_error_max_all'] * 1e3:.4f}",
        f"CoP - delta max / RMS / p99{landings} [mm]": f"{s['cop_error_max'] * 1e3:.4f} / "
                                                     f"{s['cop_error_rms'] * 1e3:.4f} / {s['cop_error_p99'] * 1e3:.4f}",
        f"  without {CONTACT_SETTLE * 1e3:g} ms after contact changes [mm]":
            f"{s['cop_error_max_settled'] * 1e3:.4f} / {s['cop_error_rms_settled'] * 1e3:.4f} / "
            f"{s['cop_error_p99_settled'] * 1e3:.4f}",
        "foot pitch max [rad]": f"{s['foot_pitch_max']:.2e}",
        "foot slip max [mm]": f"{s['foot_slip_max'] * 1e3:.2e}",
    }


def plot_cop(r, path=None):
    """The MuJoCo run ``r`` in the compiled engine's figure (:func:`zmpkit.runtime.plots.figure`,
    its title naming MuJoCo), plus the centre of pressure MuJoCo's contact forces measure on the ZMP
    panel; written to ``path`` if given."""
    from .. import plots
    fig = plots.figure(r)
    zmp = fig.axes[2]
    zmp.plot(r.t, r.cop * 1e3, "--", lw=0.8, color="C3", label="CoP measured (MuJoCo contact forces)")
    plots.legend(zmp)
    return plots.written(fig, path)
