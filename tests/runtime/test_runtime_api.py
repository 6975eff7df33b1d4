"""The runtime's API and its answers to bad input."""
import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from zmpkit import runtime
from zmpkit.runtime import rollout_options, sources, sweeps, walk

from support.paths import GENERATED

Q, DQ, TAU = np.array([0.3, -0.3]), np.zeros(2), np.array([0.1, -0.2])


def test_models_and_parameters():
    assert runtime.models() == sorted(runtime.manifest()["models"]) and "articulated" in runtime.models()
    leg = runtime.load("articulated")
    # I_trunk: the trunk's declared inertia, a 0.1 m x 0.1 m box of the trunk's mass (issue 31)
    assert leg.parameters == {"m": 1.54, "l": 0.138, "g": 9.81, "I_trunk": 1.54 * (0.1**2 + 0.1**2) / 12}
    assert runtime.load("articulated", m=1.2).parameters["m"] == 1.2
    assert runtime.load("prismatic").parameters == {"m": 1.75, "g": 9.81, "I_trunk": 1.75 * (0.1**2 + 0.1**2) / 12}


def test_single_and_batch_shapes():
    leg = runtime.load("articulated")
    assert isinstance(leg.zmp(Q, DQ, TAU), float)
    assert leg.zmp(np.tile(Q, (4, 1)), DQ, TAU).shape == (4,)
    assert leg.inverse_dynamics(Q, DQ, DQ).shape == (2,)
    assert leg.inverse_dynamics(np.tile(Q, (4, 1)), DQ, DQ).shape == (4, 2)
    assert leg.reduced_dynamics(Q, [0.01, 0.02, 0.03], -2.0).shape == (3, 2)
    assert leg.zmp(list(Q), [0, 0], [0.1, -0.2]) == leg.zmp(Q, DQ, TAU)  # lists and ints convert


@pytest.mark.parametrize("args,error,match", [
    (([0.3], DQ, TAU), ValueError, "argument 'q' must have shape \\(2,\\) or \\(N, 2\\)"),
    ((Q, DQ, np.zeros(3)), ValueError, "argument 'tau' must have shape"),
    ((Q, "fast", TAU), TypeError, "argument 'dq' must be real numbers"),
    ((Q, DQ, [np.inf, 0.0]), ValueError, "argument 'tau' has a non-finite value"),
    (([0.3, np.nan], DQ, TAU), ValueError, "argument 'q' has a non-finite value at flat index 1"),
    ((np.zeros((3, 2)), np.zeros((4, 2)), TAU), ValueError, "argument 'dq' has 4 points"),
    ((np.zeros((3, 2, 1)), DQ, TAU), ValueError, "argument 'q' must have shape"),
    ((Q, DQ, np.array([1 + 2j, 0])), TypeError, "argument 'tau' must be real numbers"),
])
def test_bad_input_is_named(args, error, match):
    with pytest.raises(error, match=match):
        runtime.load("articulated").zmp(*args)


def test_missing_argument_is_named():
    with pytest.raises(TypeError, match="tau"):
        runtime.load("articulated").zmp(Q, DQ)


def test_unknown_names():
    with pytest.raises(ValueError, match=f"known models: {', '.join(runtime.models())}$"):
        runtime.load("hopper")
    with pytest.raises(ValueError, match="no parameter 'k'; its parameters: m, l, g, I_trunk"):
        runtime.load("articulated", k=1.0)
    with pytest.raises(ValueError, match="'m' must be finite"):
        runtime.load("articulated", m=float("nan"))
    with pytest.raises(TypeError, match="'m' must be a real number"):
        runtime.load("articulated", m="heavy")


def test_stale_build_fails_at_load_naming_the_rebuild(tmp_path):
    pkg = tmp_path / "zmpkit" / "runtime"
    src = Path(runtime.__file__).parent
    shutil.copytree(src, pkg, ignore=shutil.ignore_patterns("__pycache__", "manifest.json"))
    manifest = runtime.manifest()
    manifest["models"]["articulated"]["parameters"][0]["value"] = 2.0
    (pkg / "manifest.json").write_text(json.dumps(manifest))
    code = "from zmpkit import runtime; runtime.load('articulated')"
    proc = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True,
                          env={"PYTHONPATH": str(tmp_path), "PATH": "/usr/bin:/bin"})
    assert proc.returncode != 0
    assert "StaleBuildError" in proc.stderr and "pip install -e ." in proc.stderr


def test_manifest_describes_every_function():
    manifest = runtime.manifest()
    art = manifest["models"]["articulated"]
    assert [c["name"] for c in art["coordinates"]] == ["theta1", "theta2"]
    assert {p["name"]: p["unit"] for p in art["parameters"]} == {"m": "kg", "l": "m", "g": "m/s^2", "I_trunk": "kg m^2"}
    control = next(f for f in art["functions"] if f["name"] == "control")
    assert [(p["name"], p["size"]) for p in control["inputs"]] == [
        ("q", 2), ("dq", 2), ("ref", 3), ("gains", 4), ("sole", 2), ("p", 4)]
    assert [(p["name"], p["size"]) for p in control["outputs"]] == [("tau", 2), ("delta", 1), ("u", 1)]
    assert control["equations"] == "29-30" and len(control["derivation"]) == 16


def test_control_saturates_delta_to_the_sole():
    leg = runtime.load("articulated")
    heel, toe = -0.01, 0.02
    gains = [1.0, 0.3, 100.0, 10.0]
    tau, delta, u = leg.control(Q, DQ, [-1.0, 0.0, 0.25], gains, [heel, toe])  # far ahead: law wants the toe+
    assert delta == toe
    assert leg.zmp(Q, DQ, tau) == pytest.approx(toe, abs=1e-12)
    tau, delta, u = leg.control(Q, DQ, [1.0, 0.0, 0.25], gains, [heel, toe])
    assert delta == heel and leg.zmp(Q, DQ, tau) == pytest.approx(heel, abs=1e-12)


def test_library_path_finds_the_library_beside_the_runtime_or_names_the_rebuild(tmp_path, monkeypatch):
    """The .so (or, on Windows, .pyd) beside the runtime, checked against the manifest; none is a
    FileNotFoundError naming where it looked and the rebuild command."""
    assert Path(runtime.library_path()).parent == Path(runtime.__file__).parent
    monkeypatch.setattr(runtime, "PACKAGE_FOLDER", tmp_path)
    with pytest.raises(FileNotFoundError) as raised:
        runtime.library_path()
    assert str(raised.value) == f"no compiled libzmpkit beside {runtime.__file__}; rebuild it with: {runtime.REBUILD}"
    checked = []
    monkeypatch.setattr(runtime, "check_built_from", lambda binary, text: checked.append(binary))
    (tmp_path / "libzmpkit.cp311-win_amd64.pyd").write_bytes(b"")
    assert runtime.library_path() == str(tmp_path / "libzmpkit.cp311-win_amd64.pyd") and len(checked) == 1


@pytest.mark.parametrize("name, overrides, error, says", [
    ("hopper", {}, ValueError, "unknown model 'hopper'; known models: articulated, articulated_biped, point_mass, "
                               "prismatic, prismatic_biped"),
    ("articulated", dict(k=1.0), ValueError, "articulated has no parameter 'k'; its parameters: m, l, g, I_trunk"),
    ("articulated", dict(m="heavy"), TypeError, "parameter 'm' must be a real number, got str"),
    ("articulated", dict(m=True), TypeError, "parameter 'm' must be a real number, got bool"),
    ("articulated", dict(m=10 ** 400), ValueError, "parameter 'm' is too large for a float (401 digits)"),
    ("articulated", dict(m=float("-inf")), ValueError, "parameter 'm' must be finite, got -inf"),
    ("articulated", dict(l=0.0), ValueError, "parameter 'l' (m) must be positive, got 0.0"),
    ("articulated_biped", dict(m_link=-0.5), ValueError, "parameter 'm_link' (kg) must be nonnegative, got -0.5"),
])
def test_a_bad_load_is_one_line_naming_the_model_or_parameter_and_what_it_must_be(name, overrides, error, says):
    with pytest.raises(error) as info:
        runtime.load(name, **overrides)
    assert str(info.value) == says


def test_a_loaded_model_binds_its_parameters_in_order_and_says_what_each_function_is():
    """Overrides by name (an integer or numpy number taken as a float, 0 where allowed), the rest
    the paper's; p read-only in the generated order; each bound function named, documented from
    the manifest (its equation, its ports' sizes, its C symbol), its argument names the ports'."""
    import inspect

    model = runtime.load("articulated_biped", m_link=0, m_trunk=np.float32(1.5))
    entry = runtime.manifest()["models"]["articulated_biped"]
    defaults = {p["name"]: p["value"] for p in entry["parameters"]}
    assert model.parameters == {**defaults, "m_link": 0.0, "m_trunk": 1.5}
    assert model.p.tolist() == list(model.parameters.values()) and model.p.flags.writeable is False
    assert model.functions == [f["name"] for f in entry["functions"]]
    assert repr(model) == f"<zmpkit model articulated_biped ({model.parameter_text})>"
    assert model.parameter_text == ", ".join(f"{k}={v:g}" for k, v in model.parameters.items())
    for spec in entry["functions"]:
        fn = getattr(model, spec["name"])
        assert fn.__name__ == spec["name"]
        assert list(inspect.signature(fn).parameters) == [port["name"] for port in spec["inputs"][:-1]]
        shapes = ", ".join(f"{port['name']}[{port['size']}]" for port in spec["inputs"][:-1])
        outs = ", ".join(f"{port['name']}[{port['size']}]" for port in spec["outputs"])
        assert fn.__doc__ == (f"{spec['doc']} (eq {spec['equations']}): ({shapes}) -> {outs}. Each input is one point "
                              f"(1-D) or a batch with a leading axis of N. C symbol {spec['symbol']}.")
    assert model.limits == {c["name"]: (-np.inf, np.inf) for c in entry["coordinates"]}
    assert runtime.load("prismatic").limits == {"theta": (-np.inf, np.inf), "l": (0.2, 0.4)}


def test_the_runtimes_submodules_load_on_first_use_and_a_missing_name_is_an_attribute_error():
    import importlib

    for name in ("mujoco", "sweeps", "plots", "walk", "controller"):
        assert runtime.__getattr__(name) is importlib.import_module(f"zmpkit.runtime.{name}")
    with pytest.raises(AttributeError) as error:
        runtime.nope
    assert str(error.value) == "module 'zmpkit.runtime' has no attribute 'nope'"


def test_a_binding_built_from_another_manifest_or_recording_none_is_stale_and_says_how_to_rebuild(tmp_path):
    """check_built_from passes the manifest the binding was built from and refuses another, naming
    both digests; a library without the digest symbol (ctypes' own extension), or no library, records none."""
    binary = runtime._zmpkit.__file__
    runtime.check_built_from(binary, runtime.manifest_text())
    with pytest.raises(runtime.StaleBuildError) as error:
        runtime.check_built_from(binary, "another manifest")
    assert str(error.value) == (
        f"the compiled runtime {binary} was built from another generated/ than {runtime.manifest_path()} "
        f"(built {runtime.digest()}, manifest {sources.digest(b'another manifest')}): rebuild it with: {runtime.REBUILD}")
    import _ctypes

    for library in (_ctypes.__file__, str(tmp_path / "missing.so")):
        with pytest.raises(runtime.StaleBuildError) as error:
            runtime.compiled_digest(library)
        assert re.fullmatch(re.escape(library) + r" records no build digest \(.+\): it predates this runtime; "
                            r"rebuild it with: " + re.escape(runtime.REBUILD), str(error.value))
        assert isinstance(error.value.__cause__, (OSError, ValueError))


def test_a_model_built_from_a_manifest_entry_takes_integer_values_as_floats_and_names_a_function_not_compiled():
    """Model(name, entry, values) holds p as float64 whatever the values' type (the C reads doubles),
    and refuses an entry naming a C symbol the binding does not have, naming the symbol and the rebuild."""
    entry = runtime.manifest()["models"]["point_mass"]
    model = runtime.Model("point_mass", entry, [2, 10])
    assert model.p.dtype == np.float64 and model.p.tolist() == [2.0, 10.0]
    loaded = runtime.load("point_mass", m=2, g=10)
    assert model.parameters == loaded.parameters
    for spec in entry["functions"]:
        args = [np.linspace(0.1, 0.7, port["size"]) for port in spec["inputs"][:-1]]
        assert np.array_equal(getattr(model, spec["name"])(*args), getattr(loaded, spec["name"])(*args))
    entry["functions"][1]["symbol"] = "zmpkit_not_compiled"
    with pytest.raises(runtime.StaleBuildError) as error:
        runtime.Model("point_mass", entry, [1.0, 9.81])
    assert str(error.value) == f"zmpkit_not_compiled is in the manifest but not compiled: rebuild with: {runtime.REBUILD}"




def test_the_checkouts_generated_folder_is_the_one_the_in_place_build_links_to():
    """An editable install (its manifest a link into the checkout) compares the checkout's
    generated/ at load; an installed wheel (CI's pip install .) has no checkout to compare."""
    editable = (Path(runtime.__file__).parent / "manifest.json").is_symlink()
    assert runtime.checkout_generated() == (GENERATED if editable else None)


@pytest.mark.parametrize("change, says", [
    (lambda g: (g / "articulated.c").write_text((g / "articulated.c").read_text() + "/* x */\n"),
     "articulated.c differs from its digest in the manifest:"),
    (lambda g: (g / "zmpkit_rollout.h").unlink(), "zmpkit_rollout.h is missing:"),
    (lambda g: (g / "extra.c").write_text("int x;\n"), "extra.c is not in the manifest:"),
    (lambda g: (g / "manifest.json").write_text((g / "manifest.json").read_text() + " "),
     "manifest.json differs from the runtime's manifest:"),
    (lambda g: [(g / n).write_text("") for n in ("point_mass.c", "prismatic.c")], "point_mass.c differs from its "
                                                                                  "digest in the manifest (and 1 more):"),
])
def test_a_generated_file_changed_after_the_build_is_stale_naming_the_file(tmp_path, change, says):
    """Issue 35 #2: in a checkout, generated/ is compared with the digests of the manifest the
    binding was built from; the first file that differs is named, with the rebuild."""
    copy = tmp_path / "generated"
    shutil.copytree(GENERATED, copy)
    runtime.check_sources(runtime.manifest_text(), copy)  # as built: passes
    change(copy)
    with pytest.raises(runtime.StaleBuildError) as error:
        runtime.check_sources(runtime.manifest_text(), copy)
    name, _, rest = says.partition(" ")
    assert str(error.value) == (f"{copy / name} {rest} generated/ changed after the runtime was built from it "
                                f"(never edit generated/); rebuild it with: {runtime.REBUILD}")


@pytest.mark.parametrize("linked", [True, False])
def test_a_simulation_in_a_checkout_whose_generated_c_was_edited_refuses_to_run(tmp_path, linked):
    """The issue's repro end to end: a checkout (the package beside generated/, its manifest a link
    to generated/'s or a copy) runs as built, and raises StaleBuildError naming the edited file
    once a comment is appended to generated/articulated.c."""
    pkg = tmp_path / "zmpkit" / "runtime"
    shutil.copytree(Path(runtime.__file__).parent, pkg, ignore=shutil.ignore_patterns("__pycache__", "manifest.json"))
    shutil.copytree(GENERATED, tmp_path / "zmpkit" / "generated")
    if linked:
        (pkg / "manifest.json").symlink_to("../generated/manifest.json")
    else:
        shutil.copyfile(GENERATED / "manifest.json", pkg / "manifest.json")
    code = "from zmpkit import runtime; runtime.simulate('articulated', steps=1); print('ran')"

    def run():
        return subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True,
                              env={"PYTHONPATH": str(tmp_path), "PATH": "/usr/bin:/bin"})
    assert run().stdout == "ran\n"
    with open(tmp_path / "zmpkit" / "generated" / "articulated.c", "a") as fh:
        fh.write("/* x */\n")
    proc = run()
    assert proc.returncode != 0 and proc.stdout == ""
    last = proc.stderr.strip().splitlines()[-1]
    assert last.startswith(f"zmpkit.runtime.StaleBuildError: {tmp_path / 'zmpkit' / 'generated' / 'articulated.c'} "
                           "differs from its digest in the manifest")


def test_the_parameters_cannot_be_unlocked_behind_the_validation():
    """Issue 35 #14: p is read-only over immutable memory, so setflags(write=True) is refused and
    the model keeps computing with its checked parameters."""
    leg = runtime.load("articulated")
    before = leg.zmp(Q, DQ, TAU)
    with pytest.raises(ValueError, match="cannot set WRITEABLE flag"):
        leg.p.setflags(write=True)
    with pytest.raises(ValueError, match="read-only"):
        leg.p[0] = -1.54
    assert leg.p.tolist() == [1.54, 0.138, 9.81, leg.parameters["I_trunk"]] and leg.zmp(Q, DQ, TAU) == before


def test_a_controllers_options_cannot_be_unlocked_either():
    from zmpkit.runtime.controller import Controller

    c = Controller("articulated_biped", steps=1)
    with pytest.raises(ValueError, match="cannot set WRITEABLE flag"):
        c.opt.setflags(write=True)


def test_the_default_model_is_one_constant_every_entry_point_reads():
    """The model run when none is named is runtime.DEFAULT_MODEL, read by runtime.simulate and sweep,
    walk.simulate, sweeps.sweep, mujoco.simulate and both CLI commands (it was typed in each), and it
    is a model with a compiled rollout."""
    import inspect
    from zmpkit.runtime import cli, sweeps, walk
    from zmpkit.runtime.mujoco import closed_loop
    for run in (runtime.simulate, runtime.sweep, walk.simulate, sweeps.sweep, closed_loop.simulate):
        assert inspect.signature(run).parameters["name"].default is runtime.DEFAULT_MODEL, run
    parser = cli.build_parser()
    for command in (["simulate"], ["sweep"]):
        assert parser.parse_args(command).name is runtime.DEFAULT_MODEL
    assert runtime.manifest()["models"][runtime.DEFAULT_MODEL]["rollout"] is not None


def test_an_out_of_range_option_names_its_range():
    """An out-of-range option is refused in one line naming its value and the range it must be in."""
    with pytest.raises(ValueError, match=r"^option 'v_ref' = -1 is out of range \(expected > 0 and <= 10\)$"):
        walk.simulate("articulated", v_ref=-1.0)


@pytest.mark.parametrize("options,says", [
    (dict(steps=10000, v_ref=0.05), r"^option 'steps' = 10000 needs 2e\+04 s of walking at step_length 0.1 m and "
                                    r"v_ref 0.05 m/s, more than the 600 s a walk may take"),
    (dict(y_ref=0.28, y0=0.25), r"^option 'y_ref' = 0.28 m: the leg cannot hold the trunk that high above the ankle"),
])
def test_what_the_leg_cannot_do_is_refused_in_process_naming_the_option(options, says):
    """A walk longer than the time limit, or a trunk higher than the leg can hold, is refused before running, naming
    the option."""
    with pytest.raises(ValueError, match=says):
        walk.simulate("articulated", **options)


def test_the_optional_modules_are_attributes_in_process():
    """runtime.mujoco and runtime.sweeps are reachable as attributes of zmpkit.runtime."""
    from zmpkit import runtime
    assert runtime.mujoco.__name__ == "zmpkit.runtime.mujoco" and runtime.sweeps is sweeps


def test_runtime_simulate_walks_the_articulated_leg_by_default():
    """runtime.simulate with no model walks the articulated leg."""
    from zmpkit import runtime
    assert runtime.simulate(steps=1).name == "articulated"


def test_a_model_without_a_rollout_is_refused_listing_those_that_run(monkeypatch):
    """A model whose manifest has no compiled rollout is refused in one line listing the models that run."""
    models = {"a": {"rollout": {"kind": "leg"}}, "b": {"rollout": {"kind": "leg"}}, "still": {"rollout": None}}
    monkeypatch.setattr(rollout_options, "model_entries", lambda: models)
    with pytest.raises(ValueError) as err:
        walk.model_rollout("still")
    assert str(err.value) == "model 'still' has no compiled rollout; models that run: a, b"
