"""A pytest plugin for tests/mutation/mutation.py's mutmut run (``-p zmpkit_mutation_plugin`` in
[tool.mutmut] pytest_add_cli_args; this directory is on the run's PYTHONPATH).

- Stats run: the functions the test's python subprocesses called (see sitecustomize.py here) count
  as called by that test, so a function reached only through ``zmpkit ...`` gets its tests.
- Stats run: what runs at import (decorators, the models' declarations, module constants) runs
  while pytest collects, before any test, and mutmut would give it to the first test only; it is
  recorded for every test, since each test runs on what was imported with the mutant active.
- Stats run: every ``lru_cache`` of zmpkit is cleared before each test, so that a function a cached
  result hides (a derivation's, ``derive.model``'s) is recorded for every test that needs it, not
  for the first one only. (A module-scoped fixture's work is still recorded for its first test.)
- Mutant run: a mutant's tests run fastest first (by their clean durations in mutmut-stats.json),
  module by module, so a mutant that a quick test kills does not wait for the slow ones (mutmut
  runs with -x and hands pytest its tests in set order).
"""
import json
import os
import shutil
import sys
import tempfile
from pathlib import Path

import pytest

NOT_A_MUTANT = {"", "stats", "fail", "mutant_generation"}


def pytest_configure(config):
    if os.environ.get("MUTANT_UNDER_TEST") == "stats":
        os.environ["ZMPKIT_MUTMUT_HITS"] = tempfile.mkdtemp(prefix="zmpkit-mutmut-hits-")


def pytest_unconfigure(config):
    hits_dir = os.environ.pop("ZMPKIT_MUTMUT_HITS", None)
    if hits_dir:
        shutil.rmtree(hits_dir, ignore_errors=True)


_AT_IMPORT = set()  # the functions called while the test modules were collected


def pytest_collection_finish(session):
    if os.environ.get("ZMPKIT_MUTMUT_HITS"):
        from mutmut.state import state

        _AT_IMPORT.update(state()._stats)


def pytest_runtest_setup(item):
    if os.environ.get("ZMPKIT_MUTMUT_HITS"):
        for name, module in list(sys.modules.items()):
            if name.startswith("zmpkit.") and module is not None:
                for value in list(vars(module).values()):
                    if callable(getattr(value, "cache_clear", None)) and hasattr(value, "cache_info"):
                        value.cache_clear()


@pytest.hookimpl(tryfirst=True)  # before mutmut's StatsCollector hands _stats to this test
def pytest_runtest_teardown(item, nextitem):
    hits_dir = os.environ.get("ZMPKIT_MUTMUT_HITS")
    if not hits_dir:
        return
    from mutmut.state import state

    state()._stats.update(_AT_IMPORT)
    for path in Path(hits_dir).glob("*.txt"):
        state()._stats.update(path.read_text().split())
        path.unlink()


@pytest.hookimpl(trylast=True)
def pytest_collection_modifyitems(session, config, items):
    if os.environ.get("MUTANT_UNDER_TEST", "") in NOT_A_MUTANT or not Path("mutmut-stats.json").is_file():
        return
    duration = json.loads(Path("mutmut-stats.json").read_text())["duration_by_test"]

    def seconds(item):
        return duration.get(item.nodeid, duration.get("mutants/" + item.nodeid, 0.0))

    modules = {}
    for item in items:
        modules.setdefault(item.nodeid.split("::")[0], []).append(item)
    ordered = sorted(modules.values(), key=lambda group: min(map(seconds, group)))
    items[:] = [item for group in ordered for item in sorted(group, key=seconds)]
