"""zmpkit regenerate runs the checkout's own code, never the caller's directory's or an installed
copy's, and reports every failure as one line (a traceback only with --debug)."""
import shutil
import subprocess
import sys

import pytest

from support.regenerate_checkout import ROOT, copy_checkout, environment, load_regenerate_module, regenerate, tree

# regenerate in a child process per test, minutes per mutant reached; test_regenerate_in_process.py
# runs the same helpers in process for the mutation run.
pytestmark = pytest.mark.no_mutation


@pytest.fixture(scope="module")
def checkout(tmp_path_factory):
    return copy_checkout(tmp_path_factory.mktemp("repo"))


@pytest.mark.slow  # 4-7 s: the default tier keeps this file's quicker cases of the same behaviour
def test_code_in_the_current_directory_is_never_run(checkout, tmp_path):
    marker = tmp_path / "ran"
    for module in ("jinja2", "sympy", "casadi", "numpy", "zmpkit"):
        (tmp_path / f"{module}.py").write_text(f"open({str(marker)!r}, 'a').write('{module} ')\n")
    proc = regenerate(checkout, "--model", "point_mass", "--check", cwd=tmp_path)  # renders: imports jinja2
    assert proc.returncode == 0, proc.stderr
    assert not marker.exists(), f"imported from the current directory: {marker.read_text()}"


@pytest.mark.slow  # 4-7 s: the default tier keeps this file's quicker cases of the same behaviour
def test_derives_from_the_checkout_not_an_installed_copy(checkout, tmp_path):
    """With an installed (non-editable) copy of derive on the path, --check of a checkout whose
    declaration was edited fails: it derived from the checkout."""
    site = tmp_path / "site"
    shutil.copytree(ROOT / "derive", site / "zmpkit" / "derive", ignore=shutil.ignore_patterns("__pycache__"))
    declaration = checkout / "derive" / "models" / "prismatic.py"
    original = declaration.read_text()
    assert "1.75," in original
    declaration.write_text(original.replace("1.75,", "1.80,", 1))
    try:
        env = environment(PYTHONPATH=str(site))
        where = subprocess.run([sys.executable, "-P", "-c", "import zmpkit.derive; print(zmpkit.derive.__file__)"],
                               capture_output=True, text=True, env=env, cwd=tmp_path)
        assert where.stdout.strip() == str(site / "zmpkit" / "derive" / "__init__.py")  # the installed copy
        proc = regenerate(checkout, "--model", "prismatic", "--check", env=env, cwd=tmp_path)
        assert proc.returncode == 1, proc.stdout + proc.stderr
        assert "generated/manifest.json: differs" in proc.stdout
        assert '-     "value": 1.75' in proc.stdout.splitlines() and '+     "value": 1.8' in proc.stdout.splitlines()
    finally:
        declaration.write_text(original)


@pytest.mark.slow  # 4-7 s: the default tier keeps this file's quicker cases of the same behaviour
def test_a_syntax_error_in_a_geometry_is_one_line_and_writes_nothing(checkout):
    declaration = checkout / "derive" / "models" / "prismatic.py"
    original = declaration.read_text()
    before = tree(checkout / "generated")
    lines = original.splitlines(keepends=True)
    broken = next(i for i, line in enumerate(lines) if line.startswith("GEOMETRY = LegGeometry("))
    lines.insert(broken, "def oops(:\n")
    declaration.write_text("".join(lines))
    try:
        proc = regenerate(checkout)
        assert proc.returncode == 2
        assert proc.stderr.splitlines() == [
            f"zmpkit regenerate: error: derive/models/prismatic.py, line {broken + 1}: GeometryError: syntax "
            "error: invalid syntax; generated/ is unchanged"]
        assert tree(checkout / "generated") == before
        assert sorted(p.name for p in checkout.iterdir()) == [".regenerate.lock", "derive", "generated",
                                                               "pyproject.toml"]

        proc = regenerate(checkout, "--debug")
        assert proc.returncode == 2 and "Traceback (most recent call last)" in proc.stderr
        assert proc.stderr.splitlines()[-1].startswith("zmpkit regenerate: error: derive/models/prismatic.py, line")
    finally:
        declaration.write_text(original)


def test_an_invalid_declaration_is_one_line_naming_the_file(checkout):
    declaration = checkout / "derive" / "models" / "prismatic.py"
    original = declaration.read_text()
    before = tree(checkout / "generated")
    declaration.write_text(original.replace('name="prismatic"', 'name="pris-matic"', 1))
    try:
        proc = regenerate(checkout)
        assert proc.returncode == 2
        assert len(proc.stderr.splitlines()) == 1 and "Traceback" not in proc.stderr
        line = proc.stderr.strip()
        assert line.startswith("zmpkit regenerate: error: derive/models/prismatic.py, line ")
        assert "GeometryError: geometry name 'pris-matic' must be a Python identifier" in line
        assert tree(checkout / "generated") == before
    finally:
        declaration.write_text(original)


def test_an_error_in_rendering_is_one_line_and_writes_nothing(checkout):
    template = checkout / "derive" / "codegen" / "templates" / "rollout.h.jinja"
    original = template.read_text()
    before = tree(checkout / "generated")
    template.write_text(original + "{% for x in %}\n")
    try:
        proc = regenerate(checkout, "--model", "point_mass")
        assert proc.returncode == 2
        assert len(proc.stderr.splitlines()) == 1 and "Traceback" not in proc.stderr
        assert "rollout.h.jinja" in proc.stderr and "TemplateSyntaxError" in proc.stderr
        assert "generated/ is unchanged" in proc.stderr
        assert tree(checkout / "generated") == before
    finally:
        template.write_text(original)


def test_bad_arguments_are_one_line():
    proc = regenerate(ROOT, "--bogus")
    assert proc.returncode == 2
    assert proc.stderr.splitlines() == ["zmpkit regenerate: error: unrecognized arguments: --bogus"]


def test_importing_regenerate_imports_no_derivation_library():
    code = ("import sys; sys.path.insert(0, sys.argv[1]); from support.regenerate_checkout import load_regenerate_module; "
            "load_regenerate_module(); print(sorted({'sympy', 'casadi', 'jinja2'} & set(sys.modules)))")
    proc = subprocess.run([sys.executable, "-c", code, str(ROOT / "tests")], capture_output=True, text=True)
    assert proc.stdout.strip() == "[]", proc.stderr
    assert callable(load_regenerate_module().main)



@pytest.mark.slow  # 4-7 s: the default tier keeps this file's quicker cases of the same behaviour
def test_a_declaration_that_exits_is_one_line_naming_the_file(checkout):
    """Issue 35, defect 3: `import sys; sys.exit(0)` in a new declaration made --check exit 0 with
    nothing derived. It is exit 2 and one line naming the file and line, with --check and without;
    nothing is written. (Each thing a declaration may not do: test_geometry_declaration.py.)"""
    declaration = checkout / "derive" / "models" / "zz.py"
    before = tree(checkout / "generated")
    declaration.write_text("import sys\nsys.exit(0)\n")
    try:
        for args in (["--check"], []):
            proc = regenerate(checkout, *args)
            assert proc.returncode == 2, proc.stdout + proc.stderr
            assert proc.stderr.splitlines() == [
                "zmpkit regenerate: error: derive/models/zz.py, line 2: GeometryError: SystemExit(0): exits while it "
                "is imported; a declaration file may only declare GEOMETRY; generated/ is unchanged"]
            assert "derived and generated" not in proc.stdout
            assert tree(checkout / "generated") == before
    finally:
        declaration.unlink()


def test_a_declaration_that_exits_while_deriving_is_one_line_naming_the_file(checkout):
    """SystemExit from a declaration's code after it is imported (its derive()) is a failure too."""
    declaration = checkout / "derive" / "models" / "zz.py"
    declaration.write_text("import sys\n\n\nclass Exits:\n    name, coordinates = 'zz', ()\n\n"
                           "    def derive(self):\n        sys.exit(0)\n\n\nGEOMETRY = Exits()\n")
    try:
        proc = regenerate(checkout, "--check", "--model", "zz")
    finally:
        declaration.unlink()
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert proc.stderr.splitlines() == ["zmpkit regenerate: error: derive/models/zz.py:8: SystemExit: 0 (run with "
                                        "--debug for the traceback); generated/ is unchanged"]


def test_a_declaration_that_ends_the_process_with_status_0_is_not_a_success(checkout):
    """`os._exit(0)` in a declaration ends the derivation process with status 0 and no word: the
    parent takes a 0 only with the child's report, so this is exit 2 and one line, not a pass."""
    declaration = checkout / "derive" / "models" / "zz.py"
    declaration.write_text("import os\nos._exit(0)\n")
    try:
        proc = regenerate(checkout, "--check")
    finally:
        declaration.unlink()
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert proc.stderr.splitlines() == [
        "zmpkit regenerate: error: the derivation process exited with status 0 before it finished (os._exit in "
        "the checkout's code?); nothing is known to be derived or checked"]
