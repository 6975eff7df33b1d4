"""The paper's figures from simulation results (matplotlib, imported only when plotting).

No backend is forced: in Jupyter the figures show inline, and headless (no display) matplotlib
picks its file backend by itself; with a ``path`` the figure is written and closed.

Every axis is labelled in the paper's words with its unit and reads without offset or scientific
notation (:func:`written`), each step instant is in the legend, and each title names the model and
what was asked (issue 33)."""
from __future__ import annotations

import numpy as np

from . import walk
STEP = "step (support exchange)"  # the legend's name of the grey lines at the step instants
HEIGHT_SPAN_MM = 1.0  # the height panel spans at least y_ref +- this: a height held to a micrometre reads flat


def pyplot():
    """``matplotlib.pyplot``, imported on first use: the runtime loads matplotlib only when it plots."""
    import matplotlib.pyplot as plt
    return plt


def _count(n, noun):
    return f"{n} {noun}{'' if n == 1 else 's'}"


def _model_words(r):
    """The model, its engine if not the compiled one, and the paper's section, e.g.
    ``articulated in MuJoCo, Section 4.1``."""
    from . import manifest
    section = manifest()["models"][r.name]["section"]
    engine = " in MuJoCo" if r.options.get("engine") == "mujoco" else ""
    return f"{r.name}{engine}, Section {section}"


def walk_title(r, what):
    """A walk figure's title: the model and ``what`` it shows, then the speed asked and what the run
    did: how long it ran, the support exchanges drawn, and its outcome in words (walk.outcome: the
    steps asked walked, or the step and time and event that stopped it)."""
    o = r.options
    return (f"{_model_words(r)}: {what}\n"
            f"v_ref {o['v_ref']:g} m/s; ran {r.t[-1]:.2f} s, {_count(r.steps, 'support exchange')}: "
            f"{walk.outcome(r, explain=False)}")


def legend(ax):
    """A panel's legend, upper left in 8 pt, as in the paper's Figure 9."""
    return ax.legend(loc="upper left", fontsize=8)


def _walk_figure(r, zmp_label):
    """Three axes: trunk x and y with their references, and the ZMP axis with the sole shaded."""
    plt = pyplot()
    o = r.options
    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(8, 7))
    axes[0].plot(r.t, r.x, label="trunk x")
    axes[0].plot(r.t, r.x[0] + o["v_ref"] * r.t, "--", label=f"x_ref = x(0) + v_ref t, v_ref {o['v_ref']:g} m/s")
    axes[0].set_ylabel("trunk position x [m]")
    y_ref = o["y_ref"] * 1e3
    axes[1].plot(r.t, r.y * 1e3, label="trunk y")
    axes[1].axhline(y_ref, ls="--", color="C1", label=f"y_ref = {y_ref:g} mm")
    lo, hi = axes[1].get_ylim()
    axes[1].set_ylim(min(lo, y_ref - HEIGHT_SPAN_MM), max(hi, y_ref + HEIGHT_SPAN_MM))
    axes[1].set_ylabel("trunk height y [mm]")
    axes[2].axhspan(o["heel"] * 1e3, o["toe"] * 1e3, color="0.9", label="sole (heel to toe)")
    axes[2].set_ylabel(zmp_label)
    axes[2].set_xlabel("time [s]")
    return fig, axes


def _finish(fig, axes, r, title, path):
    """Step instants marked (the first in the legend), legends, the title; written and closed if ``path``."""
    for ax in axes:
        for i, ts in enumerate(r.step_times):
            ax.axvline(ts, color="0.7", lw=0.5, label=STEP if i == 0 else "_step")
        legend(ax)
    fig.suptitle(title)
    return written(fig, path)


def plain(fig):
    """Every axis of ``fig`` (a colour bar's too) without offset or scientific notation: each tick
    reads as the value it marks (a "+2.4e2" over a +-0.004 mm height scale hid the height label)."""
    from matplotlib.ticker import ScalarFormatter
    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            formatter = axis.get_major_formatter()
            if isinstance(formatter, ScalarFormatter):
                formatter.set_useOffset(False)
                formatter.set_scientific(False)


def written(fig, path):
    """``fig`` in plain ticks (:func:`plain`) and laid out; if ``path``, written there at 100 dpi
    (through outputs.write: all or nothing, a device streamed, a read-only target refused) and closed."""
    plain(fig)
    fig.tight_layout()
    if path:
        from . import outputs
        try:
            outputs.write(path, lambda tmp: fig.savefig(tmp, dpi=100))
        finally:
            pyplot().close(fig)
    return fig


def figure9(r, path=None):
    """Analog of Figure 9: trunk x and y with their references, and the ZMP delta with the sole
    shaded and the step instants marked."""
    fig, axes = _walk_figure(r, "ZMP position delta [mm],\nfrom the stance ankle")
    axes[2].plot(r.t, r.delta * 1e3, label="ZMP delta")
    return _finish(fig, axes, r, walk_title(r, "ZMP manipulation walk (Figure 9)"), path)


def zmp_figure(r, path=None):
    """A biped's walk: trunk x and y with their references, and the plant's actual ZMP beside the
    commanded delta against the sole (shaded; the margin's interval dashed), the steps marked."""
    o = r.options
    fig, axes = _walk_figure(r, "ZMP position [mm],\nfrom the stance ankle")
    if o["margin"] > 0:
        for i, edge in enumerate((o["heel"] + o["margin"], o["toe"] - o["margin"])):
            axes[2].axhline(edge * 1e3, ls="--", color="0.5", lw=0.8,
                            label=f"sole less the margin ({o['margin'] * 1e3:g} mm)" if i == 0 else "_margin")
    axes[2].plot(r.t, r.delta * 1e3, label="delta, the commanded ZMP")
    axes[2].plot(r.t, r.zmp * 1e3, label="the plant's actual ZMP", lw=0.8)
    return _finish(fig, axes, r, walk_title(r, f"{o['controller']} controller"), path)


def figure(r, path=None):
    """The figure of a run, as ``zmpkit simulate --plot`` draws it (MuJoCo's adds its CoP to it): a
    biped's walk (it records the plant's actual ZMP) :func:`zmp_figure`, a leg's :func:`figure9`,
    the point mass's Figure 3 (:func:`ramp_figure`)."""
    if "stepped" not in r.columns:
        return ramp_figure(r, path)
    return (zmp_figure if "zmp" in r.columns else figure9)(r, path)


def figure3(section2, simulated, path=None, title="point mass (Section 2, Figure 3): its ZMP on a ramp"):
    """Analog of Figure 3: Section 2's closed-form x(t) against a simulated point mass whose ZMP
    follows the ramp. ``section2`` is (t, x_closed_form, delta_ramp), ``simulated`` (t, x). Without
    the closed form (``section2`` None: sympy derives it, and the runtime does not import sympy)
    ``simulated`` is (t, x, delta_ramp), as :func:`zmpkit.runtime.walk.ramp_point_mass` returns it."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 4))
    if section2 is None:
        t, _, ramp = simulated
    else:
        t, x_cf, ramp = section2
        ax.plot(t, x_cf, label="mass x(t), Section 2 closed form")
    ax.plot(simulated[0], simulated[1], "--", label="mass x, simulated (eq 8, RK4)")
    ax.plot(t, ramp, ":", label="ZMP delta(t), the ramp")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("horizontal position [m]")
    ax.legend()
    ax.set_title(title, fontsize="medium")
    return written(fig, path)


def ramp_figure(r, path=None):
    """Figure 3 for a point-mass run ``r``: Section 2's ramp (:func:`zmpkit.runtime.walk.ramp_point_mass`,
    the ZMP from delta_lo to delta_hi over T, its defaults) from the run's initial x, x velocity and
    height (held constant, as Section 2 assumes) under the run's g, drawn by :func:`figure3`."""
    from . import load
    g = load(r.name, **r.options["params"]).parameters["g"]
    t, x, ramp = walk.ramp_point_mass(x0=r.x[0], v0=r.vx[0], y=r.y[0], g=g)
    title = (f"{_model_words(r)} (Figure 3): the ZMP ramped {ramp[0] * 1e3:g} to {ramp[-1] * 1e3:g} mm in {t[-1]:g} s\n"
             f"from x(0) {r.x[0]:g} m, xd(0) {r.vx[0]:g} m/s, height {r.y[0]:g} m, g {g:g} m/s^2")
    return figure3(None, (t, x, ramp), path, title=title)


def animate(r, path, model, fps=25):
    """A stick-figure GIF of the walk: the links as declared (``NAME_skeleton``: the stance leg,
    and a biped's swing leg, whose foot becomes the stance foot at each landing), the trunk, the
    sole, and the ZMP as a moving dot (a biped's: the plant's actual ZMP)."""
    plt = pyplot()
    from matplotlib.animation import FuncAnimation, PillowWriter

    o = r.options
    every = max(1, int(round(1.0 / (fps * o["dt"]))))
    frames = range(0, len(r.t), every)
    fig, ax = plt.subplots(figsize=(8, 3))
    ax.set_aspect("equal")
    ax.set_xlim(r.x.min() - 0.15, r.x.max() + 0.15)
    ax.set_ylim(-0.02, max(r.y.max(), o["y_ref"]) + 0.08)
    ax.axhline(0, color="k", lw=0.8)
    # the declared skeleton of every sample drawn, in the stance-ankle frame: one polyline per output
    # of NAME_skeleton (a leg: ankle, joints, trunk; a biped also trunk, swing joints, swing foot)
    drawn = model.skeleton(r.q[list(frames)])
    legs = [np.asarray(points).reshape(len(frames), -1, 2) for points in (drawn if isinstance(drawn, tuple) else (drawn,))]
    lines = [ax.plot([], [], "-o", color=f"C{4 * i}", lw=2)[0] for i in range(len(legs))]
    sole_line, = ax.plot([], [], "-", color="C2", lw=4)
    trunk_dot, = ax.plot([], [], "s", color="C3", ms=12)
    zmp_dot, = ax.plot([], [], "o", color="C1", ms=6)
    title = ax.set_title("")
    zmp = r.zmp if "zmp" in r.columns else r.delta
    index = {k: i for i, k in enumerate(frames)}

    def draw(k):
        for line, points in zip(lines, legs):
            pts = points[index[k]] + [r.foot[k], 0]
            line.set_data(pts[:, 0], pts[:, 1])
        sole_line.set_data([r.foot[k] + o["heel"], r.foot[k] + o["toe"]], [0, 0])
        trunk_dot.set_data([r.x[k]], [r.y[k]])
        zmp_dot.set_data([r.foot[k] + zmp[k]], [0])
        title.set_text(f"{r.name}  t = {r.t[k]:.2f} s")
        return (*lines, sole_line, trunk_dot, zmp_dot, title)

    from . import outputs
    try:
        outputs.write(path, lambda tmp: FuncAnimation(fig, draw, frames=frames, blit=True).save(
            tmp, writer=PillowWriter(fps=fps)))
    finally:
        plt.close(fig)
