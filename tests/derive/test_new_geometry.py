"""A new geometry is one file: dropped into derive/models/ of a copy of the repository, it
derives, regenerates, loads, walks 20 steps with derived gains from `zmpkit simulate`, animates
with its declared links, compiles with -Werror, and passes the tests parametrised over every model
(`pytest -k NAME` in that copy); two geometries unlike any shipped (issue 34), and the file
`zmpkit new` writes."""
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from support.paths import ROOT

pytestmark = pytest.mark.slow  # derives, compiles and walks a new geometry in a copied checkout

FIXTURES = Path(__file__).parents[1] / "support" / "fixtures"
FIXTURE = FIXTURES / "relative_leg.py"  # relative knee, unequal links, trunk offset, ankle height
OFFSET = FIXTURES / "offset_leg.py"  # absolute angles, the shank longer, trunk offset
GAITLESS = FIXTURES / "gaitless_leg.py"  # dropped in too: a leg with no gait
NEW = "made_leg"  # written by zmpkit new in the copy
NEW_MODELS = ("relative_leg", "offset_leg", NEW)
STRICT = ["gcc", "-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "-pedantic"]  # README, docs/RUNTIME.md


@pytest.fixture(scope="module")
def checkout(tmp_path_factory):
    """A copy of the tracked files with the fixture dropped in, and a path entry that makes it
    the zmpkit package (zmpkit.derive -> derive/, zmpkit.runtime -> runtime/)."""
    root = tmp_path_factory.mktemp("repo")
    files = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout.split()
    for name in files:
        (root / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / name, root / name, follow_symlinks=False)  # docs/site/notebooks is a link
    for fixture in (FIXTURE, OFFSET, GAITLESS):
        shutil.copy(fixture, root / "derive" / "models" / fixture.name)
    pkg = root / "_path" / "zmpkit"
    pkg.mkdir(parents=True)
    (pkg / "derive").symlink_to(root / "derive")
    (pkg / "runtime").symlink_to(root / "runtime")
    env = dict(os.environ, PYTHONPATH=str(root / "_path"))
    # zmpkit new's own module: the copy has no compiled runtime (which the CLI imports) until regenerate
    # builds it below; the CLI's `new` is tested in tests/derive/test_one_file.py
    new = subprocess.run([sys.executable, "-c", "import sys; from zmpkit.derive import new; sys.exit(new.main(sys.argv[1:]))",
                          NEW], cwd=root, env=env, capture_output=True, text=True)
    assert new.returncode == 0 and (root / "derive" / "models" / f"{NEW}.py").is_file(), new.stderr
    proc = subprocess.run([sys.executable, "-m", "zmpkit.derive.codegen.regenerate", "--root", str(root)],
                          cwd=root, env=env, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert all(name in proc.stdout for name in (*NEW_MODELS, "gaitless_leg")), proc.stdout
    return root, env, proc.stdout


def run(checkout, *argv):
    root, env, _ = checkout
    return subprocess.run([sys.executable, "-m", "zmpkit.runtime.cli", *argv], cwd=root, env=env,
                          capture_output=True, text=True)


def test_the_new_model_derives_and_is_listed(checkout):
    proc = run(checkout, "derive", "relative_leg")
    assert proc.returncode == 0, proc.stderr
    assert "[derived] ZMP constraint" in proc.stdout
    root, env, _ = checkout
    code = "from zmpkit import runtime; print(runtime.models())"
    out = subprocess.run([sys.executable, "-c", code], cwd=root, env=env, capture_output=True, text=True).stdout
    assert "relative_leg" in out


def test_the_new_model_walks_20_steps_and_animates(checkout):
    root, _, _ = checkout
    proc = run(checkout, "simulate", "relative_leg", "--animate", "walk.gif", "--csv", "walk.csv")
    assert proc.returncode == 0, proc.stderr
    rows = dict(line.split("  ", 1) for line in proc.stdout.splitlines() if "  " in line)
    assert rows["outcome"].strip() == "walked the 20 steps asked"
    assert (root / "walk.gif").stat().st_size > 10_000
    header = (root / "walk.csv").read_text().splitlines()[0].split(",")
    assert header[-6:] == ["tau1", "tau2", "phi", "kappa", "dphi", "dkappa"]


def test_the_new_model_gets_the_parametrised_tests(checkout):
    root, env, _ = checkout
    proc = subprocess.run([sys.executable, "-m", "pytest", "--collect-only", "-q", "tests/c/test_generated.py",
                           "tests/runtime/walk/test_walk.py"], cwd=root, env=env, capture_output=True, text=True)
    collected = [line for line in proc.stdout.splitlines() if "relative_leg" in line]
    assert len(collected) >= 12, proc.stdout[-2000:]


GAITLESS_OPTIONS = {"v_ref": [0.2], "y_ref": [0.36], "step_length": [0.12], "heel": [-0.03], "toe": [0.05],
                    "k_px": [0.33], "k_vx": [0.22], "k_py": [600], "k_vy": [42], "y_min": [0.2],
                    "singular_min": [0.1], "q_guess": [0, 0.36]}


def _flags(options):
    return [a for k, vs in options.items() for a in ("--" + k.replace("_", "-"), *map(str, vs))]


def test_a_leg_declared_with_no_gait_walks_with_every_walking_option_given_and_refuses_to_without(checkout):
    """No gait: `zmpkit regenerate` writes its rollout (the gait's options NAN in the C defaults,
    which return ZK_EVENT_NOT_FINITE: there is no default start), and `zmpkit simulate` names the
    first option it lacks, or walks with them all."""
    root, _, regenerated = checkout
    assert f"    gaitless_leg: no Gait: " in regenerated and "relative_leg: no " not in regenerated
    def defaults(name):  # the body of NAME_defaults
        c = (root / "generated" / f"{name}_rollout.c").read_text()
        return c[c.index(f"int {name}_defaults("):].split("\n}\n")[0]
    assert "\n  return ZK_EVENT_NOT_FINITE;  /* no gait declared" in defaults("gaitless_leg")  # before the start
    assert "ZK_C(NAN)" in defaults("gaitless_leg")
    assert "NOT_FINITE" not in defaults("relative_leg") and "NAN" not in defaults("relative_leg")
    for name in ("v_ref", "y_ref", "q_guess"):
        argv = _flags({k: v for k, v in GAITLESS_OPTIONS.items() if k != name})
        proc = run(checkout, "simulate", "gaitless_leg", *argv, "--steps", "4")
        assert proc.returncode != 0 and proc.stderr.strip().splitlines() == [
            f"zmpkit: error: gaitless_leg: option {name!r} has no default: give it"], proc.stderr
    proc = run(checkout, "simulate", "gaitless_leg", "--v-ref", "0.2")  # every other one named, in one line
    assert proc.returncode != 0 and proc.stderr.strip().splitlines() == [
        "zmpkit: error: gaitless_leg: options " + ", ".join(repr(k) for k in GAITLESS_OPTIONS if k != "v_ref")
        + " have no default: give them"], proc.stderr
    proc = run(checkout, "simulate", "gaitless_leg", *_flags(GAITLESS_OPTIONS), "--steps", "4")
    assert proc.returncode == 0, proc.stderr
    rows = dict(line.split("  ", 1) for line in proc.stdout.splitlines() if "  " in line)
    assert rows["outcome"].strip() == "walked the 4 steps asked"


@pytest.mark.parametrize("name", NEW_MODELS)
@pytest.mark.parametrize("real", ["double", "float"])
def test_the_new_models_c_compiles_with_the_documented_flags(checkout, name, real, tmp_path):
    """Relative angles included: no unused variable (issue 34: unequal.c:1372 'zk_0')."""
    root, _, _ = checkout
    for c in (f"{name}.c", f"{name}_rollout.c"):
        proc = subprocess.run(STRICT + [f"-Dcasadi_real={real}", f"-DZK_REAL={real}", "-I", str(root / "generated"),
                                        "-c", str(root / "generated" / c), "-o", str(tmp_path / "out.o")],
                              capture_output=True, text=True)
        assert proc.returncode == 0, proc.stderr[-3000:]


@pytest.mark.parametrize("name", NEW_MODELS)
def test_the_new_models_parametrised_tests_pass_in_the_copy(checkout, name):
    """`python -m pytest -q -k NAME` in the copy (its default tier): the model's file is all it needed."""
    root, env, _ = checkout
    proc = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-k", name], cwd=root,
                          env=env, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout[-4000:]
    assert re.search(r"(\d+) passed", proc.stdout) and int(re.search(r"(\d+) passed", proc.stdout)[1]) >= 30


@pytest.mark.parametrize("name", NEW_MODELS)
def test_the_new_models_embedded_example_equals_the_runtime_in_the_copy(checkout, name):
    """The double closed-loop example (examples/embedded) equals the runtime's walk for a geometry unlike
    the shipped ones (tests/c/test_embedded_example.py, 1e-12, in the copy): offset_leg's was 7.3e-12 off
    while its start was solved twice (numpy in walk.initial_state, zk_newton in C); now both take the
    compiled NAME_initial_state."""
    root, env, _ = checkout
    proc = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-m", "slow",
                           "tests/c/test_embedded_example.py", "-k", f"double_example_equals_the_runtime and {name}"],
                          cwd=root, env=env, capture_output=True, text=True)
    assert proc.returncode == 0 and re.search(r"\b1 passed", proc.stdout), proc.stdout[-4000:]


def test_zmpkit_new_s_file_walks_as_written(checkout):
    proc = run(checkout, "simulate", NEW)
    assert proc.returncode == 0, proc.stderr
    rows = dict(line.split("  ", 1) for line in proc.stdout.splitlines() if "  " in line)
    assert rows["outcome"].strip() == "walked the 20 steps asked"
