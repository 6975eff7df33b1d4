"""A model's compiled controller step, one call per control period, from Python.

The step is ``NAME_controller_step`` of ``generated/NAME_rollout.c``: the only controller step, the one
the compiled rollout calls every sample and an embedded loop calls on the robot (docs/EMBEDDED.md).
Every kind of rollout has one (a leg's law of eqs 29-30, a biped's swing path and law, the point
mass's eqs 14/18 and 9). Its ports, the arguments that begin a support phase and the memory it
carries between samples are the manifest's (the rollout's ``controller`` table); its options are the
rollout's, packed as the rollout packs them. :func:`events` is the rollout's one event check,
:func:`state_events` its part that reads no plant reaction.

>>> from zmpkit import runtime
>>> from zmpkit.runtime.controller import Controller
>>> r = runtime.simulate("articulated_biped", steps=1)
>>> c = Controller("articulated_biped")
>>> event, tau, delta, sigma, foot_ref = c(r.q[0], r.dq[0], 0.0)
>>> event, tau.shape, bool(abs(delta - r.delta[0]) < 1e-12)
(None, (4,), True)
"""
from __future__ import annotations

import numpy as np

from . import _zmpkit, frozen, load, real_inputs
from . import walk


class Controller:
    """``name``'s controller step at ``options`` (those of :func:`zmpkit.runtime.simulate`, checked
    the same way). Its first support phase begins as the rollout's does (NAME_controller_start)."""

    def __init__(self, name, **options):
        entry, table = walk.model_rollout(name)
        layout = entry["rollout"]
        self.name, self.options = name, walk.walk_options(name, **options)
        model = load(name, **self.options["params"])
        values = {**self.options, **walk.computed_options(layout["kind"], model, self.options, table["constants"])}
        self.opt = frozen(walk.pack(table, layout, values))  # read-only for good: the options stay checked
        self._layout = layout["controller"]
        self._inputs = [port["name"] for port in self._layout["inputs"]]
        self.output_names = tuple(port["name"] for port in self._layout["outputs"])  # the outputs' order
        self._events = walk.event_names()
        self.memory = np.zeros(self._layout["n_memory"])
        self.start()

    def start(self):
        """The walk's first support phase begins again, as the rollout begins it (NAME_controller_start:
        a biped's is begin(0, -step_length, x0)), whatever samples were stepped since."""
        _zmpkit.controller_start(self.name, self.opt, self.memory)

    def begin(self, *values, **named):
        """A support phase begins, at the manifest's begin arguments of the model (a biped's: the
        stance ankle at x = ``foot`` (world frame), the swing foot lifting at ``rear`` and the trunk at
        ``x_start``, both from the stance ankle), given in order or by name."""
        names = [port["name"] for port in self._layout["begin"]]
        given = dict(zip(names, values), **named)
        if len(values) > len(names) or set(given) != set(names):
            raise TypeError(f"{self.name}: begin takes {', '.join(names) or 'nothing'}, got {len(values)} values "
                            f"and {sorted(named)}")
        _zmpkit.controller_begin(self.name, self.memory, *(given[key] for key in names))

    def __call__(self, *inputs):
        """(event, *outputs) of one sample at the inputs the manifest lists (a leg's and a biped's: the
        state (q, dq) in the stance foot's frame and time t); event None, or "unreachable" /
        "singular" (the outputs NaN: nothing computed, the memory unchanged) or "not_finite" (an
        output is not finite)."""
        try:
            event, *outputs = _zmpkit.controller_step(self.name, self.opt, self.memory, *inputs)
        except TypeError:  # long doubles, which the binding does not cast (real_inputs)
            converted = real_inputs(f"{self.name}_controller_step", self._inputs, inputs)
            event, *outputs = _zmpkit.controller_step(self.name, self.opt, self.memory, *converted)
        return (None if event == 0 else self._events[event], *outputs)

    @property
    def state(self):
        """The memory by name, as the manifest lays it out (a copy)."""
        return {slot["name"]: (self.memory[slot["offset"]] if slot["size"] == 1 else
                               self.memory[slot["offset"]:slot["offset"] + slot["size"]].copy())
                for slot in self._layout["memory"]}

    def events(self, p, row):
        """The event name a record row (the manifest's columns, as the rollout writes it) ends the
        rollout with, or None: NAME_events, the rollout's own check, at these options and the
        plant's parameters ``p``."""
        code = _zmpkit.events(self.name, self.opt, p, row)
        return None if code == 0 else self._events[code]

    def state_events(self, p, row):
        """The event of a record row's state and the controller's outputs, or None: NAME_state_events,
        the part of :meth:`events` that reads no plant reaction (a biped's ZMP, ground force and swing
        height are its plant's, which a loop measuring its own contact checks itself)."""
        code = _zmpkit.state_events(self.name, self.opt, p, row)
        return None if code == 0 else self._events[code]


def trunk_regularity(model, q):
    """|det J| / (|J1| |J2|) of a biped's trunk chain at q with ``model``'s parameters (a loaded
    :class:`zmpkit.runtime.Model`): the rollout ends singular below its ``singular_min``."""
    try:
        return _zmpkit.trunk_regularity(model.name, q, model.p)
    except TypeError:  # long doubles, which the binding does not cast (real_inputs)
        return _zmpkit.trunk_regularity(model.name, *real_inputs("trunk_regularity", ("q",), (q,)), model.p)
