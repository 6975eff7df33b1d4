"""A biped's compiled controller step (NAME_controller_step, generated/NAME_rollout.c) from Python
(zmpkit.runtime.controller): the rollout's own step, sample for sample; against the Python reference
(tests/support/reference_biped.py) at the states of a walk; its memory; its errors.

Replayed over a compiled walk's recorded states, the step gives the rollout's tau, delta and phase
exactly (measured: bit-identical) through the first support phase. Past a landing its memory is
begun from the record (the landing's foot, rear and trunk as recorded, which round differently from
the rollout's own), so there it agrees to rounding: measured <= 1.1e-11 of a column's largest value
(articulated_biped, massless); the bound is 1e-9. The reference, which writes the path's polynomials
by hand, agrees to <= 2.9e-15; the bound is 1e-13."""
import numpy as np
import pytest

from support import kinds, reference_biped
from zmpkit import runtime
from zmpkit.runtime import walk
from zmpkit.runtime.controller import Controller, trunk_regularity

BIPEDS = kinds.compiled("biped")
LAWS = ["mass_aware", "massless"]
REL_TOL = 1e-9  # the replay past a landing
REF_TOL = 1e-13  # the reference


def replay(step, begin, r):
    """step(q, dq, t) over r's samples, begin(foot, rear, x_start) at each landing: (tau, delta, sigma)."""
    out = []
    for k in range(len(r.t)):
        if r.stepped[k]:
            begin(r.foot[k], r.foot[k - 1] - r.foot[k], r.x[k] - r.foot[k])
        event, tau, delta, sigma, _ = step(r.q[k], r.dq[k], r.t[k])
        assert event is None, (k, event)
        out.append(np.concatenate([tau, [delta, sigma]]))
    return np.array(out)


def relative(got, want):
    return np.max(np.abs(got - want), axis=0) / np.maximum(np.max(np.abs(want), axis=0), 1e-300)


@pytest.mark.parametrize("law", LAWS)
@pytest.mark.parametrize("name", BIPEDS)
def test_the_compiled_step_is_the_rollouts(name, law):
    r = walk.simulate(name, controller=law, steps=2, margin=0.01)
    if len(r.t) < 50:
        pytest.fail(f"{name} {law}: the walk ended at {r.event}, too early to replay")
    c = Controller(name, **r.options)
    got = replay(c, c.begin, r)
    want = np.column_stack([r.tau, r.delta, r.phase])
    first = np.flatnonzero(r.stepped)[0] if r.stepped.any() else len(r.t)
    assert np.array_equal(got[:first], want[:first])  # the same function on the same memory
    assert np.max(relative(got, want)) <= REL_TOL


@pytest.mark.parametrize("law", LAWS)
@pytest.mark.parametrize("name", BIPEDS)
def test_the_compiled_step_against_the_python_reference(name, law):
    r = walk.simulate(name, controller=law, steps=2, margin=0.01)
    c = Controller(name, **r.options)
    ref = reference_biped.Controller(name, c.options, walk.model_rollout(name)[1]["constants"])
    compiled, python = replay(c, c.begin, r), replay(ref.step, ref.begin, r)
    assert np.max(relative(compiled, python)) <= REF_TOL


def test_the_memory_is_the_manifests_and_advances():
    r = walk.simulate("articulated_biped", steps=1)
    c = Controller("articulated_biped")
    layout = runtime.manifest()["models"]["articulated_biped"]["rollout"]["controller"]
    assert len(c.memory) == layout["n_memory"] == sum(s["size"] for s in layout["memory"])
    assert c.state["fresh"] == 1 and c.state["rear"] == -c.options["step_length"]
    c(r.q[0], r.dq[0], 0.0)
    assert c.state["fresh"] == 0 and np.array_equal(c.state["dq_prev"], r.dq[0])
    c.begin(0.1, -0.05, 0.02)
    assert (c.state["foot"], c.state["rear"], c.state["x_start"], c.state["fresh"]) == (0.1, -0.05, 0.02, 1)


def test_a_new_controller_begins_its_first_support_at_the_start_with_a_clear_memory_and_a_fixed_opt():
    """Controller(name, **options) begins at the rollout's start: the stance ankle at 0, the swing
    foot a step behind, the trunk at x0; the rest of its memory zero; its opt vector read-only (it is
    the options as checked, shared by every step) and the rollout's own packing of them."""
    c = Controller("articulated_biped", x0=0.01, step_length=0.12)
    assert (c.state["foot"], c.state["rear"], c.state["x_start"], c.state["fresh"]) == (0.0, -0.12, 0.01, 1.0)
    assert c.state["vx_prev"] == 0 and not c.state["dq_prev"].any()
    assert c.opt.flags.writeable is False and c.options == walk.walk_options("articulated_biped", x0=0.01,
                                                                              step_length=0.12)
    entry, table = walk.model_rollout("articulated_biped")
    model = runtime.load("articulated_biped")
    values = {**c.options, **walk.computed_options("biped", model, c.options, table["constants"])}
    assert np.array_equal(c.opt, walk.pack(table, entry["rollout"], values))
    light = Controller("articulated_biped", controller_params={"m_link": 0.1})
    assert not np.array_equal(light.opt, c.opt)  # the controller's parameters are packed


@pytest.mark.parametrize("name", [kinds.compiled("leg")[0], kinds.compiled("biped")[0]])  # a model of each walking kind
def test_start_begins_the_first_support_again_whatever_was_stepped_since(name):
    """start() puts the memory back at the rollout's start (NAME_controller_start, as a new
    Controller's) after steps and a begin elsewhere: the MuJoCo driver settles under the first
    sample's torques, then walks from the start; the steps after it are a new controller's."""
    r = walk.simulate(name, steps=1)
    fresh, c = Controller(name), Controller(name)
    c(r.q[0], r.dq[0], 0.0)
    c(r.q[5], r.dq[5], 5 * r.options["dt"])
    c.begin(*[0.3] * len(walk.model_rollout(name)[0]["rollout"]["controller"]["begin"]))  # a phase elsewhere
    assert not np.array_equal(c.memory, fresh.memory)
    c.start()
    assert np.array_equal(c.memory, fresh.memory)
    for k in (0, 1, 2):
        a, b = c(r.q[k], r.dq[k], k * r.options["dt"]), fresh(r.q[k], r.dq[k], k * r.options["dt"])
        assert a[0] == b[0] is None and all(np.array_equal(x, y) for x, y in zip(a[1:], b[1:]))


def test_an_unreachable_path_leaves_the_memory_and_writes_no_torque():
    r = walk.simulate("articulated_biped", steps=1)
    c = Controller("articulated_biped")
    c.begin(0.0, -5.0, 0.0)  # the swing foot's path starts 5 m behind: no posture reaches it
    before = c.memory.copy()
    event, tau, delta, _, _ = c(r.q[0], r.dq[0], 0.0)
    assert event == "unreachable" and np.isnan(tau).all() and np.isnan(delta)
    assert np.array_equal(c.memory, before)


SINGULAR_MIN = 0.84  # the default walk's trunk regularity falls from 0.859 to 0.816 in its first steps


def test_the_trunk_regularity_is_the_rollouts_singular_test():
    """A walk ended singular by a high singular_min: its last sample's regularity is below it."""
    r = walk.simulate("articulated_biped", singular_min=SINGULAR_MIN)
    assert r.event[0] == "singular" and len(r.t) > 100
    model = runtime.load("articulated_biped")
    regularity = [trunk_regularity(model, q) for q in r.q]
    assert regularity[-1] < SINGULAR_MIN <= min(regularity[:-1])


@pytest.mark.parametrize("call, error, match", [
    (lambda c, q, dq: c(q[:3], dq, 0.0), ValueError, r"articulated_biped_controller_step: argument 'q' must have shape \(4,\)"),
    (lambda c, q, dq: c(q, np.vstack([dq, dq]), 0.0), ValueError, r"argument 'dq' must have shape \(4,\)"),
    (lambda c, q, dq: c(q, dq, [0.0, 1.0]), ValueError, r"argument 't' must have shape \(1,\)"),
    (lambda c, q, dq: c(q, np.where(np.arange(4) == 2, np.nan, dq), 0.0), ValueError,
     r"argument 'dq' has a non-finite value at index 2"),
    (lambda c, q, dq: c(q, dq, np.inf), ValueError, r"argument 't' has a non-finite value"),
    (lambda c, q, dq: c("abcd", dq, 0.0), TypeError, r"argument 'q' must be real numbers"),
    (lambda c, q, dq: c.begin(0.0, np.nan, 0.0), ValueError, r"articulated_biped_controller_begin: rear must be finite"),
    (lambda c, q, dq: c.begin(0.0, 1.0), TypeError, r"begin takes foot, rear, x_start"),
])
def test_bad_inputs_are_one_line_errors(call, error, match):
    r = walk.simulate("articulated_biped", steps=1)
    c = Controller("articulated_biped")
    before = c.memory.copy()
    with pytest.raises(error, match=match):
        call(c, r.q[0], r.dq[0])
    assert np.array_equal(c.memory, before)


def test_the_binding_refuses_a_bad_memory_or_opt_or_model():
    from zmpkit.runtime import _zmpkit
    c = Controller("articulated_biped")
    q = np.zeros(4)
    for mem in (np.zeros(3), c.memory.astype(np.float32), c.memory[::-1], list(c.memory)):
        with pytest.raises(ValueError, match=r"argument 'mem' must be a writable C-contiguous native float64 array "
                                             rf"of shape \({len(c.memory)},\)"):
            _zmpkit.controller_step("articulated_biped", c.opt, mem, q, q, 0.0)
    with pytest.raises(ValueError, match=rf"argument 'opt' must have shape \({len(c.opt)},\)"):
        _zmpkit.controller_step("articulated_biped", c.opt[:-1], c.memory, q, q, 0.0)
    with pytest.raises(ValueError, match="no compiled controller step for model nobody"):
        _zmpkit.controller_step("nobody", c.opt, c.memory, q, q, 0.0)
    with pytest.raises(TypeError, match="controller_step of articulated_biped takes 5 arguments after the name, got 4"):
        _zmpkit.controller_step("articulated_biped", c.opt, c.memory, q, q)
    with pytest.raises(ValueError, match="unknown model 'nobody'"):
        Controller("nobody")
    with pytest.raises(ValueError, match="option 'sink'"):
        Controller("articulated_biped", sink=-1.0)


# ---- every kind: the one compiled step and the one event check (issue 30) ---------------------------

def _walking():
    """(name, kind) of every model with a compiled rollout, from the manifest."""
    models = runtime.manifest()["models"]
    return [(n, e["rollout"]["kind"]) for n, e in sorted(models.items()) if e["rollout"]]


def _rows(r):
    """r's record as the rollout wrote it: one row per sample, the manifest's column offsets."""
    layout = runtime.manifest()["models"][r.name]["rollout"]
    rec = np.empty((len(r.t), layout["width"]))
    for slot in layout["record"]:
        rec[:, slot["offset"]:slot["offset"] + slot["size"]] = np.asarray(r.columns[slot["name"]], float).reshape(
            len(r.t), slot["size"])
    return rec


def _inputs(r, k, ports):
    """The step's inputs at sample k, read from the record by the ports' names (every kind's step
    reads columns its record holds)."""
    return [r.columns[p["name"]][k] for p in ports]


@pytest.mark.parametrize("name, kind", _walking())
def test_every_kinds_rollout_calls_its_compiled_step_sample_for_sample(name, kind):
    """Replayed over a walk's record (begun at each landing from the record), every model's step gives
    the recorded outputs bit for bit until the first landing, and a leg's and the point mass's (whose
    begin arguments the record holds exactly) over the whole run."""
    r = walk.simulate(name, **({"steps": 2} if kind != "point_mass" else {"duration": 1.0}))
    c = Controller(name, **r.options)
    ports = runtime.manifest()["models"][name]["rollout"]["controller"]
    outputs = [p["name"] for p in ports["outputs"] if p["name"] in r.columns]
    first = np.flatnonzero(r.stepped)[0] if "stepped" in r.columns and r.stepped.any() else len(r.t)
    exact = first if kind == "biped" else len(r.t)
    for k in range(exact):
        if k and "stepped" in r.columns and r.stepped[k]:
            c.begin(r.foot[k])
        event, *got = c(*_inputs(r, k, ports["inputs"]))
        assert event is None
        got = dict(zip([p["name"] for p in ports["outputs"]], got))
        for key in outputs:
            assert np.array_equal(got[key], r.columns[key][k]), (k, key)
    assert exact > 100


@pytest.mark.parametrize("name, kind", _walking())
def test_the_compiled_event_check_is_the_rollouts(name, kind):
    """NAME_events over a walk's recorded rows: none until the last, the walk's own event there; a
    row with a NaN is not_finite."""
    if kind == "point_mass":
        r = walk.simulate(name, duration=1.0)
    else:  # ended singular: singular_min at the median of the trunk chain's regularity over a walk
        model = runtime.load(name)
        regularity = [trunk_regularity(model, q) for q in walk.simulate(name, steps=3).q]
        r = walk.simulate(name, steps=3, singular_min=float(np.median(regularity)))
    c, p = Controller(name, **r.options), runtime.load(name, **r.options["params"]).p
    rows = _rows(r)
    events = [c.events(p, row) for row in rows]
    want = None if r.event is None else r.event[0]
    assert events[:-1] == [None] * (len(rows) - 1) and events[-1] == want
    assert kind == "point_mass" or want == "singular"
    bad = rows[0].copy()
    bad[-1] = np.nan
    assert c.events(p, bad) == "not_finite"


# per kind: (record column, its value from the walk's options, the event NAME_events ends at) of the
# plant's reaction a rollout records (a biped's ZMP, ground force, swing height); NAME_state_events reads none
REACTION = {"biped": [("zmp", lambda o: o["toe"] + 0.01, "tip"), ("f_y", lambda o: -1.0, "foot_lift"),
                      ("f_x", lambda o: 1e6, "slip"), ("swing_y", lambda o: -1.0, "scuff")]}


@pytest.mark.parametrize("name, kind", _walking())
def test_the_state_part_of_the_event_check_reads_no_plant_reaction(name, kind):
    """NAME_state_events (what the MuJoCo loops call, their plant measuring its own contact): over a
    walk's rows the same as NAME_events; a row whose recorded plant reaction is pushed past an event
    is that event to NAME_events only; a row below y_min or with a NaN is the same event to both."""
    r = walk.simulate(name, duration=1.0) if kind == "point_mass" else walk.simulate(name, steps=1)
    c, p = Controller(name, **r.options), runtime.load(name, **r.options["params"]).p
    rows = _rows(r)
    assert [c.state_events(p, row) for row in rows] == [c.events(p, row) for row in rows]
    offset = {slot["name"]: slot["offset"] for slot in runtime.manifest()["models"][name]["rollout"]["record"]}
    for column, value, event in REACTION.get(kind, []):
        row = rows[1].copy()
        row[offset[column]] = value(r.options)
        assert (c.events(p, row), c.state_events(p, row)) == (event, None), column
    row = rows[1].copy()
    row[offset["y"]] = -1.0
    if "y_min" in r.options:  # the point mass has no y_min: no fall
        assert c.events(p, row) == c.state_events(p, row) == "fell"
    row[-1] = np.nan
    assert c.events(p, row) == c.state_events(p, row) == "not_finite"


def test_a_legs_margin_narrows_the_sole_its_compiled_step_saturates_to():
    """margin, one packed option of every kind with a sole: a leg's delta stays in [heel + margin,
    toe - margin] and the record counts that as saturated."""
    wide = walk.simulate("articulated", steps=2)
    margin = 0.25 * (wide.options["toe"] - wide.options["heel"])
    narrow = walk.simulate("articulated", steps=2, margin=margin)
    low, high = narrow.options["heel"] + margin, narrow.options["toe"] - margin
    assert wide.delta.min() < low or wide.delta.max() > high
    assert low - 1e-15 <= narrow.delta.min() and narrow.delta.max() <= high + 1e-15
    assert np.array_equal(narrow.delta_saturated, (narrow.delta <= low) | (narrow.delta >= high))


@pytest.mark.parametrize("name", BIPEDS)
def test_a_bipeds_compiled_newton_places_each_chain_holding_the_other(name):
    """_zmpkit.place, the rollout's Newton over a biped's chains (NAME_place): chain 0 puts the trunk at
    its target over coordinates 0, 1, chain 1 the swing foot over 2, 3, each holding the others, to
    the rollout's tolerance; a target out of reach of rigid links is code 1; a leg has no swing chain."""
    from zmpkit.runtime import _zmpkit
    model = runtime.load(name)
    tol = runtime.manifest()["rollouts"]["biped"]["constants"]["newton_tolerance"]
    q0 = np.array(walk.walk_options(name)["q_guess"])
    code, q = _zmpkit.place(name, 0, q0, np.array([0.01, 0.95 * walk.walk_options(name)["y_ref"]]), model.p)
    assert code == 0 and np.array_equal(q[2:], q0[2:])
    assert np.abs(model.trunk(q) - [0.01, 0.95 * walk.walk_options(name)["y_ref"]]).sum() < tol
    code, q2 = _zmpkit.place(name, 1, q, np.array([-0.05, 0.0]), model.p)
    assert code == 0 and np.array_equal(q2[:2], q[:2]) and np.abs(model.swing_foot(q2) - [-0.05, 0.0]).sum() < tol
    angles = all(c["unit"] == "rad" for c in runtime.manifest()["models"][name]["coordinates"])
    assert _zmpkit.place(name, 0, q0, np.array([0.0, 5.0]), model.p)[0] == (1 if angles else 0)  # links, or a slide
    with pytest.raises(ValueError, match="place: model articulated has no chain 0"):
        _zmpkit.place("articulated", 0, np.zeros(2), np.zeros(2), runtime.load("articulated").p)


@pytest.mark.parametrize("call, error, match", [
    (lambda z, c: z.events("point_mass", c.opt, c.p, np.zeros(3)), ValueError, r"events: argument 'row' must have shape"),
    (lambda z, c: z.events("point_mass", c.opt[:-1], c.p, np.zeros(3)), ValueError, r"events: argument 'opt' must have"),
    (lambda z, c: z.initial_state("point_mass", c.p, c.opt[:-1]), ValueError, r"initial_state: argument 'opt' must have"),
    (lambda z, c: z.resolve("point_mass", c.opt, c.opt[:-1]), ValueError, r"resolve: argument 'given' must have shape"),
    (lambda z, c: z.defaults("point_mass", 1), TypeError, r"defaults of point_mass takes 0 arguments after the name"),
    (lambda z, c: z.controller_begin("point_mass", c.memory, 1.0), TypeError,
     r"controller_begin of point_mass takes 1 arguments after the name, got 2"),
    (lambda z, c: z.controller_start(3, c.opt, c.memory), TypeError, r"name must be a model's name"),
])
def test_the_bindings_of_every_kind_refuse_bad_input_in_one_line(call, error, match):
    """The generic binding's entries (events, initial_state, resolve, defaults, begin, start) name what
    is wrong in one line, for a kind with no memory and no begin arguments too."""
    from zmpkit.runtime import _zmpkit
    c = Controller("point_mass")
    c.p = runtime.load("point_mass").p
    with pytest.raises(error, match=match):
        call(_zmpkit, c)
