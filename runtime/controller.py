"""A biped's compiled controller step, one call per control period, from Python.

The step is ``NAME_controller_step`` of ``generated/NAME_rollout.c``: the one the compiled rollout
calls every sample and an embedded loop calls on the robot (docs/EMBEDDED.md). Its ports and the
memory it carries between samples are the manifest's (the biped rollout's ``controller`` table);
its options are the rollout's, packed as the rollout packs them.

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

from . import _models, _zmpkit, frozen, load, real_inputs
from . import walk


class Controller:
    """``name``'s controller step at ``options`` (those of :func:`zmpkit.runtime.simulate`, checked
    the same way). A support phase begins at the rollout's start: ``begin(0, -step_length, x0)``."""

    def __init__(self, name, **options):
        entry, table = walk.model_rollout(name)
        layout = entry["rollout"]
        if "controller" not in layout:
            walking = sorted(n for n, e in _models().items() if e["rollout"] and "controller" in e["rollout"])
            raise ValueError(f"model {name!r} has no compiled controller step; models with one: {', '.join(walking)}")
        self.name, self.options = name, walk.walk_options(name, **options)
        model = load(name, **self.options["params"])
        values = {**self.options, **walk.computed_options(layout["kind"], model, self.options, table["constants"])}
        self.opt = frozen(walk.pack(table, layout, values))  # read-only for good: the options stay checked
        self._layout = layout["controller"]
        self._events = walk.event_names()
        self.memory = np.zeros(self._layout["n_memory"])
        self.begin(0.0, -self.options["step_length"], self.options["x0"])

    def begin(self, foot, rear, x_start):
        """A single support phase begins: the stance ankle at x = ``foot`` (world frame), the swing
        foot lifting at ``rear`` and the trunk at ``x_start`` (both from the stance ankle)."""
        _zmpkit.controller_begin(self.name, self.memory, foot, rear, x_start)

    def __call__(self, q, dq, t):
        """(event, tau, delta, sigma, foot_ref) of one sample at the state (q, dq) in the stance foot's
        frame and time t; event None, or "unreachable" / "singular" (tau, delta NaN: nothing
        computed, the memory unchanged) or "not_finite" (an output is not finite)."""
        try:
            event, *outputs = _zmpkit.controller_step(self.name, self.opt, self.memory, q, dq, t)
        except TypeError:  # long doubles, which the binding does not cast (real_inputs)
            converted = real_inputs(f"{self.name}_controller_step", ("q", "dq", "t"), (q, dq, t))
            event, *outputs = _zmpkit.controller_step(self.name, self.opt, self.memory, *converted)
        return (None if event == 0 else self._events[event], *outputs)

    @property
    def state(self):
        """The memory by name, as the manifest lays it out (a copy)."""
        return {slot["name"]: (self.memory[slot["offset"]] if slot["size"] == 1 else
                               self.memory[slot["offset"]:slot["offset"] + slot["size"]].copy())
                for slot in self._layout["memory"]}


def trunk_regularity(model, q):
    """|det J| / (|J1| |J2|) of a biped's trunk chain at q with ``model``'s parameters (a loaded
    :class:`zmpkit.runtime.Model`): the rollout ends singular below its ``singular_min``."""
    try:
        return _zmpkit.trunk_regularity(model.name, q, model.p)
    except TypeError:  # long doubles, which the binding does not cast (real_inputs)
        return _zmpkit.trunk_regularity(model.name, *real_inputs("trunk_regularity", ("q",), (q,)), model.p)
