"""Imported by every python process a test starts during tests/mutation/mutation.py's mutmut run
(this directory is first on their PYTHONPATH).

- While mutmut records which tests call which function (MUTANT_UNDER_TEST=stats), such a process
  (``python -m zmpkit.runtime.cli ...``) cannot keep its records: they live in mutmut's own
  process. So it writes the functions it called to a file in ZMPKIT_MUTMUT_HITS, and
  zmpkit_mutation_plugin adds them to the test that started it.
- For a mutant, the process runs that mutant (MUTANT_UNDER_TEST is inherited).
- A module run with ``-m`` is ``__main__`` in that process, and mutmut's trampolines name a
  function by its module: the names are mapped to the module's own both ways, or the CLI's mutants
  would be recorded under ``__main__`` and never switched on in ``python -m zmpkit.runtime.cli``.
"""
import os
import sys

_mode = os.environ.get("MUTANT_UNDER_TEST")
_argv = getattr(sys, "orig_argv", [])
_main = _argv[_argv.index("-m") + 1] if "-m" in _argv[:-1] else None  # the module run as __main__

if _mode == "stats" and not os.environ.get("ZMPKIT_MUTMUT_HITS"):
    os.environ["MUTANT_UNDER_TEST"] = ""  # started outside a recorded test: record nothing
elif _mode == "stats":
    import atexit

    import mutmut.mutation.trampoline as _trampoline

    _hits = set()

    def _record(name, caller=None):  # what mutmut.stats.record_trampoline_hit adds to _stats
        if _main and name.startswith("__main__."):
            name = _main + name[len("__main__"):]
        _hits.add(name)

    def _write():
        if _hits:
            path = os.path.join(os.environ["ZMPKIT_MUTMUT_HITS"], f"{os.getpid()}.txt")
            with open(path + ".part", "w") as f:
                f.write("\n".join(sorted(_hits)))
            os.replace(path + ".part", path)

    _trampoline.record_trampoline_hit = _record
    atexit.register(_write)
elif _mode and _main and _mode.startswith(_main + ".") and _mode.count(".") == _main.count(".") + 1:
    import mutmut.mutation.trampoline as _trampoline

    _as_main = "__main__" + _mode[len(_main):]
    _trampoline.get_mutant_under_test = lambda: _as_main
