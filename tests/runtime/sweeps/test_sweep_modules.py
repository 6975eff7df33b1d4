"""The sweep's modules (issue 30): small, of one job each, none reaching into another's private
names, and ``zmpkit.runtime.sweeps`` handing on every public name they define, so that callers,
notebooks and the CLI import from it unchanged."""
import ast
import importlib
from pathlib import Path

import pytest

from zmpkit.runtime import sweeps

RUNTIME = Path(sweeps.__file__).parent
MODULES = sorted(RUNTIME.glob("sweep*.py"))  # sweeps.py, sweep_plan.py, ..., sweep_plot.py
MOST_LINES = 300  # issue 30: no module over ~300 lines


def _private_names_used(path):
    """The private names ``path`` takes from another module: ``from M import _x``, or ``m._x``
    where ``m`` is a module it imported."""
    tree = ast.parse(path.read_text())
    modules, used = set(), []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module != "__future__":
            for alias in node.names:
                if alias.name.startswith("_"):
                    used.append(f"from {'.' * node.level}{node.module or ''} import {alias.name}")
                modules.add(alias.asname or alias.name)  # a module or a name: only modules have attributes used
        elif isinstance(node, ast.Import):
            modules.update((alias.asname or alias.name).split(".")[0] for alias in node.names)
    for node in ast.walk(tree):
        if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id in modules
                and node.attr.startswith("_") and not node.attr.startswith("__")):
            used.append(f"{node.value.id}.{node.attr}")
    return used


@pytest.mark.no_mutation  # reads the modules' source text, which mutmut rewrites (trampolines)
def test_the_sweep_modules_exist_and_each_is_at_most_300_lines():
    assert {"sweeps.py", "sweep_plan.py", "sweep_run.py", "sweep_plot.py"} <= {p.name for p in MODULES}
    long = {p.name: n for p in MODULES if (n := len(p.read_text().splitlines())) > MOST_LINES}
    assert long == {}, f"over {MOST_LINES} lines: {long}"


@pytest.mark.no_mutation  # reads the modules' source text, which mutmut rewrites (trampolines)
def test_no_sweep_module_uses_a_private_name_of_another_module():
    used = {p.name: names for p in MODULES if (names := _private_names_used(p))}
    assert used == {}, f"private names taken from other modules: {used}"


def _defined(path):
    """The names ``path`` defines at its top level (functions, classes, constants), not those it imports."""
    names = []
    for node in ast.parse(path.read_text()).body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            names.append(node.name)
        elif isinstance(node, ast.Assign):
            names += [target.id for target in node.targets if isinstance(target, ast.Name)]
    return names


def test_sweeps_hands_on_every_public_name_the_sweep_modules_define():
    """Each public function, class and constant of sweep_plan, sweep_run, ... is ``sweeps.NAME``,
    the same object, and listed in ``sweeps.__all__`` (the feasibility map is sweep_plot's, imported
    only when plotting)."""
    handed = set()
    for path in MODULES:
        if path.stem in ("sweeps", "sweep_plot"):
            continue
        module = importlib.import_module(f"zmpkit.runtime.{path.stem}")
        for name in _defined(path):
            if not name.startswith("_"):
                assert getattr(sweeps, name, None) is getattr(module, name), f"sweeps.{name} is not {path.stem}.{name}"
                handed.add(name)
    assert sorted(sweeps.__all__) == sorted(handed)
