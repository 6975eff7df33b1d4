"""The derivation notebooks: stored without outputs, every cell runs, and the executed outputs hold
what each is meant to show: an image for every cell that plots, rendered equations for every cell
that displays one."""
import re

import nbformat
import pytest
from nbclient import NotebookClient

from support.paths import README, ROOT

NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))
PLOTS = re.compile(r"plt\.show\(|plots\.\w+\(|plt\.subplots\(")
EQUATIONS = re.compile(r"(?<![.\w])show\(|display\(Math")


def test_the_paper_notebooks_exist():
    names = {p.name for p in NOTEBOOKS}
    assert {"01_point_mass.ipynb", "02_articulated.ipynb", "03_prismatic.ipynb", "04_walking.ipynb"} <= names


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_stored_without_outputs(path):
    nb = nbformat.read(path, as_version=4)
    for cell in nb.cells:
        if cell.cell_type == "code":
            assert cell.outputs == [] and cell.execution_count is None, f"{path.name} has stored outputs"


COMPARES = re.compile(r"is_zero\(|simplify\(.*\) == 0|np\.max\(np\.abs\(")


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_every_comparison_is_asserted(path):
    """A cell that compares (a symbolic identity, a numeric difference) asserts the result: a printed
    False would pass."""
    nb = nbformat.read(path, as_version=4)
    for i, cell in enumerate(c for c in nb.cells if c.cell_type == "code"):
        if COMPARES.search(cell.source):
            assert "assert " in cell.source, f"{path.name}: code cell {i} compares without asserting"


def without_definitions(source):
    """The cell's source less its function definitions (a helper that would show is not a call)."""
    kept, inside = [], False
    for line in source.splitlines():
        if line.startswith("def "):
            inside = True
        elif inside and line and not line[0].isspace():
            inside = False
        if not inside:
            kept.append(line)
    return "\n".join(kept)


def _shown(cell, mime):
    return sum(mime in o.get("data", {}) for o in cell.outputs if o.output_type in ("display_data", "execute_result"))


@pytest.mark.slow
@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_runs_and_shows_its_figures_and_equations(path, tmp_path):
    nb = nbformat.read(path, as_version=4)
    NotebookClient(nb, timeout=120, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}).execute()
    code = [c for c in nb.cells if c.cell_type == "code"]
    errors = [o for c in code for o in c.outputs if o.output_type == "error"]
    assert not errors, errors[0].get("evalue") if errors else ""
    for i, cell in enumerate(code):
        source = without_definitions(cell.source)
        if PLOTS.search(source):
            assert _shown(cell, "image/png") >= 1, f"{path.name}: code cell {i} plots but shows no image"
        if EQUATIONS.search(source):
            assert _shown(cell, "text/latex") >= 1, f"{path.name}: code cell {i} shows no equation"




def _readme_section(heading):
    return README.read_text().split(f"\n## {heading}\n", 1)[1].split("\n## ", 1)[0]


def test_the_readme_lists_every_notebook():
    listed = set(re.findall(r"`(\w+\.ipynb)`", _readme_section("Notebooks")))
    missing = sorted({p.name for p in NOTEBOOKS} - listed)
    assert not missing, f"README's Notebooks section does not list {missing}"


def test_the_readme_runs_the_notebooks_with_what_dev_installs():
    """The README's headless command is nbclient's ``jupyter execute`` (what this file uses), and
    nbclient is in the dev extra; no other runner (nbconvert is not installed) is named."""
    from importlib.metadata import entry_points, requires
    section = _readme_section("Notebooks")
    assert "`jupyter execute notebooks/*.ipynb`" in section and "nbconvert" not in README.read_text()
    script, = entry_points(group="console_scripts", name="jupyter-execute")
    assert script.dist.name == "nbclient"
    assert any(re.match(r"nbclient\b.*extra == .dev.", req) for req in requires("zmpkit")), requires("zmpkit")
