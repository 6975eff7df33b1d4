"""The mutation score of zmpkit (issue 14): mutmut over derive/ and runtime/, and hand-chosen
mutants of the Jinja templates that render the C (tests/mutation/template_mutants.toml).

    pip install -e ".[dev,mutation]"
    python tests/mutation/mutation.py                          # everything (about 10 h on two cores)
    python tests/mutation/mutation.py --python --resume        # go on with the python mutants not run yet
    python tests/mutation/mutation.py --survivors              # survivors and untested again (new tests), not the listed equivalents
    python tests/mutation/mutation.py --report                 # the score so far, running nothing

    python tests/mutation/mutation.py --python 'zmpkit.runtime.walk.*' 'zmpkit.derive.trig.*'
    python tests/mutation/mutation.py --templates              # the template mutants only
    python tests/mutation/mutation.py --templates pm-rk4-weight leg-record-dq

The python results are kept in the checkout, tests/mutation/mutation_results.json (the ledger): the
full run takes longer than a session, and build/ does not outlive one. Each run records into it
what it decided, every 10 minutes and when it ends or is stopped (kill -TERM, Ctrl-C); --resume
carries its results into a new stage, function by function where mutmut's hash of the function's
source is the same (a changed function's mutants run again).

Python mutants (mutmut, configured in pyproject.toml's [tool.mutmut]). mutmut names a mutant by
its file's path, and the tests import ``zmpkit.derive`` and ``zmpkit.runtime`` (package-dir
mapping), so the run happens in a staging tree, build/mutation/python/, where derive/ and runtime/
(with its compiled library and manifest) sit at src/zmpkit/derive and src/zmpkit/runtime: mutmut
copies that into mutants/, which goes first on sys.path (and on PYTHONPATH, for the tests that
start ``python -m zmpkit.runtime.cli``). mutmut runs, for each mutant, only the tests that called
its function (with a timeout of 15x their clean time); the selection is the tests that do not
regenerate or execute notebooks. Patterns select mutants by name (fnmatch), e.g.
'zmpkit.runtime.walk.*'; without any, all of derive/ and runtime/. A mutant none of the selected
tests reaches is counted apart ("no tests"), not as killed.

Template mutants. Each is applied to a copy of the checkout (build/mutation/templates/checkout/), which
is regenerated with ``zmpkit regenerate --model MODEL`` (the shared wrappers re-rendered, MODEL
rederived) and rebuilt; its tests then run against that copy (PYTHONPATH names a directory whose
zmpkit/derive and zmpkit/runtime link to the copy's). ccache, when installed, makes the rebuilds
incremental.

Prints the score per module and the run time; exit status 0 when every non-equivalent mutant run
was killed, 1 otherwise.
"""
from __future__ import annotations

import argparse
import fnmatch
import hashlib
import json
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import time
import tomllib
from collections import Counter, defaultdict
from copy import deepcopy
from importlib import metadata
from pathlib import Path

HERE = Path(__file__).resolve().parent  # tests/mutation
ROOT = HERE.parents[1]
WORK = ROOT / "build" / "mutation"
TEMPLATE_MUTANTS = HERE / "template_mutants.toml"
TEMPLATES = "derive/codegen/templates"
# What a template mutant's copy needs: deriving and building, and what its tests read.
CHECKOUT = ("pyproject.toml", "setup.py", "README.md", "derive/", "generated/", "runtime/", "tests/", "docs/", "examples/")
# What the python stage copies beside src/ (mutmut copies tests/ and pyproject.toml itself, and
# [tool.mutmut] also_copy from here into mutants/).
STAGED = ("README.md", "generated/", "docs/", "tests/", "pyproject.toml", "benchmarks/", "examples/", "notebooks/", ".gitattributes")
IGNORE = shutil.ignore_patterns("__pycache__", "*.pyc")
# What mutmut's fork server imports before forking a worker per mutant ([tool.mutmut]
# preload_modules_file): the heavy libraries, not zmpkit, whose models are declared at import
# (a mutant of a declaration must be imported with that mutant active).
PRELOAD = "mutation_preload.txt"
PRELOADED = ("numpy", "scipy.integrate", "sympy", "matplotlib", "matplotlib.pyplot", "casadi", "jinja2", "pandas",
             "PIL.Image", "pytest", "mujoco")
# The mutmut the ledger's results are of: the `mutation` extra's pin.
MUTMUT = next(r.partition("==")[2] for r in tomllib.loads((ROOT / "pyproject.toml").read_text())
              ["project"]["optional-dependencies"]["mutation"] if r.startswith("mutmut=="))
KILLED = {"killed", "timeout", "segfault", "caught by type check"}


def killed(status):
    return status in KILLED or status.startswith("killed")


# ---------------------------------------------------------------- python mutants (mutmut)

def stage_python(fresh, tests=None):
    """build/mutation/python: src/zmpkit/{derive,runtime} and what the tests read; ``tests``
    replaces [tool.mutmut] pytest_add_cli_args_test_selection in the staged pyproject.toml."""
    stage = WORK / "python"
    if fresh and stage.exists():
        shutil.rmtree(stage)
    src = stage / "src" / "zmpkit"
    for name in ("derive", "runtime"):  # on --resume, the files changed since (mutmut re-mutates those)
        _refresh(ROOT / name, src / name)
        copies = stage / "mutants" / "src" / "zmpkit" / name
        if copies.exists():  # mutmut copies the other files into mutants/ only where it has none
            _refresh(src / name, copies, files=_copied_once)
    for name in STAGED:  # refreshed on --resume too (mutmut copies them on into mutants/)
        source = ROOT / name
        if source.is_dir():
            shutil.copytree(source, stage / name, ignore=IGNORE, dirs_exist_ok=True)
        else:
            shutil.copy2(source, stage / name)
    (stage / PRELOAD).write_text("\n".join(PRELOADED) + "\n")
    if tests:
        pyproject = stage / "pyproject.toml"
        text, n = re.subn(r"(?ms)^pytest_add_cli_args_test_selection = \[.*?\]$",
                          "pytest_add_cli_args_test_selection = " + repr(list(tests)).replace("'", '"'),
                          pyproject.read_text())
        assert n == 1, "pyproject.toml has no [tool.mutmut] pytest_add_cli_args_test_selection"
        pyproject.write_text(text)
    return stage


def _selection_fingerprint(selection):
    """mutmut's own fingerprint of a test selection (its Config.config_fingerprint, which reads only
    these fields)."""
    from types import SimpleNamespace

    from mutmut.configuration import Config
    fields = SimpleNamespace(pytest_add_cli_args=[], pytest_add_cli_args_test_selection=list(selection),
                             timeout_multiplier=0.0, timeout_constant=0.0, type_check_command=[])
    return Config.config_fingerprint(fields)["test_selection"]


def keep_results_for_added_tests(stage, fingerprint=_selection_fingerprint):
    """Test files appended to [tool.mutmut]'s selection keep the stage's results. mutmut 3.8.1 drops
    every result when the selection's fingerprint changes, though a test added can only kill more
    (the survivors are run again with --survivors). Where the selection the stage's stats were
    collected with is a prefix of the new one, their fingerprint is set to the new one's, and mutmut
    collects the stats of the new tests alone, as it does for a test added to a listed file. Returns
    how many files were added (0 when none, or when the change is not only an addition at the end:
    mutmut then starts over, as it would)."""
    path = stage / "mutants" / "mutmut-stats.json"
    if not path.is_file():
        return 0
    stats = json.loads(path.read_text())
    old = stats.get("config_fingerprint", {}).get("test_selection")
    selection = tomllib.loads((stage / "pyproject.toml").read_text())["tool"]["mutmut"][
        "pytest_add_cli_args_test_selection"]
    new = fingerprint(selection)
    if old is None or old == new:
        return 0
    for k in range(len(selection)):
        if fingerprint(selection[:k]) == old:
            stats["config_fingerprint"]["test_selection"] = new
            path.write_text(json.dumps(stats, indent=4))
            return len(selection) - k
    return 0


def _refresh(source, dest, files=lambda rel: True):
    """Copy the tree ``source`` to ``dest``, writing only the files that differ (an unchanged file
    keeps its time, so mutmut keeps its mutants and their results) and removing the files that
    ``source`` no longer has; of the files ``files`` selects (by their path in the tree) only, in
    both. Symlinks are followed: the in-place build's manifest.json link becomes a copy of the
    manifest."""
    def tree(root):
        return {rel for p in root.rglob("*") if p.is_file() and "__pycache__" not in p.parts and p.suffix != ".pyc"
                for rel in [p.relative_to(root)] if files(rel)}
    wanted = tree(source)
    for rel in sorted(wanted):
        target = dest / rel
        if not target.is_file() or target.read_bytes() != (source / rel).read_bytes():
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(source / rel, target)
    if dest.exists():
        for stale in tree(dest) - wanted:
            (dest / stale).unlink()


def _copied_once(rel):
    """A file of a source tree that mutmut copies into mutants/ once, where it has none (a template,
    the built library), unlike its python files, which it re-mutates when they change, and their
    .meta and .spans records: refreshed there by the stage, or a file changed since the stage
    began would be the old one under every mutant (the 12-21 template change was)."""
    return rel.suffix not in (".py", ".meta", ".spans")


# First on the run's PYTHONPATH: sitecustomize.py (for the python processes a test starts) and
# zmpkit_mutation_plugin.py (-p in [tool.mutmut]): see their docstrings.
HOOKS = HERE / "hooks"


def _stats_inputs_digest(stage):
    """A digest of what decides which tests reach which function: the hooks, and the stage's sources
    and tests (each file by its path and its bytes)."""
    digest = hashlib.sha256()
    for root, pattern in ((HOOKS, "*.py"), (stage / "src", "**/*.py"), (stage / "tests", "**/*.py")):
        for path in sorted(root.glob(pattern)):
            digest.update(str(path.relative_to(root.parent)).encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()


def _recollect_stats_if_stale(stage):
    """Stats recorded with other hooks, sources or tests are removed, so that mutmut records them all
    again (the mutants' results are kept; --survivors reruns those). mutmut 3.8.1 itself records
    only the tests added since: an old test that reaches a function it did not reach then (a new
    function, geometry.check_units on 12-24) was never run against its mutants, which survived it."""
    digest = _stats_inputs_digest(stage)
    stats, seen = stage / "mutants" / "mutmut-stats.json", stage / "stats_inputs.sha256"
    if stats.exists() and (not seen.exists() or seen.read_text() != digest):
        print("mutmut: the hooks, sources or tests changed since the stats were recorded: recording them again",
              flush=True)
        stats.unlink()
    seen.write_text(digest)


def _mutmut_command(stage, *args):
    """The command line and environment of ``mutmut ARGS`` in the stage."""
    hook = stage / "_subprocess"
    if args[0] == "run":  # (not while another run of the stage may be reading them)
        shutil.copytree(HOOKS, hook, ignore=IGNORE, dirs_exist_ok=True)
        _recollect_stats_if_stale(stage)
    # mutants/src must exist before mutmut starts: a PYTHONPATH entry missing at start-up stays
    # missing for that interpreter (its import cache), so zmpkit would be imported unmutated (from
    # the checkout's editable install) by the stats run and the workers forked from it, while the
    # tests' own python processes ran the mutants: all that a fresh run recorded was those processes'.
    (stage / "mutants" / "src").mkdir(parents=True, exist_ok=True)
    path = [str(hook), str(stage / "mutants" / "src"), os.environ.get("PYTHONPATH")]
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, path)))
    exe = Path(sys.executable).with_name("mutmut")
    return [str(exe) if exe.exists() else "mutmut", *args], env


def mutmut(stage, *args, capture=False):
    cmd, env = _mutmut_command(stage, *args)
    return subprocess.run(cmd, cwd=stage, env=env, text=True, capture_output=capture)


# How often a run writes the ledger while mutmut works: a machine shut down under a run loses at
# most that much of it (mutmut keeps its results in the stage, which does not outlive the checkout).
CHECKPOINT = 600


def _stop(signum, frame):
    raise KeyboardInterrupt


def mutmut_run(stage, args, checkpoint, every=CHECKPOINT):
    """``mutmut run ARGS`` in the stage, calling ``checkpoint()`` every ``every`` seconds while it
    runs. Stopped (SIGINT, or SIGTERM to this script), it stops mutmut and raises KeyboardInterrupt."""
    cmd, env = _mutmut_command(stage, "run", *args)
    proc = subprocess.Popen(cmd, cwd=stage, env=env, text=True)
    previous = signal.signal(signal.SIGTERM, _stop)
    try:
        while True:
            try:
                return proc.wait(timeout=every)
            except subprocess.TimeoutExpired:
                checkpoint()
    except KeyboardInterrupt:
        proc.terminate()  # (mutmut 3.8.1's run does not stop on SIGINT; it does on SIGTERM)
        proc.wait()
        raise
    finally:
        signal.signal(signal.SIGTERM, previous)


# An equivalent python mutant is a row of the table in docs/MUTATION.md, "Equivalent mutants", with
# the mutmut hash of its function's source as it was read: mutmut numbers a function's mutants in
# that source, so a listing holds while the function is unchanged; changed, its survivors are
# counted as survivors again, to be read anew (a listing by name alone came to name other mutants).
EQUIVALENT_ROW = re.compile(r"^\| `(zmpkit\.[\w.ǁ]+__mutmut_\d+)` \| equivalent \| `([0-9a-f]{12})` \|", re.M)


def equivalents(text):
    """{mutant name: the hash of its function's source it was read against} of the listed rows."""
    return dict(EQUIVALENT_ROW.findall(text))


def is_equivalent(mutant, listed, hashes):
    """``mutant`` is listed, for its function's source as it is (``hashes``: {function: hash})."""
    return mutant in listed and listed[mutant] == hashes.get(function_of(mutant))


def to_run_again(ledger, equivalent_file):
    """(the names of the ledger's mutants that survived or had no test, sorted; how many more survived
    but are listed as equivalent for their function's source as the ledger has it: run again, they
    would only survive again, each at the cost of all its tests)."""
    listed = equivalents(equivalent_file.read_text() if equivalent_file.is_file() else "")
    hashes = {function: entry["hash"] for function, entry in ledger["functions"].items()}
    again = [n for n, status in ledger_results(ledger).items() if status in ("survived", "no tests")]
    kept = sorted(n for n in again if not is_equivalent(n, listed, hashes))
    return kept, len(again) - len(kept)


def function_of(mutant):
    """zmpkit.derive.trig.xǁTrigRingǁnormal of zmpkit.derive.trig.xǁTrigRingǁnormal__mutmut_3."""
    return mutant.partition("__mutmut_")[0]


def module_of(mutant):
    """zmpkit.derive.trig of zmpkit.derive.trig.xǁTrigRingǁnormal__mutmut_3."""
    return function_of(mutant).rsplit(".", 1)[0]


def python_results(stage):
    """{mutant name: status} of the stage's last mutmut run."""
    proc = mutmut(stage, "results", "--all", "true", capture=True)
    results = {}
    for line in proc.stdout.splitlines():
        name, sep, status = line.strip().rpartition(": ")
        if sep and "__mutmut_" in name:
            results[name] = status
    return results


# The results kept in the checkout: the full run takes longer than a session, and build/ does not
# outlive one. Per function (module and mutmut's mangled name): the hash mutmut gave its source and
# the exit code of each of its mutants (null: not run); and each run's wall time. A function whose
# source changed gets its stage's entry, i.e. its mutants are run again.
LEDGER = HERE / "mutation_results.json"
# Not carried from the ledger into a stage: "no tests" (33, 5) is decided again by that stage's stats
# at no cost, an interrupted check (2) and a skipped one (34) were not decided.
UNDECIDED = {None, 2, 5, 33, 34}


def empty_ledger():
    return {"mutmut": MUTMUT, "runs": [], "functions": {}}


def load_ledger(path=LEDGER):
    if not path.is_file():
        return empty_ledger()
    ledger = json.loads(path.read_text())
    if ledger.get("mutmut") != MUTMUT:
        raise SystemExit(f"error: {path.name} holds results of mutmut {ledger.get('mutmut')}, "
                         f"not of {MUTMUT} (the `mutation` extra's pin): run without --resume to start over")
    return ledger


def save_ledger(ledger, path=LEDGER):
    """One function a line (a share's diff is the functions it decided); written whole or not at all."""
    def line(entry):  # its hash, then its mutants in mutmut's order (1, 2, ..., 10)
        codes = dict(sorted(entry["exit"].items(), key=lambda item: int(item[0])))
        return json.dumps({"hash": entry["hash"], "exit": codes})
    lines = [f"  {json.dumps(name, ensure_ascii=False)}: {line(entry)}" for name, entry in sorted(ledger["functions"].items())]
    text = (f'{{\n  "mutmut": {json.dumps(ledger["mutmut"])},\n  "runs": {json.dumps(ledger["runs"])},\n'
            f'  "functions": {{\n' + ",\n".join("  " + line for line in lines) + "\n  }\n}\n")
    tmp = path.with_suffix(".tmp")
    tmp.write_text(text)
    tmp.replace(path)


def _read_meta(path, tries=10):
    """A mutmut meta file; one that mutmut is rewriting (it does as a run goes on) is read again."""
    for _ in range(tries - 1):
        try:
            return json.loads(path.read_text())
        except json.JSONDecodeError:
            time.sleep(0.5)
    return json.loads(path.read_text())


def _stage_functions(stage):
    """{module.function: (meta path, hash, {mutant name: exit code})} of every mutated function in the stage."""
    functions = {}
    for meta_path in sorted((stage / "mutants").rglob("*.py.meta")):
        meta = _read_meta(meta_path)
        for name, code in meta["exit_code_by_key"].items():
            function = function_of(name)
            entry = functions.setdefault(function, (meta_path, meta["hash_by_function_name"].get(
                function.rpartition(".")[2]), {}))
            entry[2][name] = code
    return functions


def record(stage, ledger, run=None, start_over=False):
    """The stage's results into ``ledger``: a function the ledger knows by the same hash keeps the
    ledger's result of a mutant the stage has not decided; ``start_over`` (a fresh full run) drops
    the ledger's results and runs first. Functions the stage no longer has are dropped."""
    if start_over:
        ledger["functions"], ledger["runs"] = {}, []
    functions = {}
    for function, (_, digest, codes) in _stage_functions(stage).items():
        kept = ledger["functions"].get(function)
        if kept and kept["hash"] == digest:
            codes = {name: kept["exit"].get(name.rpartition("__mutmut_")[2]) if code is None else code
                     for name, code in codes.items()}
        functions[function] = {"hash": digest,
                               "exit": {name.rpartition("__mutmut_")[2]: code for name, code in codes.items()}}
    ledger["functions"] = functions
    if run:
        ledger["runs"].append(run)
    return ledger


def seed(stage, ledger):
    """The ledger's results into the stage's mutmut meta files, for the mutants the stage has not
    decided of functions whose hash is the ledger's: mutmut runs only the others. Returns how many."""
    by_meta = defaultdict(dict)
    for function, (meta_path, digest, codes) in _stage_functions(stage).items():
        kept = ledger["functions"].get(function)
        if not kept or kept["hash"] != digest:
            continue
        for name, code in codes.items():
            carried = kept["exit"].get(name.rpartition("__mutmut_")[2])
            if code is None and carried not in UNDECIDED:
                by_meta[meta_path][name] = carried
    for meta_path, codes in by_meta.items():
        meta = json.loads(meta_path.read_text())
        meta["exit_code_by_key"].update(codes)
        meta_path.write_text(json.dumps(meta, indent=4))
    return sum(map(len, by_meta.values()))


def ledger_results(ledger):
    """{mutant name: status} of the ledger, in mutmut's words."""
    from mutmut.stats import status_by_exit_code
    return {f"{function}__mutmut_{n}": status_by_exit_code[code]
            for function, entry in ledger["functions"].items() for n, code in entry["exit"].items()}


def decided(ledger):
    """How many python mutants have a result in the ledger."""
    return sum(code is not None for entry in ledger["functions"].values() for code in entry["exit"].values())


def python_seconds(ledger):
    """The wall seconds of every mutmut run the ledger records."""
    return sum(r["ended"] - r["started"] for r in ledger["runs"])


# mutmut generates every mutant at the start of `mutmut run`; this does only that (to sample from them).
GENERATE = ("import mutmut.__main__ as m, os; os.makedirs('mutants', exist_ok=True); m.copy_src_dir(); "
            "m.create_mutants({children})")


def generated_mutants(stage, max_children):
    """The names of every mutant mutmut generates in ``stage`` (generating them if need be)."""
    subprocess.run([sys.executable, "-c", GENERATE.format(children=max_children)], cwd=stage, check=True,
                   capture_output=True)
    names = []
    for meta in sorted((stage / "mutants").rglob("*.py.meta")):
        names += sorted(json.loads(meta.read_text())["exit_code_by_key"])
    return names


def sample(names, patterns, fraction, seed):
    """A seeded random ``fraction`` of each module's mutants matching ``patterns`` (at least one each)."""
    chosen = [n for n in names if not patterns or any(fnmatch.fnmatch(n, p) for p in patterns)]
    by_module = defaultdict(list)
    for name in chosen:
        by_module[module_of(name)].append(name)
    rng = random.Random(seed)
    return sorted(n for module in sorted(by_module) for n in
                  rng.sample(by_module[module], max(1, round(fraction * len(by_module[module])))))


def run_python(patterns, max_children, fresh, tests, fraction=None, seed_=0, plus=()):
    """Run mutmut in the stage, and record its results in the ledger (also when stopped: mutmut has
    kept every result it reached). Not fresh: the ledger's results are carried into the stage first."""
    installed = metadata.version("mutmut")
    if installed != MUTMUT:
        raise SystemExit(f"error: mutmut {installed} is installed; the ledger is of {MUTMUT}: "
                         'pip install -e ".[mutation]"')
    start_over = fresh and not patterns and fraction is None  # a fresh full run: a new ledger
    ledger = empty_ledger() if start_over else load_ledger()
    stage = stage_python(fresh, tests)
    added = keep_results_for_added_tests(stage)
    if added:
        print(f"mutmut: {added} test file(s) appended to the selection: the stage's results are kept, "
              "and mutmut maps the new tests alone", flush=True)
    start = time.perf_counter()
    if fraction is not None or not fresh:
        names = generated_mutants(stage, max_children)
    if not fresh:
        print(f"mutmut: {seed(stage, ledger)} results carried from {LEDGER.relative_to(ROOT)}", flush=True)
    if fraction is not None:
        patterns = sample(names, patterns, fraction, seed_)
        print(f"mutmut: a sample of {len(patterns)} mutants ({fraction:.0%} of each module's, seed {seed_})", flush=True)
        patterns = sorted(set(patterns) | set(plus))
    before, started = decided(record(stage, deepcopy(ledger))), time.time()

    def write_ledger():  # what the stage has decided so far, with this run's wall time so far
        run = {"started": round(started), "ended": round(time.time()), "decided_before": before}
        current = record(stage, deepcopy(ledger), run, start_over)
        run["decided_after"] = decided(current)
        save_ledger(current)

    stopped = False
    try:
        code = mutmut_run(stage, ["--max-children", str(max_children), *patterns],
                          (lambda: None) if tests else write_ledger)
    except KeyboardInterrupt:
        stopped = True
    finally:
        if tests:  # results of another test selection than [tool.mutmut]'s are not the score's
            print(f"mutmut: --tests: the results are not recorded in {LEDGER.relative_to(ROOT)}", flush=True)
        else:
            write_ledger()
    if stopped:
        raise SystemExit(f"mutmut: stopped; what it decided is in {LEDGER.relative_to(ROOT)} (go on with --resume)")
    elapsed = time.perf_counter() - start
    results = python_results(stage)
    if patterns:
        results = {k: v for k, v in results.items() if any(fnmatch.fnmatch(k, p) for p in patterns)}
    if code:  # e.g. a test fails unmutated, or under mutmut's stats collection
        raise SystemExit(f"error: mutmut run failed (exit {code}); see its output above "
                         "(debug = true in [tool.mutmut] shows the tests' output)")
    return results, elapsed, {function: digest for function, (_, digest, _) in _stage_functions(stage).items()}


# ---------------------------------------------------------------- template mutants

def load_template_mutants(ids=()):
    mutants = tomllib.loads(TEMPLATE_MUTANTS.read_text())["mutant"]
    known = {m["id"] for m in mutants}
    unknown = sorted(set(ids) - known)
    if unknown:
        raise SystemExit(f"error: unknown template mutant(s) {', '.join(unknown)}; "
                         f"{TEMPLATE_MUTANTS.relative_to(ROOT)} lists {', '.join(sorted(known))}")
    for m in mutants:
        text = (ROOT / TEMPLATES / m["template"]).read_text()
        if text.count(m["find"]) != 1:
            raise SystemExit(f"error: template mutant {m['id']}: its find text occurs {text.count(m['find'])} "
                             f"times in {TEMPLATES}/{m['template']}, not once")
    return [m for m in mutants if not ids or m["id"] in ids]


def copy_checkout(dest):
    """The tracked files under CHECKOUT (as in the working tree) and the build's objects, into dest."""
    if dest.exists():
        shutil.rmtree(dest)
    listed = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True).stdout
    for name in filter(None, listed.decode().split("\0")):
        if name.startswith(CHECKOUT) and (ROOT / name).is_file():
            (dest / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / name, dest / name)
    # the import path of the copy: zmpkit/derive and zmpkit/runtime linked to the copy's packages
    package = dest / "_path" / "zmpkit"
    package.mkdir(parents=True)
    for name in ("derive", "runtime"):
        (package / name).symlink_to(Path("..", "..", name))
    return dest


def _environment(copy):
    env = {k: v for k, v in os.environ.items() if k != "PYTHONHASHSEED"}
    env["PYTHONPATH"] = str(copy / "_path")
    if shutil.which("ccache") and "CC" not in env:
        env["CC"] = "ccache gcc"
    return env


REGENERATE = "import sys; from zmpkit.derive.codegen.regenerate import main; sys.exit(main(sys.argv[1:]))"
WHERE = "import zmpkit.runtime as r, zmpkit.derive as d; print(r.__file__); print(d.__file__)"


def run_template_mutant(m, timeout):
    """'killed', 'survived' or 'killed (regenerate failed)' ..., and the seconds it took."""
    start = time.perf_counter()
    copy = copy_checkout(WORK / "templates" / "checkout")  # one path: ccache hits across mutants
    template = copy / TEMPLATES / m["template"]
    template.write_text(template.read_text().replace(m["find"], m["replace"]))
    env = _environment(copy)
    regen = subprocess.run([sys.executable, "-P", "-c", REGENERATE, "--root", str(copy), "--model",
                            m.get("model", "point_mass")], cwd=copy, env=env, capture_output=True, text=True)
    if regen.returncode:
        return f"killed (regenerate or build failed: {regen.stderr.strip().splitlines()[-1:]})", time.perf_counter() - start
    where = subprocess.run([sys.executable, "-P", "-c", WHERE], cwd=copy, env=env, capture_output=True, text=True)
    if not all(Path(line).resolve().is_relative_to(copy.resolve()) for line in where.stdout.split()) or where.returncode:
        raise SystemExit(f"error: the copy {copy} does not import its own zmpkit ({where.stdout}{where.stderr})")
    try:
        tests = subprocess.run([sys.executable, "-P", "-m", "pytest", "-q", "-x", "-p", "no:cacheprovider", *m["tests"]],
                               cwd=copy, env=env, capture_output=True, text=True, timeout=timeout)
        failed = re.search(r"^FAILED (\S+)", tests.stdout, re.M)
        status = ("survived" if tests.returncode == 0 else f"killed by {failed.group(1)}" if failed and
                  tests.returncode == 1 else f"error (pytest exit {tests.returncode})")
        if tests.returncode == 5:
            raise SystemExit(f"error: template mutant {m['id']}: its tests {m['tests']} select nothing")
    except subprocess.TimeoutExpired:
        status = "timeout"
    shutil.rmtree(copy)
    return status, time.perf_counter() - start


def run_templates(ids, timeout):
    """{id: status}, after a baseline: the unchanged copy must pass every mutant's tests."""
    results = {}
    start = time.perf_counter()
    mutants = load_template_mutants(ids)
    tests = [arg for m in mutants for arg in m["tests"] if arg.startswith("tests/")]  # whole files
    baseline = {"id": "baseline", "template": mutants[0]["template"], "find": "", "replace": "",
                "tests": list(dict.fromkeys(tests))}
    status, seconds = run_template_mutant(baseline, timeout)
    print(f"  template {'(none: baseline)':24s} {seconds:6.1f} s  {'passes' if status == 'survived' else status}",
          flush=True)
    if status != "survived":
        raise SystemExit(f"error: the unmutated copy fails its tests ({status}): no template mutant can be scored")
    for m in mutants:
        status, seconds = run_template_mutant(m, timeout)
        if status == "survived" and m.get("equivalent"):
            status = "equivalent"
        results[m["id"]] = status
        print(f"  template {m['id']:24s} {seconds:6.1f} s  {status}  ({m['what']})", flush=True)
    return results, time.perf_counter() - start


# ---------------------------------------------------------------- the score

def score_table(by_module):
    """Lines: per module killed / survived / equivalent / no tests / other, and the score."""
    lines = [f"{'module':40s} {'mutants':>7s} {'killed':>7s} {'survived':>8s} {'equiv':>6s} {'no tests':>8s} "
             f"{'not run':>7s} {'other':>6s} {'score':>7s}"]
    total = Counter()
    for module in sorted(by_module):
        c = Counter(_column(status) for status in by_module[module])
        total.update(c)
        lines.append(_row(module, c))
    lines.append(_row("total", total))
    return lines, total


def _column(status):
    """The score table's column of a mutant's status."""
    if killed(status):
        return "killed"
    if status == "not checked":
        return "not run"
    return status if status in ("survived", "equivalent", "no tests") else "other"


def _row(name, c):
    n = sum(c.values())
    tested = c["killed"] + c["survived"]
    score = f"{100 * c['killed'] / tested:6.1f}%" if tested else "     -"
    return (f"{name:40s} {n:7d} {c['killed']:7d} {c['survived']:8d} {c['equivalent']:6d} {c['no tests']:8d} "
            f"{c['not run']:7d} {c['other']:6d} {score:>7s}")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--python", nargs="*", metavar="PATTERN",
                        help="run mutmut only (on the mutants matching PATTERNs; none: all of derive/ and runtime/)")
    parser.add_argument("--tests", nargs="+", metavar="FILE",
                        help="the python mutants' test selection instead of pyproject.toml's (e.g. to run one module fast)")
    parser.add_argument("--sample", type=float, metavar="FRACTION",
                        help="run a seeded random FRACTION of each module's python mutants (e.g. 0.1)")
    parser.add_argument("--seed", type=int, default=0, help="the sample's seed (default %(default)s)")
    parser.add_argument("--plus", nargs="+", default=(), metavar="NAME",
                        help="with --sample: these mutants too (e.g. an earlier sample's survivors)")
    parser.add_argument("--templates", nargs="*", metavar="ID", help="run the template mutants only (those IDs)")
    parser.add_argument("--equivalent", default=str(ROOT / "docs" / "MUTATION.md"),
                        help="the file listing equivalent python mutants: rows | `name` | equivalent | `hash` | why | "
                             "(default %(default)s)")
    parser.add_argument("--max-children", type=int, default=os.cpu_count() or 2)
    parser.add_argument("--resume", action="store_true",
                        help="go on: keep build/mutation/python and carry the results tests/mutation/mutation_results.json "
                             "keeps into it (without it, a run of all the mutants starts both over)")
    parser.add_argument("--survivors", action="store_true",
                        help="run again, by name, every python mutant that survived or had no test in "
                             "tests/mutation/mutation_results.json (mutmut runs a mutant once and keeps its result: a "
                             "test written since is not run on it), but those listed as equivalent")
    parser.add_argument("--report", action="store_true",
                        help="run nothing: the score of the python mutants run so far (tests/mutation/mutation_results.json)")
    parser.add_argument("--test-timeout", type=float, default=900, help="seconds for a template mutant's tests")
    args = parser.parse_args(argv)
    for flag, given in (("--report", args.report), ("--survivors", args.survivors)):
        if given and not load_ledger()["functions"]:
            raise SystemExit(f"error: {flag}: {LEDGER.relative_to(ROOT)} records no mutmut run to read")
    if args.survivors:
        args.python, skipped = to_run_again(load_ledger(), Path(args.equivalent))
        args.resume = True
        print(f"mutmut: the {len(args.python)} survivors and mutants without a test again (not the {skipped} "
              "listed as equivalent)", flush=True)
        if not args.python:
            return 0
    if args.report:
        args.python = args.python or []
    both = args.python is None and args.templates is None
    start = time.perf_counter()
    by_module = defaultdict(list)
    survivors = []
    if both or args.python is not None:
        listed = equivalents(Path(args.equivalent).read_text() if Path(args.equivalent).is_file() else "")
        if args.report:
            ledger = load_ledger()
            results, seconds = ledger_results(ledger), python_seconds(ledger)
            hashes = {function: entry["hash"] for function, entry in ledger["functions"].items()}
        else:
            results, seconds, hashes = run_python(args.python or [], args.max_children, not args.resume, args.tests,
                                                  args.sample, args.seed, args.plus)
        for name, status in sorted(results.items()):
            status = "equivalent" if status == "survived" and is_equivalent(name, listed, hashes) else status
            by_module[module_of(name)].append(status)
            if status == "survived":
                survivors.append(name)
        print(f"mutmut: {len(results)} mutants; {seconds / 3600:.2f} h of mutmut runs so far ({LEDGER.relative_to(ROOT)})" if args.report
              else f"mutmut: {len(results)} mutants in {seconds:.0f} s")
    if both or args.templates is not None:
        results, seconds = run_templates(args.templates or [], args.test_timeout)
        for name, status in results.items():
            by_module["templates (" + TEMPLATES + ")"].append(status)
            if status == "survived":
                survivors.append(f"template {name}")
        print(f"templates: {len(results)} mutants in {seconds:.0f} s")
    lines, total = score_table(by_module)
    print("\n".join(lines))
    reached = total["killed"] + total["survived"] + total["no tests"]
    if reached:
        print(f"score counting a mutant no selected test reaches as not killed: {total['killed']} / {reached} = "
              f"{100 * total['killed'] / reached:.1f}%")
    for name in survivors:
        print(f"survived: {name}")
    print(f"run time: {time.perf_counter() - start:.0f} s")
    return 0 if total["survived"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
