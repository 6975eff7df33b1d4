"""derive and runtime stay apart: `zmpkit simulate` (CLI parsing included) and `zmpkit --help` never
import sympy, casadi, jinja2 or zmpkit.derive, and work with zmpkit.derive broken or missing."""
import subprocess
import sys

import pytest

FORBIDDEN = ("sympy", "casadi", "jinja2")

# Runs the CLI in-process, optionally with zmpkit.derive made unimportable, then lists what got imported.
PROBE = """
import sys
if {block}:  # False, "missing" (no derive extra) or "broken" (zmpkit.derive fails to import)
    class Block:
        def find_spec(self, name, path=None, target=None):
            if name.split(".")[0] in {forbidden}:
                raise ModuleNotFoundError("no module " + name, name=name)  # the derive extra not installed
            if {block} == "broken" and name.startswith("zmpkit.derive"):
                raise ImportError("blocked: " + name)
    sys.meta_path.insert(0, Block())
from zmpkit.runtime import cli
try:
    code = cli.main({argv})
except SystemExit as exc:
    code = exc.code
bad = sorted(m for m in sys.modules if m.split(".")[0] in {forbidden} or m.startswith("zmpkit.derive"))
print("EXIT", code, "IMPORTED", bad)
"""


@pytest.mark.parametrize("argv", [["simulate", "--steps", "2"], ["simulate", "point_mass", "--duration", "1"],
                                  ["--help"], ["simulate", "--help"]])
@pytest.mark.parametrize("block", [False, '"missing"', '"broken"'], ids=["installed", "no-extra", "derive-broken"])
def test_simulate_and_help_never_import_derive(argv, block, tmp_path):
    code = PROBE.format(block=block, forbidden=FORBIDDEN, argv=argv)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path)
    assert "EXIT 0 IMPORTED []" in proc.stdout, proc.stdout + proc.stderr


@pytest.mark.parametrize("argv", [["derive", "articulated"], ["regenerate", "--check"], ["regenerate", "--help"]])
@pytest.mark.parametrize("block,says", [('"missing"', "needs the derive extra"), ('"broken"', "cannot import")])
def test_derive_tools_without_the_extra_say_so_in_one_line(argv, block, says, tmp_path):
    code = PROBE.format(block=block, forbidden=FORBIDDEN, argv=argv)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path)
    assert "EXIT 2" in proc.stdout, proc.stdout + proc.stderr
    assert proc.stderr.count("\n") == 1 and says in proc.stderr and "Traceback" not in proc.stderr
