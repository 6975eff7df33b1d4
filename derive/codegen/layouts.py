"""The one owner of every layout that the compiled rollouts and Python share.

A rollout kind (``leg``: the walking legs of Section 4; ``biped``: the whole robot with massive
legs, plant and controller apart (issue 9); ``point_mass``: Sections 2-3) has
options (those marked ``packed`` travel to C, in this order, in one ``opt`` vector), record
columns (one row per sample), constants, a horizon rule, and its controller step's ports, the
arguments that begin a support phase and the memory it carries (``controller``: NAME_controller_step,
the only controller step, which its rollout, the MuJoCo loop and an embedded loop call; NAME_events,
the one event check, reads a record row). The events are common to all kinds. The templates render the C enums from this table, ``manifest.json`` carries it, and the
runtime packs options, names events and reads records from the manifest alone.

A default or bound is a number, ``None`` (the model's gait gives it), or ``(option, factor)``:
that option's value times the factor (``step_trigger`` defaults to half the step length).
Sizes are 1, ``"n"`` (the model's coordinate count), a multiple of it (``"2n"``) or ``"n_p"`` (its
parameter count).
"""
from __future__ import annotations

from dataclasses import asdict, dataclass
from math import inf


@dataclass(frozen=True)
class Option:
    name: str
    doc: str
    kind: str = "real"  # real | count | choice | vector | params
    default: object = None  # a value, None (from the model's gait), or (option, factor)
    low: object = -inf
    high: object = inf
    strict: bool = False  # low is excluded
    choices: tuple = ()
    packed: bool = True  # travels to C in the opt vector
    computed: bool = False  # set by the runtime (the initial state), not by the user
    size: object = 1
    flag: bool = True  # a `zmpkit simulate` flag
    unit: str = ""  # the value's unit (SI), shown by `zmpkit simulate --help`; "" for a pure number


@dataclass(frozen=True)
class Column:
    name: str
    doc: str
    size: object = 1
    kind: str = "real"  # real | bool


EVENTS = (
    ("none", "the walk completed its steps (the point mass: its duration)"),
    ("foot_lift", "the vertical reaction would not be positive (beta <= 0, f_y <= 0): the foot lifts"),
    ("singular", "the leg's Jacobian is near singular: |det J| < singular_min |J1| |J2|"),
    ("unreachable", "no stance configuration puts the trunk where it is (out of the leg's reach)"),
    ("out_of_range", "a coordinate left its declared range (the prismatic leg's length)"),
    ("fell", "the trunk is below y_min"),
    ("tip", "the plant's actual ZMP left the sole [heel, toe]: the foot would rotate"),
    ("slip", "the horizontal ground reaction exceeds mu times the vertical: the foot would slide"),
    ("scuff", "the swing foot went below the ground before landing"),
    ("not_finite", "a state or input is not finite"),
    ("timeout", "the steps were not completed in the time allowed"),
    ("interrupted", "stopped by the caller (Ctrl-C): the binding raises KeyboardInterrupt"),
)

# the start, packed: NAME_initial_state solves the rollout's initial state from them in C
STATE = (Option("x0", "initial trunk x, from the stance ankle", unit="m", default=0.0, low=-1.0, high=1.0),
         Option("y0", "initial trunk y", unit="m", default=("y_ref", 1.0), low=0.0, strict=True),
         Option("vx0", "initial trunk x velocity", unit="m/s", default=0.0, low=-1.0, high=1.0),
         Option("vy0", "initial trunk y velocity", unit="m/s", default=0.0, low=-1.0, high=1.0))
# the controller's parameters, packed: the controller step reads its own (a biped's may differ from the plant's)
P_CTL = Option("p_ctl", "the controller's parameters (the plant's; a biped's from controller_params)", kind="vector",
               size="n_p", computed=True, flag=False)
# the sole margin, the one declaration of every kind with a sole: the controller keeps delta in the narrowed sole
MARGIN = Option("margin", "sole margin: delta is saturated to [heel + margin, toe - margin]", unit="m", default=0.0,
                low=0.0, high=0.5)
PARAMS = Option("params", "parameter overrides by name, e.g. {'m': 1.2} (flag: --param m=1.2, repeatable)",
                kind="params", default={}, packed=False)

LEG = dict(
    options=(
        Option("dt", "integration step (RK4, the control held over a step)", unit="s", default=1e-3, low=1e-6,
               high=0.05),
        Option("steps", "steps to walk", kind="count", default=20, low=1, high=10_000),
        Option("v_ref", "reference speed", unit="m/s", low=0.0, high=10.0, strict=True),
        Option("y_ref", "reference trunk height", unit="m", low=0.0, high=10.0, strict=True),
        Option("step_length", "step length", unit="m", low=0.0, high=10.0, strict=True),
        Option("heel", "sole's rear edge from the ankle", unit="m", low=-1.0, high=1.0),
        Option("toe", "sole's front edge from the ankle", unit="m", low=-1.0, high=1.0),
        Option("k_px", "position gain of beta xdd = -k_px (x - x_ref) - k_vx (xd - v_ref)", low=0.0, high=1e6, strict=True),
        Option("k_vx", "velocity gain of the horizontal closed loop", low=0.0, high=1e6, strict=True),
        Option("k_py", "position gain of c ydd = -k_py (y - y_ref) - k_vy yd", low=0.0, high=1e6, strict=True),
        Option("k_vy", "velocity gain of the vertical closed loop", low=0.0, high=1e6, strict=True),
        Option("law", "derived (eq 29 as derived) or printed (eq 29 as printed: k_px negated, no v_ref)",
               kind="choice", default="derived", choices=("derived", "printed")),
        Option("y_min", "fall height: the walk ends (fell) below it", unit="m", low=0.0),
        Option("singular_min", "singularity bound of |det J| / (|J1| |J2|)", low=0.0, high=1.0),
        Option("step_trigger", "how far past the stance ankle the trunk is when the swing foot lands", unit="m",
               default=("step_length", 0.5), low=("step_length", -0.5),
               high=("step_length", 1.0)),
        P_CTL,
        MARGIN,
        *STATE,
        Option("q_guess", "starting guess of the inverse kinematics for the initial stance", kind="vector",
               size="n"),
        PARAMS,
    ),
    record=(
        Column("t", "time [s]"), Column("x", "trunk x, world frame [m]"), Column("y", "trunk y [m]"),
        Column("vx", "trunk x velocity [m/s]"), Column("vy", "trunk y velocity [m/s]"),
        Column("foot", "stance ankle x, world frame [m]"), Column("delta", "the ZMP commanded, from the ankle [m]"),
        Column("u", "the free input of eqs 25-26"), Column("delta_saturated", "delta at the sole's edge", kind="bool"),
        Column("stepped", "the swing foot landed at this sample", kind="bool"),
        Column("tau", "generalised forces", size="n"), Column("q", "coordinates", size="n"),
        Column("dq", "velocities", size="n"),
    ),
    constants=dict(newton_iterations=50, newton_tolerance=1e-12),
    state="2n",  # the rollout's state s = (q, dq), which NAME_initial_state solves
    horizon=dict(rule="walk", factor=3.0, margin=2.0, cap=600.0),
    behind=(("heel", "toe"), ("y_min", "y_ref")),  # (a, b): option a must be less than option b
    # NAME_controller_step: the law of eqs 29-30 (NAME_control) at the reference x_ref0 + v_ref t - foot
    controller=dict(
        inputs=(Column("q", "coordinates", size="n"), Column("dq", "velocities", size="n"),
                Column("t", "time [s]: the trunk's reference is x_ref0 + v_ref t - foot")),
        outputs=(Column("tau", "generalised forces", size="n"),
                 Column("delta", "the ZMP commanded, from the stance ankle [m]"),
                 Column("u", "the free input of eqs 25-26")),
        begin=(Column("foot", "the stance ankle's x, world frame [m]"),),
        memory=(Column("foot", "the stance ankle's x, world frame [m]"),
                Column("x_ref0", "the trunk's x at the walk's start (the reference's origin), world frame [m]")),
    ),
)

LATENCY_MAX = 2  # samples a biped's observer carries a late measurement forward, at most (its memory's torques)
_NOT_BIPED = ("law", "p_ctl", "margin")  # the printed law is the massless leg's; p_ctl and margin come later in
# a biped's opt
BIPED = dict(
    options=(
        *(o for o in LEG["options"] if o.name not in _NOT_BIPED and o is not PARAMS),
        Option("controller", "mass_aware (the ZMP exactly at delta, every body's inertia included) or massless "
               "(the paper's law of the massless model; the swing leg under its own servo)", kind="choice",
               default="mass_aware", choices=("mass_aware", "massless")),
        MARGIN,
        Option("clearance", "swing foot's highest point above the ground", unit="m", default=0.02, low=0.0, high=0.2),
        Option("sink", "how far below the ground the swing foot's path ends (in MuJoCo, so that the landing "
               "foot takes load; default there 3e-5)", unit="m", default=0.0, low=0.0, high=1e-2),
        Option("mu", "friction coefficient of the stance foot: slip if |f_x| > mu f_y", default=0.6, low=0.0,
               strict=True),
        Option("k_ps", "swing servo position gain: ddq_s = ddq_s_ref + k_ps (q_s_ref - q_s) + k_vs (...)", low=0.0,
               strict=True),
        Option("k_vs", "swing servo velocity gain", low=0.0, strict=True),
        Option("observer", "the state observer's bandwidth: the law reads the state predicted through the "
               "controller's model and corrected by the measured q (0: the measurement as given; at most "
               "observer_max / dt, the constant)", unit="rad/s", default=0.0, low=0.0, high=1e6),
        Option("latency", "control samples the measured state is late: the observer carries its estimate "
               "forward over the torques applied since (observer > 0; the compiled rollout's own state is never "
               "late: there it only costs)", kind="count", default=0, low=0, high=LATENCY_MAX),
        Option("viscous", "plant's viscous friction per coordinate", unit="force per unit velocity", kind="vector",
               size="n", default=0.0, low=0.0),
        Option("coulomb", "plant's Coulomb friction per coordinate", unit="force", kind="vector", size="n", default=0.0,
               low=0.0),
        P_CTL,
        PARAMS,
        Option("controller_params", "the controller's parameter overrides by name (default: the plant's, params; "
               "flag: --controller-param m_link=0, repeatable)", kind="params", default={}, packed=False),
    ),
    record=(
        *(c for c in LEG["record"] if c.name not in ("u", "tau", "q", "dq")),
        Column("zmp", "the plant's actual ZMP, from its accelerations and torques, from the stance ankle [m]"),
        Column("f_x", "horizontal ground reaction on the stance foot [N]"),
        Column("f_y", "vertical ground reaction on the stance foot [N]"),
        Column("phase", "the trunk's progress through the step, 0 at lift to 1 at landing"),
        Column("swing_x", "swing foot x, world frame [m]"), Column("swing_y", "swing foot height [m]"),
        *(c for c in LEG["record"] if c.name in ("tau", "q", "dq")),
    ),
    # zmp_tolerance: how far past the sole's edge the actual ZMP may be (rounding) before it tips;
    # ground_tolerance: how far below the ground the swing foot may be (tracking) before it scuffs;
    # observer_max: the largest observer bandwidth times dt (the estimator's gain sqrt(2) w dt stays below 0.71);
    # latency_max: the largest latency (LATENCY_MAX), which NAME_observe clamps an opt's to
    constants=dict(newton_iterations=50, newton_tolerance=1e-12, zmp_tolerance=1e-9, ground_tolerance=1e-3,
                   observer_max=0.5, latency_max=LATENCY_MAX),
    state=LEG["state"],
    horizon=LEG["horizon"],
    behind=LEG["behind"],
    # The controller step (NAME_controller_step in NAME_rollout.c, one call per sample; the rollout's and
    # MuJoCo's): its ports besides opt and memory, and the memory it carries from sample to sample.
    controller=dict(
        inputs=(Column("q", "coordinates (stance 0, 1; swing 2, 3)", size="n"), Column("dq", "velocities", size="n"),
                Column("t", "time [s]: the trunk's reference is x0 + v_ref t - foot")),
        outputs=(Column("tau", "generalised forces", size="n"),
                 Column("delta", "the ZMP commanded, from the stance ankle [m]"),
                 Column("sigma", "the trunk's progress through the step, 0 at lift to 1 at landing"),
                 Column("foot_ref", "the swing foot's reference (x, y), from the stance ankle [m]", size=2)),
        begin=(Column("foot", "the stance ankle's x, world frame [m]"),
               Column("rear", "where the swing foot lifts, from the stance ankle [m]"),
               Column("x_start", "the trunk's x at the phase's start, from the stance ankle [m]")),
        memory=(Column("dq_prev", "the velocities of the last sample (the accelerations by finite difference)",
                       size="n"),
                Column("vx_prev", "the trunk's x velocity of the last sample"),
                Column("fresh", "1 at a support phase's first sample (no last sample: accelerations 0)", kind="bool"),
                Column("foot", "the stance ankle's x, world frame [m]"),
                Column("rear", "where the swing foot lifted, from the stance ankle [m]"),
                Column("x_start", "the trunk's x at the phase's start, from the stance ankle [m]"),
                Column("q_hat", "the observer's coordinates, at the instant the measurement is of", size="n"),
                Column("dq_hat", "the observer's velocities, at the instant the measurement is of", size="n"),
                Column("tau_past", "the torques of the last latency_max + 1 samples, the latest first",
                       size=f"{LATENCY_MAX + 1}n"),
                Column("held", "how many of tau_past this support phase has filled (0 to latency_max + 1)")),
    ),
)

POINT_MASS = dict(
    options=(
        Option("dt", "integration step (RK4)", unit="s", default=1e-3, low=1e-6, high=0.05),
        Option("law", "velocity (eq 14: xd -> v_ref) or regulation (eq 18: x -> x_ref)", kind="choice",
               choices=("velocity", "regulation")),
        Option("v_ref", "velocity reference of eq 14", unit="m/s", low=-100.0, high=100.0),
        Option("x_ref", "position reference of eq 18", unit="m", low=-100.0, high=100.0),
        Option("h_ref", "height reference of eq 9", unit="m", low=0.0, high=100.0, strict=True),
        P_CTL,
        Option("duration", "simulated time", unit="s", low=0.0, high=1e4, strict=True),
        Option("x0", "initial x", unit="m", default=0.0, low=-100.0, high=100.0),
        Option("y0", "initial y", unit="m", low=0.0, high=100.0, strict=True),
        Option("vx0", "initial x velocity", unit="m/s", default=0.0, low=-100.0, high=100.0),
        Option("vy0", "initial y velocity", unit="m/s", default=0.0, low=-100.0, high=100.0),
        PARAMS,
    ),
    record=(
        Column("t", "time [s]"), Column("x", "x [m]"), Column("y", "y [m]"), Column("vx", "x velocity [m/s]"),
        Column("vy", "y velocity [m/s]"), Column("delta", "the ZMP [m]"), Column("f_y", "vertical reaction [N]"),
    ),
    constants={},
    state="n",  # (x, y, xd, yd), its coordinates
    horizon=dict(rule="duration"),
    behind=(),
    # NAME_controller_step: eq 14 or eq 18 (option law) and eq 9 at the state; it carries no memory
    controller=dict(
        # the state (x, y, xd, yd) as the record's columns of the same names, so that a step is
        # replayed from a record by name, as every kind's is
        inputs=(Column("x", "x [m]"), Column("y", "y [m]"), Column("vx", "x velocity [m/s]"),
                Column("vy", "y velocity [m/s]")),
        outputs=(Column("delta", "the ZMP [m]"), Column("f_y", "vertical reaction [N]")),
        begin=(), memory=(),
    ),
)

KINDS = {"leg": LEG, "biped": BIPED, "point_mass": POINT_MASS}


def gait_options(kind):
    """The options of rollout ``kind`` a user may give whose default is the model's gait's (they have
    none of their own): a model whose gait lacks one cannot run at the defaults."""
    return tuple(o.name for o in KINDS[kind]["options"] if not o.computed and o.kind != "params" and o.default is None)
MAX_SAMPLES = 20_000_000  # about 2.5 GB of records for a leg: refuse more rather than exhaust memory


def resolve_size(size, n, n_p):
    """An item's size: a number, or "n" or "n_p" for the model's (see the module's docstring)."""
    if isinstance(size, str) and size[:-1].isdigit() and size.endswith("n"):  # "2n", "3n": a multiple of n
        return int(size[:-1]) * n
    return {"n": n, "n_p": n_p}.get(size, size)


def offsets(items, n, n_p):
    """[(name, offset, size)] of options (packed only) or columns laid end to end, for n coordinates
    and n_p parameters."""
    out, at = [], 0
    for item in items:
        if isinstance(item, Option) and not item.packed:
            continue
        size = resolve_size(item.size, n, n_p)
        out.append({"name": item.name, "offset": at, "size": size})
        at += size
    return out, at


def model_layout(kind, n, n_p):
    """The concrete layout of one model's rollout: offsets of the packed options and the columns."""
    layout = KINDS[kind]

    def laid(items):  # one model's counts, the same for every part
        return offsets(items, n, n_p)
    options, n_opt = laid(layout["options"])
    record, width = laid(layout["record"])
    out = {"kind": kind, "options": options, "n_opt": n_opt, "record": record, "width": width,
           "n_state": resolve_size(layout["state"], n, n_p)}
    ports = layout["controller"]  # the controller step's ports, begin arguments and memory, for this model
    memory, n_memory = laid(ports["memory"])
    out["controller"] = {"inputs": laid(ports["inputs"])[0], "outputs": laid(ports["outputs"])[0],
                         "begin": laid(ports["begin"])[0], "memory": memory, "n_memory": n_memory}
    return out


def manifest_tables():
    """What the manifest carries of this table: every kind's options, columns, constants, horizon,
    and the events."""
    def plain(item):
        d = asdict(item)
        for key in ("low", "high"):
            if d.get(key) in (inf, -inf):
                d[key] = None
        return d
    kinds = {kind: {"options": [plain(o) for o in layout["options"]],
                    "record": [plain(c) for c in layout["record"]],
                    "constants": layout["constants"], "horizon": layout["horizon"],
                    "behind": [list(pair) for pair in layout["behind"]],
                    "controller": {key: [plain(c) for c in ports] for key, ports in layout["controller"].items()}}
             for kind, layout in KINDS.items()}
    return {"rollouts": kinds, "events": [{"code": i, "name": n, "doc": d} for i, (n, d) in enumerate(EVENTS)],
            "max_samples": MAX_SAMPLES}
