"""The driver's hook for a foreign controller (``controller_step``, runtime/mujoco/driver.py): an object
with the compiled Controller's face, built by ``make(name, **options)``, drives the same plant in the
Python loop; the compiled step stays the default, and a wrong hook is one line."""
import numpy as np
import pytest

pytest.importorskip("mujoco")

from zmpkit.runtime import mujoco as zm  # noqa: E402
from zmpkit.runtime.controller import Controller  # noqa: E402

WALK = dict(controller="mass_aware", steps=1, margin=1e-3, base="floating", contact="stiff")


class Counting(Controller):
    """The compiled step itself, counting the samples it is called for and the phases it begins."""

    def __init__(self, name, **options):
        super().__init__(name, **options)
        self.calls, self.begun, self.built_with = 0, 0, options
        built.append(self)

    def __call__(self, *inputs):
        self.calls += 1
        return super().__call__(*inputs)

    def begin(self, *values, **named):
        self.begun += 1
        return super().begin(*values, **named)


built = []


def test_a_controller_given_drives_the_plant_and_the_walk_is_the_compiled_steps_sample_for_sample():
    built.clear()
    own = zm.simulate("articulated_biped", controller_step=Counting, **WALK)  # the Python loop by default
    compiled = zm.simulate("articulated_biped", native=False, **WALK)
    assert own.options["native"] is False and len(built) == 1
    assert built[0].calls == len(own.t) + 1  # every sample, and the start's torques
    assert built[0].begun == own.steps == 1 and built[0].built_with["dt"] == own.options["dt"]
    assert own.event == compiled.event and set(own.columns) == set(compiled.columns)
    for key, value in compiled.columns.items():
        np.testing.assert_array_equal(own.columns[key], value, err_msg=key)


def test_the_floating_plants_default_loop_is_native_only_for_the_compiled_step():
    assert zm.simulate("articulated_biped", **{**WALK, "steps": 1}, dt=2.5e-4).options["native"] is True
    with pytest.raises(ValueError, match=r"^options 'native' and 'controller_step': .*give native=False$"):
        zm.simulate("articulated_biped", controller_step=Counting, native=True, **WALK)


def test_a_controller_step_that_is_not_callable_is_one_line():
    with pytest.raises(ValueError, match=r"^option 'controller_step': a callable make\(name, \*\*options\) "
                                         r"returning a controller, got str$"):
        zm.simulate("articulated_biped", controller_step="lipm", native=False, **WALK)
