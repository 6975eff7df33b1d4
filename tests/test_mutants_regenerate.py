"""zmpkit regenerate's helpers, run in this process (the command runs them in its child process,
which the mutation tool's coverage does not see; test_regenerate*.py prove the same through the
CLI, in minutes): what --check says of each kind of difference and its exit status, the files a
--model run keeps, the one line of each kind of error, the arguments the child gets, the swap and
the cleanup of a killed run. Imported as the package's module, so that mutmut's mutants reach it."""
import errno
import json
import os
from argparse import Namespace
from pathlib import Path

import pytest

from zmpkit.derive.codegen import regenerate as regen


def test_differences_name_every_kind_and_diff_each_changed_text(tmp_path):
    generated = tmp_path / "generated"
    (generated / "sub").mkdir(parents=True)
    (generated / "link").symlink_to("sub")
    current = {"same.c": b"int a;\n", "edited.c": b"int a;\nint b;\nint c;\n", "crlf.h": b"x\r\ny\r\n",
               "cr.h": b"x\ry\r", "stray.c": b"int s;\n", "stray.bin": b"\x89PNG\0", "blob.c": b"\xff\xfe",
               "latin.h": "caf\xe9\n".encode("latin-1")}
    wanted = {"same.c": b"int a;\n", "edited.c": b"int a;\nint B;\nint c;\n", "crlf.h": b"x\ny\n",
              "cr.h": b"x\ny\n", "new.c": b"int n;\n", "blob.c": b"text\n", "latin.h": b"cafe\n"}
    lines = regen.differences(current, ["link", "sub"], wanted, generated)
    assert lines[:2] == ["  generated/link: a symlink (to sub) that zmpkit regenerate does not write",
                         "  generated/sub: a directory that zmpkit regenerate does not write"]
    assert lines[2:] == [
        "  generated/blob.c: binary, where zmpkit regenerate writes text",
        "  generated/cr.h: line endings differ (CR/CRLF where zmpkit regenerate writes LF)",
        "  generated/crlf.h: line endings differ (CR/CRLF where zmpkit regenerate writes LF)",
        "  generated/edited.c: differs",
        "--- a/generated/edited.c", "+++ b/generated/edited.c", "@@ -1,3 +1,3 @@",
        " int a;", "-int b;", "+int B;", " int c;",
        "  generated/latin.h: binary, where zmpkit regenerate writes text",  # not UTF-8
        "  generated/new.c: missing",
        "  generated/stray.bin: a binary file zmpkit regenerate does not write (it would remove it)",
        "  generated/stray.c: a file zmpkit regenerate does not write (it would remove it)"]
    # without the directory (a tree read elsewhere), an entry is named by what it is not
    assert regen.differences({}, ["odd"], {}) == [
        "  generated/odd: not a regular file that zmpkit regenerate does not write"]
    assert regen.differences(wanted, [], wanted, generated) == []


def test_a_long_diff_is_cut_at_diff_lines_and_says_how_much_is_left():
    old = b"".join(b"%d\n" % i for i in range(300))
    new = b"".join(b"%d!\n" % i for i in range(300))
    lines = regen.differences({"a.c": old}, [], {"a.c": new})
    total = 3 + 2 * 300  # ---, +++, @@ and every line removed and added
    assert len(lines) == 1 + regen.DIFF_LINES + 1
    assert lines[1:4] == ["--- a/generated/a.c", "+++ b/generated/a.c", "@@ -1,300 +1,300 @@"]
    assert lines[-1] == f"  ... ({total - regen.DIFF_LINES} more diff lines in generated/a.c)"


def test_report_prints_the_differences_and_exits_1_else_0(tmp_path, capsys):
    out = []
    current = {"a.c": b"a\n", "b.c": b"b\n", "gone.c": b"g\n"}
    wanted = {"a.c": b"a\n", "b.c": b"B\n", "new.c": b"n\n"}
    assert regen.report(tmp_path, current, ["sub"], wanted, 0.0, out.append) == 1
    assert out[0] == "generated/ is out of date; how it differs from what zmpkit regenerate writes:"
    assert out[1:] == regen.differences(current, ["sub"], wanted, tmp_path)
    assert capsys.readouterr().err.splitlines() == [  # sub, b.c, gone.c, new.c: a.c is equal
        "zmpkit regenerate: error: generated/ is out of date (4 entries differ): run zmpkit regenerate"]
    out.clear()
    assert regen.report(tmp_path, wanted, [], wanted, 0.0, out.append) == 0
    assert len(out) == 1 and out[0].startswith("generated/ is up to date (3 files, ")
    assert capsys.readouterr().err == ""


def test_a_model_run_keeps_the_other_files_as_the_manifest_records_them():
    from zmpkit.derive.codegen import generate

    texts = {"a.c": "int a;\n", "b.c": "int b;\n", "c.h": "int c;\n"}
    previous = {"sources": {name: generate.manifest_digest(text) for name, text in texts.items()}}
    current = {name: text.encode() for name, text in texts.items()}
    rendered = {"b.c": "int b2;\n"}
    assert regen._kept(current, previous, rendered, generate) == {"a.c": "int a;\n", "c.h": "int c;\n"}
    edited = {**current, "a.c": b"int a; /* mine */\n"}
    del edited["c.h"]
    with pytest.raises(regen.RegenerateError) as err:
        regen._kept(edited, previous, rendered, generate)
    assert str(err.value) == ("generated/a.c differs from its digest in the manifest, generated/c.h is missing: "
                              "--model keeps the other files as they are; run a full zmpkit regenerate "
                              "(nothing was changed)")
    # the rendered file itself may differ: it is replaced, not kept
    assert regen._kept({**current, "b.c": b"other\n"}, previous, rendered, generate) == \
        {"a.c": "int a;\n", "c.h": "int c;\n"}


def test_the_child_gets_every_option_but_the_root():
    args = regen.parser().parse_args(["--model", "prismatic", "--check", "--root", "/x", "--no-build", "--debug"])
    assert regen._child_argv(args) == ["--model", "prismatic", "--check", "--no-build", "--debug"]
    assert regen._child_argv(regen.parser().parse_args([])) == []
    assert regen._child_argv(Namespace(model=None, check=False, no_build=True, debug=False)) == ["--no-build"]
    # and the child parses them back to the same run
    back = regen.parser().parse_args(regen._child_argv(args))
    assert (back.model, back.check, back.no_build, back.debug, back.root) == ("prismatic", True, True, True, None)


def test_bad_arguments_and_a_wrong_root_are_one_line_and_exit_2(tmp_path, capsys):
    assert regen.main(["--bogus"]) == 2
    assert capsys.readouterr().err.splitlines() == ["zmpkit regenerate: error: unrecognized arguments: --bogus"]
    assert regen.main(["--root", str(tmp_path)]) == 2
    assert capsys.readouterr().err.splitlines() == [
        f"zmpkit regenerate: error: {tmp_path.resolve()} is not the zmpkit repository root (no pyproject.toml "
        "naming zmpkit beside derive/): run from the repository root or pass --root DIR"]
    (tmp_path / "pyproject.toml").write_text('[project]\nname = "zmpkit"\n')
    with pytest.raises(regen.RootError):  # no derive/ beside it
        regen.find_root(tmp_path)
    (tmp_path / "derive").mkdir()
    (tmp_path / "derive" / "__init__.py").write_text("")
    assert regen.find_root(tmp_path / "derive" / "..") == tmp_path.resolve()
    (tmp_path / "pyproject.toml").write_text('[project]\nname = "other"\n')
    with pytest.raises(regen.RootError):
        regen.find_root(tmp_path)


def _raise_in(root, relative, code, names=None):
    """The exception raised by ``code`` run as the file ROOT/relative (a frame in the checkout)."""
    path = root / relative
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(code)
    names = dict(names or {})
    try:
        exec(compile(code, str(path), "exec"), names)
    except Exception as exc:  # noqa: BLE001
        return exc
    return names


def test_every_error_is_one_line_naming_where_it_arose(tmp_path):
    root = tmp_path
    assert regen.describe_error(regen.RegenerateError("as it is"), root) == "as it is"
    missing = ImportError("No module named 'casadi'", name="casadi")
    assert regen.describe_error(missing, root) == (
        "deriving needs the derive extra (No module named 'casadi'): install the checkout with pip install -e '.[dev]'")
    syntax = _raise_in(root, "derive/models/bad.py", "x = (\n")
    assert regen.describe_error(syntax, root).startswith("derive/models/bad.py, line 1: SyntaxError: ")
    # a ValueError (a bad declaration) is its message at its file:line, with no --debug hint
    value = _raise_in(root, "derive/models/hopper.py", "\n\nraise ValueError('leg length must be positive')\n")
    assert regen.describe_error(value, root) == "derive/models/hopper.py:3: leg length must be positive"
    # anything else is named by its type, with the hint; of the checkout's frames, the geometry
    # declaration's (derive/models/) is named rather than the derivation's, where it was raised
    chain = _raise_in(root, "derive/chain.py", "def f():\n    raise KeyError('q9')\n")
    other = _raise_in(root, "derive/models/leg2.py", "x = 1\nf()\n", chain)
    assert regen.describe_error(other, root) == \
        "derive/models/leg2.py:2: KeyError: 'q9' (run with --debug for the traceback)"
    inner = _raise_in(root, "derive/leg.py", "\nf()\n", chain)
    assert regen.describe_error(inner, root) == "derive/chain.py:2: KeyError: 'q9' (run with --debug for the traceback)"
    assert regen.describe_error(TypeError("bad operand"), root) == \
        "TypeError: bad operand (run with --debug for the traceback)"  # raised nowhere in the checkout
    assert regen.describe_error(RuntimeError(), root) == "RuntimeError (run with --debug for the traceback)"
    # a message that names its file already does not get it twice
    named = _raise_in(root, "derive/models/named.py", "raise ValueError('derive/models/named.py: bad')\n")
    assert regen.describe_error(named, root) == "derive/models/named.py: bad"


def test_read_tree_returns_the_regular_files_and_names_the_rest(tmp_path):
    generated = tmp_path / "generated"
    assert regen.read_tree(generated) == ({}, [])  # none yet
    (generated / "sub").mkdir(parents=True)
    (generated / "a.c").write_bytes(b"a")
    (generated / "link.c").symlink_to("a.c")
    (generated / regen.JOURNAL).write_text("[]")
    # a commit journal is never taken for a generated file (a run refuses it, naming it)
    assert regen.read_tree(generated) == ({"a.c": b"a"}, [regen.JOURNAL, "link.c", "sub"])
    assert regen._kind(generated / "link.c") == "a symlink (to a.c)"
    assert regen._kind(generated / "sub") == "a directory"
    os.mkfifo(generated / "fifo")
    assert regen._kind(generated / "fifo") == "a special file"


def test_an_unwritable_or_odd_generated_is_refused_before_anything_is_written(tmp_path):
    root = tmp_path
    (root / "elsewhere").mkdir()
    (root / "generated").symlink_to("elsewhere")
    with pytest.raises(regen.RegenerateError, match=r"generated is a symlink \(to elsewhere\); zmpkit regenerate "
                                                    r"replaces a real directory only"):
        regen.writable_or_raise(root, root / "generated", build=False)
    (root / "generated").unlink()
    (root / "generated").write_text("")
    with pytest.raises(regen.RegenerateError, match="generated is not a directory"):
        regen.writable_or_raise(root, root / "generated", build=False)
    (root / "generated").unlink()
    (root / "generated").mkdir()
    (root / "runtime").mkdir()
    regen.writable_or_raise(root, root / "generated", build=True)  # all writable: passes
    (root / "runtime").chmod(0o555)
    try:
        with pytest.raises(regen.RegenerateError, match=r"runtime/ .* is read-only \(mode 0555\): zmpkit regenerate "
                                                        r"writes there"):
            regen.writable_or_raise(root, root / "generated", build=True)
        regen.writable_or_raise(root, root / "generated", build=False)  # not built: not checked
    finally:
        (root / "runtime").chmod(0o755)


@pytest.mark.parametrize("exchange", [True, False], ids=["exchange", "journal"])
def test_swap_in_replaces_the_tree_keeping_modes_and_leaves_nothing(tmp_path, monkeypatch, exchange):
    generated = tmp_path / "generated"
    generated.mkdir()
    for name, data in {"a.c": b"old a", "b.h": b"old b", "manifest.json": b"{}"}.items():
        (generated / name).write_bytes(data)
    (generated / "a.c").chmod(0o600)
    generated.chmod(0o750)
    if not exchange:
        def cannot(a, b):
            raise OSError(errno.EINVAL, "no RENAME_EXCHANGE here")
        monkeypatch.setattr(regen, "_exchange", cannot)
    regen.swap_in(generated, {"a.c": b"new a", "c.c": b"new c", "manifest.json": b"{\"new\": 1}"})
    assert {p.name: p.read_bytes() for p in generated.iterdir()} == {
        "a.c": b"new a", "c.c": b"new c", "manifest.json": b"{\"new\": 1}"}
    assert (generated / "a.c").stat().st_mode & 0o777 == 0o600 and generated.stat().st_mode & 0o777 == 0o750
    assert [p.name for p in tmp_path.iterdir()] == ["generated"]
    # a tree that is not there yet is made
    regen.swap_in(tmp_path / "fresh", {"x.c": b"x"})
    assert (tmp_path / "fresh" / "x.c").read_bytes() == b"x"


def test_recover_rolls_a_journaled_commit_forward_and_removes_other_leftovers(tmp_path):
    generated = tmp_path / "generated"
    generated.mkdir()
    for name in ("a.c", "old.c", "manifest.json"):
        (generated / name).write_bytes(b"old")
    journaled = tmp_path / (regen.STAGING + "1")
    journaled.mkdir()
    (journaled / "a.c").write_bytes(b"new a")
    (journaled / regen.MANIFEST).write_bytes(b"new manifest")
    (journaled / regen.JOURNAL).write_text(json.dumps(["old.c"]))
    abandoned = tmp_path / (regen.STAGING + "2")
    abandoned.mkdir()
    (abandoned / "a.c").write_bytes(b"never swapped in")
    regen.recover(tmp_path)
    assert {p.name: p.read_bytes() for p in generated.iterdir()} == {"a.c": b"new a", "manifest.json": b"new manifest"}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["generated"]


def test_a_runtime_imported_from_elsewhere_is_noted():
    import importlib.util

    here = Path(importlib.util.find_spec("zmpkit.runtime").origin).resolve().parent
    assert regen._runtime_elsewhere(here.parent) is None
    note = regen._runtime_elsewhere(Path("/nonexistent/checkout"))
    assert note == (f"  note: this Python imports zmpkit.runtime from {here}, not /nonexistent/checkout/runtime: "
                    "it does not see this build; to use it, install the checkout editable: pip install -e '.[dev]'")
