"""A stage's mutants of some functions against a few fast tests, in seconds, before mutmut's run
reaches them (issue 14): which of them those tests let pass, to read and kill or list as
equivalent while the run is elsewhere.

    python tests/mutation/mutation_probe.py 'zmpkit.runtime.mujoco.x_model__*' -- tests/runtime/mujoco/test_mujoco_parts.py
    python tests/mutation/mutation_probe.py 'zmpkit.runtime.plots.x_animate__*' -- tests/runtime/outputs/test_figures.py -k anim

It needs the stage `mutation.py --python` makes (build/mutation/python/mutants; a run may be going
on in it: the probe only reads it). Each mutant runs the pytest arguments in a process forked from
one that has imported the heavy libraries but not zmpkit, as mutmut's own runner does, so nothing
of one mutant's zmpkit is seen by the next. It prints the mutants that pass them. It records
nothing: the ledger holds mutmut's runs only, of every test that reaches a function, so a mutant
the probe lets pass may still be killed by a slower test there.
"""
from __future__ import annotations

import argparse
import contextlib
import fnmatch
import importlib
import os
import sys
import time

import mutation

SURVIVED, KILLED = "survived", "killed"


def mutants(stage, patterns):
    """The stage's mutant names matching any of ``patterns`` (fnmatch), by function and number."""
    names = [name for _, _, codes in mutation._stage_functions(stage).values() for name in codes
             if any(fnmatch.fnmatchcase(name, p) for p in patterns)]
    return sorted(names, key=lambda n: (mutation.function_of(n), int(n.rpartition("_")[2])))


def _pytest_exit(stage, mutant, pytest_args):
    """pytest's exit status for ``pytest_args`` in a forked child under ``mutant`` ("" for none),
    the stage's mutated sources first on its path."""
    pid = os.fork()
    if pid == 0:  # the child: mutmut's trampolines read the mutant from the environment
        code = 3
        try:
            sys.path.insert(0, str(stage / "mutants" / "src"))
            os.environ["MUTANT_UNDER_TEST"] = mutant
            import pytest
            with open(os.devnull, "w") as quiet, contextlib.redirect_stdout(quiet), contextlib.redirect_stderr(quiet):
                code = int(pytest.main(["-x", "-q", "-p", "no:cacheprovider", "-W", "ignore", *pytest_args]))
        finally:
            os._exit(code)
    return os.waitstatus_to_exitcode(os.waitpid(pid, 0)[1])


def probe(stage, patterns, pytest_args, preload=mutation.PRELOADED, report=None):
    """{mutant: "survived" (the tests pass), "killed" or "killed (exit N)"} of the matching mutants;
    ``report(mutant, status)`` is called as each is decided (a probe can take most of an hour)."""
    names = mutants(stage, patterns)
    if not names:
        raise SystemExit(f"error: no mutant of {stage / 'mutants'} matches {' '.join(patterns)}")
    for module in preload:  # imported once here, as mutmut's fork server does
        with contextlib.suppress(ImportError):
            importlib.import_module(module)
    clean = _pytest_exit(stage, "", pytest_args)
    if clean != 0:
        raise SystemExit(f"error: the tests {' '.join(pytest_args)} do not pass unmutated (pytest exit {clean})")
    results = {}
    for name in names:
        code = _pytest_exit(stage, name, pytest_args)
        results[name] = SURVIVED if code == 0 else KILLED if code == 1 else f"{KILLED} (exit {code})"
        if report is not None:
            report(name, results[name])
    return results


def _print_survivor(name, status):
    """Each mutant the tests let pass, printed as it is found (flushed: the output is often a file)."""
    if status == SURVIVED:
        print(f"survived: {name}", flush=True)


def main(argv=None):
    argv = sys.argv[1:] if argv is None else list(argv)
    split = argv.index("--") if "--" in argv else len(argv)
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     usage="%(prog)s PATTERN [PATTERN ...] -- PYTEST_ARGS")
    parser.add_argument("patterns", nargs="+", metavar="PATTERN", help="mutant names (fnmatch), e.g. 'zmpkit.runtime.walk.x_pack__*'")
    args = parser.parse_args(argv[:split])
    pytest_args = argv[split + 1:]
    if not pytest_args:
        parser.error("give the tests after --, e.g. -- tests/derive/test_trig.py")
    stage = mutation.WORK / "python"
    if not (stage / "mutants").is_dir():
        raise SystemExit(f"error: no stage at {stage}: make one with python tests/mutation/mutation.py --python --resume")
    start = time.perf_counter()
    results = probe(stage, args.patterns, pytest_args, report=_print_survivor)
    passed = [name for name, status in results.items() if status == SURVIVED]
    print(f"probe: {len(passed)} of {len(results)} mutants pass {' '.join(pytest_args)} "
          f"({time.perf_counter() - start:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
