"""zmpkit regenerate's helpers, run in this process (the command runs them in its child process,
which the mutation tool's coverage does not see; test_regenerate*.py prove the same through the
CLI, in minutes): what --check says of each kind of difference and its exit status, the files a
--model run keeps, the one line of each kind of error, the arguments the child gets, the swap and
the cleanup of a killed run. Imported as the package's module, so that mutmut's mutants reach it."""
import contextlib
import errno
import io
import json
import os
import re
import sys
from pathlib import Path

import pytest

from zmpkit.derive.codegen import generate as INSTALLED_GENERATE, regenerate as regen

from support.paths import GENERATED



def test_differences_name_every_kind_and_diff_each_changed_text(tmp_path):
    """--check names each differing entry by its kind (symlink, directory, binary, line endings, missing, stray) and
    diffs a changed text as it is."""
    generated = tmp_path / "generated"
    (generated / "sub").mkdir(parents=True)
    (generated / "link").symlink_to("sub")
    current = {"same.c": b"int a;\n", "edited.c": b"int a;\nint b;\nint c;\n", "crlf.h": b"x\r\ny\r\n",
               "cr.h": b"x\ry\r", "stray.c": b"int s;\n", "stray.bin": b"PNG\0\0", "blob.c": b"\xff\xfe",
               "latin.h": "caf\xe9\n".encode("latin-1")}
    wanted = {"same.c": b"int a;\n", "edited.c": b"int a;\nint B;  \nint c;\n", "crlf.h": b"x\ny\n",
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
        " int a;", "-int b;", "+int B;  ", " int c;",  # the diff's lines as they are (trailing blanks kept)
        "  generated/latin.h: binary, where zmpkit regenerate writes text",  # not UTF-8
        "  generated/new.c: missing",
        "  generated/stray.bin: a binary file zmpkit regenerate does not write (it would remove it)",
        "  generated/stray.c: a file zmpkit regenerate does not write (it would remove it)"]
    # without the directory (a tree read elsewhere), an entry is named by what it is not
    assert regen.differences({}, ["odd"], {}) == [
        "  generated/odd: not a regular file that zmpkit regenerate does not write"]
    assert regen.differences(wanted, [], wanted, generated) == []


def test_a_long_diff_is_cut_at_diff_lines_and_says_how_much_is_left():
    """A diff longer than DIFF_LINES is cut there and says how many lines are left, while one of exactly DIFF_LINES is
    shown whole."""
    old = b"".join(b"%d\n" % i for i in range(300))
    new = b"".join(b"%d!\n" % i for i in range(300))
    lines = regen.differences({"a.c": old}, [], {"a.c": new})
    total = 3 + 2 * 300  # ---, +++, @@ and every line removed and added
    assert len(lines) == 1 + regen.DIFF_LINES + 1
    assert lines[1:4] == ["--- a/generated/a.c", "+++ b/generated/a.c", "@@ -1,300 +1,300 @@"]
    assert lines[-1] == f"  ... ({total - regen.DIFF_LINES} more diff lines in generated/a.c)"
    # a diff of exactly DIFF_LINES lines is shown whole: ---, +++, @@, a context line, k changed lines
    k = (regen.DIFF_LINES - 4) // 2
    assert 4 + 2 * k == regen.DIFF_LINES
    old = b"X\n" + b"".join(b"%dX\n" % i for i in range(k))
    new = b"X\n" + b"".join(b"%dY\n" % i for i in range(k))
    lines = regen.differences({"a.c": old}, [], {"a.c": new})
    assert len(lines) == 1 + regen.DIFF_LINES and lines[4] == " X" and lines[5] == "-0X" and lines[-1] == f"+{k - 1}Y"


def test_report_prints_the_differences_and_exits_1_else_0(tmp_path, capsys):
    """The report prints every difference and exits 1 with one error line counting them, else says up to date with the
    file count and the elapsed time and exits 0."""
    import re
    import time

    out = []
    same = {f"{c}.c": c.encode() for c in "acdef"}
    current = {**same, "b.c": b"b\n", "gone.c": b"g\n"}
    wanted = {**same, "b.c": b"B\n", "new.c": b"n\n", "new2.c": b"n\n"}
    assert regen.report(tmp_path, current, ["sub"], wanted, time.perf_counter(), out.append) == 1
    assert out[0] == "generated/ is out of date; how it differs from what zmpkit regenerate writes:"
    assert out[1:] == regen.differences(current, ["sub"], wanted, tmp_path)
    assert capsys.readouterr().err.splitlines() == [  # sub, b.c, gone.c, new.c, new2.c; not the 5 equal
        "zmpkit regenerate: error: generated/ is out of date (5 entries differ): run zmpkit regenerate"]
    out.clear()
    assert regen.report(tmp_path, wanted, [], wanted, time.perf_counter(), out.append) == 0
    assert len(out) == 1 and re.fullmatch(r"generated/ is up to date \(8 files, (\d+\.\d\d) s\)", out[0])
    assert float(out[0].split(", ")[1][:-3]) < 5  # the time since start, not a clock reading
    assert capsys.readouterr().err == ""


def test_a_model_run_keeps_the_other_files_as_the_manifest_records_them():
    """A --model run keeps the other models' files only if they match their manifest digests, and refuses, naming each
    edited or missing one, otherwise."""
    from zmpkit.derive.codegen import generate

    texts = {"a.c": "int a;\n", "b.c": "int b;\n", "c.h": "int c;\n"}
    previous = {"sources": {name: generate.manifest_digest(text) for name, text in texts.items()}}
    current = {name: text.encode() for name, text in texts.items()}
    rendered = {"b.c": "int b2;\n"}
    assert regen.kept_files(current, previous, rendered, generate) == {"a.c": "int a;\n", "c.h": "int c;\n"}
    edited = {**current, "a.c": b"int a; /* mine */\n"}
    del edited["c.h"]
    with pytest.raises(regen.RegenerateError) as err:
        regen.kept_files(edited, previous, rendered, generate)
    assert str(err.value) == ("generated/a.c differs from its digest in the manifest, generated/c.h is missing: "
                              "--model keeps the other files as they are; run a full zmpkit regenerate "
                              "(nothing was changed)")
    for only in ({**current, "a.c": b"int a; /* mine */\n"}, {n: d for n, d in current.items() if n != "c.h"},
                 {**current, "c.h": b"int c;\xff\n"}):  # one edit alone is refused; not UTF-8: an edit
        with pytest.raises(regen.RegenerateError, match=r"^generated/(a\.c|c\.h) (differs from its digest|is missing)"):
            regen.kept_files(only, previous, rendered, generate)
    # the rendered file itself may differ: it is replaced, not kept
    assert regen.kept_files({**current, "b.c": b"other\n"}, previous, rendered, generate) == \
        {"a.c": "int a;\n", "c.h": "int c;\n"}


def test_the_child_gets_every_option_but_the_root(tmp_path, monkeypatch):
    """The child interpreter is handed every option given except --root, and parses them back to the same run."""
    (tmp_path / "pyproject.toml").write_text('[project]\nname = "zmpkit"\n')
    (tmp_path / "derive").mkdir()
    (tmp_path / "derive" / "__init__.py").write_text("")
    handed = []
    monkeypatch.setattr(regen, "spawn", lambda root, argv: handed.append(argv) or 0)
    root = ["--root", str(tmp_path)]
    for argv in (["--model", "prismatic", "--check", *root, "--no-build", "--debug"], root, [*root, "--no-build"]):
        assert regen.main(argv) == 0
    assert handed == [["--model", "prismatic", "--check", "--no-build", "--debug"], [], ["--no-build"]]
    # and the child parses them back to the same run
    back = regen.parser().parse_args(handed[0])
    assert (back.model, back.check, back.no_build, back.debug, back.root) == ("prismatic", True, True, True, None)


def test_the_command_hands_the_child_its_root_and_options(tmp_path, monkeypatch, capsys):
    """The command resolves the root, hands the child its options, returns the child's status, and reads sys.argv when
    given no arguments."""
    (tmp_path / "pyproject.toml").write_text('[project]\nname = "zmpkit"\n')
    (tmp_path / "derive").mkdir()
    (tmp_path / "derive" / "__init__.py").write_text("")
    calls = []
    monkeypatch.setattr(regen, "spawn", lambda root, argv: calls.append((root, argv)) or 7)
    assert regen.main(["--root", str(tmp_path), "--model", "prismatic", "--check"]) == 7  # the child's status
    assert calls == [(tmp_path.resolve(), ["--model", "prismatic", "--check"])]
    # with no arguments given, the command line's (sys.argv[1:])
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(sys, "argv", ["zmpkit-regenerate", "--no-build", "--bogus"])
    assert regen.main() == 2 and len(calls) == 1
    assert capsys.readouterr().err.splitlines() == ["zmpkit regenerate: error: unrecognized arguments: --bogus"]
    monkeypatch.setattr(sys, "argv", ["zmpkit-regenerate", "--no-build"])
    assert regen.main() == 7 and calls[-1] == (tmp_path.resolve(), ["--no-build"])


def test_help_says_what_each_option_does():
    """Each option's --help text is the one documented, not blank or swapped with another's."""
    helps = {a.option_strings[0]: a.help for a in regen.parser()._actions}
    assert helps == {
        "-h": "show this help message and exit",
        "--model": "rederive only this model (the others keep their manifest entries)",
        "--check": f"write nothing; exit 1 describing every difference (unified diffs capped at {regen.DIFF_LINES} "
                   "lines per file)",
        "--root": "the checkout to rederive and regenerate (default: the current directory)",
        "--no-build": "do not rebuild the compiled runtime",
        "--debug": "print the traceback of an error"}


def test_help_names_the_command_and_every_option():
    """--help shows the usage of zmpkit regenerate with every option and only the first paragraph of the module
    docstring."""
    text = " ".join(regen.parser().format_help().split())  # as wrapped for any terminal width
    assert text.startswith("usage: zmpkit regenerate [-h] [--model MODEL] [--check] [--root ROOT] [--no-build] "
                           "[--debug] ")
    paragraphs = [" ".join(p.split()) for p in regen.__doc__.split("\n\n")]
    assert paragraphs[0] in text and paragraphs[1] not in text  # the module doc's first paragraph, alone
    helps = {a.option_strings[0]: a.help for a in regen.parser()._actions}
    assert sorted(helps) == ["--check", "--debug", "--model", "--no-build", "--root", "-h"]
    assert all(h and len(h) > 20 for h in helps.values()), helps
    assert f"capped at {regen.DIFF_LINES} lines per file" in helps["--check"]


def test_bad_arguments_and_a_wrong_root_are_one_line_and_exit_2(tmp_path, capsys):
    """An unknown argument or a directory that is not the zmpkit checkout is one error line and exit 2, and find_root
    accepts only pyproject.toml naming zmpkit beside derive/."""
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
    """Every kind of error becomes one line naming the checkout file and line where it arose (the declaration's frame
    first), with the --debug hint only for unexpected types."""
    root = tmp_path
    assert regen.describe_error(regen.RegenerateError("as it is"), root) == "as it is"
    missing = ImportError("No module named 'casadi'", name="casadi")
    assert regen.describe_error(missing, root) == (
        "deriving needs the derive extra (No module named 'casadi'): install the checkout with pip install -e '.[dev]'")
    syntax = _raise_in(root, "derive/models/bad.py", "x = (\n")
    assert regen.describe_error(syntax, root) == "derive/models/bad.py, line 1: SyntaxError: '(' was never closed"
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
    # the derivation's own frames (derive/codegen/regenerate.py, in the checkout too) are never named
    regen_file = _raise_in(root, "derive/codegen/regenerate.py", "def g():\n    raise KeyError('q1')\n")
    caller = _raise_in(root, "derive/chain.py", "def f():\n    g()\n", regen_file)
    through = _raise_in(root, "derive/spec.py", "\nf()\n", caller)
    assert regen.describe_error(through, root) == \
        "derive/chain.py:2: KeyError: 'q1' (run with --debug for the traceback)"
    # an error raised with a file but no line (an OSError) is not taken for a syntax error
    oserror = _raise_in(root, "derive/models/io.py", "open('/nonexistent/table.csv')\n")
    assert regen.describe_error(oserror, root) == (
        "derive/models/io.py:1: FileNotFoundError: [Errno 2] No such file or directory: '/nonexistent/table.csv' "
        "(run with --debug for the traceback)")
    assert regen.describe_error(TypeError("unknown axis X"), root).startswith("TypeError: unknown axis X (run")
    # a syntax error outside the checkout is named by its full path
    outside = tmp_path.parent / f"{tmp_path.name}-elsewhere.py"
    try:
        compile("x = (\n", str(outside), "exec")
    except SyntaxError as exc:
        assert regen.describe_error(exc, root) == f"{outside}, line 1: SyntaxError: '(' was never closed"
    # a template's syntax error (jinja2: .message, no .msg) is one line, its location in front
    from jinja2 import TemplateSyntaxError

    template = TemplateSyntaxError("unexpected end of template", 3, name="x.c.j2",
                                   filename=str(root / "derive/codegen/templates/x.c.j2"))
    assert regen.describe_error(template, root) == \
        "derive/codegen/templates/x.c.j2, line 3: TemplateSyntaxError: unexpected end of template"
    # an error with a file and a line but neither .msg nor .message is its own text
    located = RuntimeError("no such symbol")
    located.filename, located.lineno = str(root / "derive/models/odd.py"), 4
    assert regen.describe_error(located, root) == "derive/models/odd.py, line 4: RuntimeError: no such symbol"
    # every derivation library's missing import says how to install it, and only theirs
    for name in ("sympy.polys", "casadi", "jinja2"):
        assert regen.describe_error(ImportError("no", name=name), root).startswith(
            "deriving needs the derive extra (no): install the checkout with ")
    assert regen.describe_error(ImportError("no", name="numpy"), root) == \
        "ImportError: no (run with --debug for the traceback)"
    # a message that names its file already does not get it twice
    named = _raise_in(root, "derive/models/named.py", "raise ValueError('derive/models/named.py: bad')\n")
    assert regen.describe_error(named, root) == "derive/models/named.py: bad"


def test_read_tree_returns_the_regular_files_and_names_the_rest(tmp_path):
    """read_tree returns the regular files' bytes and names everything else (journal, symlink, directory, fifo) by what
    it is."""
    generated = tmp_path / "generated"
    assert regen.read_tree(generated) == ({}, [])  # none yet
    (generated / "sub").mkdir(parents=True)
    (generated / "a.c").write_bytes(b"a")
    (generated / "link.c").symlink_to("a.c")
    (generated / regen.JOURNAL).write_text("[]")
    # a commit journal is never taken for a generated file (a run refuses it, naming it)
    assert regen.read_tree(generated) == ({"a.c": b"a"}, [regen.JOURNAL, "link.c", "sub"])
    os.mkfifo(generated / "fifo")
    _, others = regen.read_tree(generated)
    assert regen.differences({}, others, {}, generated) == [  # each named by what it is
        f"  generated/{name}: {kind} that zmpkit regenerate does not write"
        for name, kind in [(regen.JOURNAL, "a special file"), ("fifo", "a special file"),
                           ("link.c", "a symlink (to a.c)"), ("sub", "a directory")]]


def test_an_unwritable_or_odd_generated_is_refused_before_anything_is_written(tmp_path):
    """A generated/ that is a symlink, a file, or read-only (or a read-only runtime/ or checkout when building) is
    refused with its mode before anything is written."""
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
    for path, what in ((root / "runtime", "runtime/"), (root / "generated", "generated/"), (root, "the checkout")):
        path.chmod(0o555)
        try:
            with pytest.raises(regen.RegenerateError) as err:
                regen.writable_or_raise(root, root / "generated", build=True)
            assert str(err.value) == (f"{what} {path} is read-only (mode 0555): zmpkit regenerate writes there; "
                                      "make it writable (nothing was changed)")
            if what == "runtime/":
                regen.writable_or_raise(root, root / "generated", build=False)  # not built: not checked
        finally:
            path.chmod(0o755)


def test_a_read_only_filesystem_is_named(tmp_path, monkeypatch):
    """A read-only filesystem is named as such, and a writable one is not."""
    class ReadOnly:
        f_flag = os.ST_RDONLY
    (tmp_path / "generated").mkdir()
    monkeypatch.setattr(os, "statvfs", lambda path: ReadOnly)
    with pytest.raises(regen.RegenerateError) as err:
        regen.writable_or_raise(tmp_path, tmp_path / "generated", build=False)
    assert str(err.value) == (f"the checkout {tmp_path} is on a read-only filesystem: zmpkit regenerate writes there; "
                              "make it writable (nothing was changed)")
    monkeypatch.undo()
    regen.writable_or_raise(tmp_path, tmp_path / "generated", build=False)  # writable: passes


@pytest.mark.parametrize("exchange", [True, False], ids=["exchange", "journal"])
def test_swap_in_replaces_the_tree_keeping_modes_and_leaves_nothing(tmp_path, monkeypatch, exchange):
    """swap_in replaces the whole tree by exchange or by journal, keeping the old files' and directory's modes, giving
    new files the umask's, and leaving no staging behind."""
    generated = tmp_path / "generated"
    generated.mkdir()
    for name, data in {"a.c": b"old a", "b.h": b"old b", "manifest.json": b"{}"}.items():
        (generated / name).write_bytes(data)
    (generated / "a.c").chmod(0o600)
    generated.chmod(0o750)
    if not exchange:
        def cannot(a, b):
            raise OSError(errno.EINVAL, "no RENAME_EXCHANGE here")
        monkeypatch.setattr(regen, "exchange", cannot)
    else:  # the exchange is called with a staging directory beside generated/ (where recover looks)
        real, seen = regen.exchange, []
        monkeypatch.setattr(regen, "exchange", lambda a, b: seen.append((Path(a), Path(b))) or real(a, b))
    umask = os.umask(0o027)
    try:
        regen.swap_in(generated, {"a.c": b"new a", "c.c": b"new c", "manifest.json": b"{\"new\": 1}"})
    finally:
        os.umask(umask)
    assert {p.name: p.read_bytes() for p in generated.iterdir()} == {
        "a.c": b"new a", "c.c": b"new c", "manifest.json": b"{\"new\": 1}"}
    assert (generated / "a.c").stat().st_mode & 0o777 == 0o600 and generated.stat().st_mode & 0o777 == 0o750
    assert (generated / "c.c").stat().st_mode & 0o777 == 0o640  # a new file: as open(2) makes it under umask 027
    assert [p.name for p in tmp_path.iterdir()] == ["generated"]
    if exchange:
        assert len(seen) == 1 and seen[0][1] == generated and seen[0][0].parent == tmp_path
        assert seen[0][0].name.startswith(regen.STAGING)
    # a tree that is not there yet is made, as mkdir(2) would make it
    regen.swap_in(tmp_path / "fresh", {"x.c": b"x"})
    assert (tmp_path / "fresh" / "x.c").read_bytes() == b"x"
    assert (tmp_path / "fresh").stat().st_mode & 0o7777 == 0o777 & ~umask


def test_a_journaled_commit_interrupted_is_finished_before_swap_in_returns(tmp_path, monkeypatch):
    """A journaled commit interrupted after its first file is rolled forward before swap_in returns, with the manifest
    committed last."""
    generated = tmp_path / "generated"
    generated.mkdir()
    for name in ("a.c", "b.c", "manifest.json"):
        (generated / name).write_bytes(b"old")
    monkeypatch.setattr(regen, "exchange", lambda a, b: (_ for _ in ()).throw(OSError(errno.EXDEV, "cross-device")))
    real, calls = os.replace, []

    def replace(a, b):
        calls.append(Path(b).name)
        if len(calls) == 2:  # Ctrl-C after the first file is committed
            raise KeyboardInterrupt
        return real(a, b)
    monkeypatch.setattr(os, "replace", replace)
    new = {"a.c": b"new a", "z.c": b"new z", "manifest.json": b"new manifest"}
    with pytest.raises(KeyboardInterrupt):
        regen.swap_in(generated, new)
    assert {p.name: p.read_bytes() for p in generated.iterdir()} == new  # rolled forward, b.c removed
    assert [p.name for p in tmp_path.iterdir()] == ["generated"]
    assert calls[-1] == "manifest.json"  # committed last: until then the tree disagrees with its manifest


def test_the_exchange_swaps_two_directories_in_one_step(tmp_path, monkeypatch):
    """The exchange swaps two directories' contents in one step, accepts relative paths, and reports a missing one as
    ENOENT with its name."""
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    (tmp_path / "a" / "in_a").write_text("")
    (tmp_path / "b" / "in_b").write_text("")
    regen.exchange(tmp_path / "a", tmp_path / "b")
    assert [p.name for p in (tmp_path / "a").iterdir()] == ["in_b"]
    assert [p.name for p in (tmp_path / "b").iterdir()] == ["in_a"]
    monkeypatch.chdir(tmp_path)  # relative names: from the current directory (AT_FDCWD)
    regen.exchange("a", Path("b"))
    assert [p.name for p in (tmp_path / "a").iterdir()] == ["in_a"]
    with pytest.raises(OSError) as err:
        regen.exchange(tmp_path / "a", tmp_path / "missing")
    assert (err.value.errno, err.value.strerror, err.value.filename) == (
        errno.ENOENT, os.strerror(errno.ENOENT), str(tmp_path / "missing"))


def test_recover_rolls_a_journaled_commit_forward_and_removes_other_leftovers(tmp_path, monkeypatch):
    """recover rolls a journaled staging directory forward (manifest last), removes abandoned staging directories, and
    leaves staging-named files and symlinks alone."""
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
    (journaled / "z.c").write_bytes(b"new z")
    (tmp_path / (regen.STAGING + "file")).write_text("mine")  # not a directory, and a symlink: left alone
    (tmp_path / "keep").mkdir()
    (tmp_path / (regen.STAGING + "link")).symlink_to("keep")
    (tmp_path / "keep" / "x").write_text("")
    journal = json.loads((journaled / regen.JOURNAL).read_text())
    (journaled / regen.JOURNAL).write_text(json.dumps(journal + ["gone.c"]))  # removed already (a rerun)
    order, real = [], os.replace
    monkeypatch.setattr(os, "replace", lambda a, b: order.append(Path(b).name) or real(a, b))
    regen.recover(tmp_path)
    assert order == ["a.c", "z.c", "manifest.json"]  # the manifest last, whatever the names
    assert {p.name: p.read_bytes() for p in generated.iterdir()} == {
        "a.c": b"new a", "z.c": b"new z", "manifest.json": b"new manifest"}
    assert sorted(p.name for p in tmp_path.iterdir()) == [regen.STAGING + "file", regen.STAGING + "link",
                                                          "generated", "keep"]
    assert (tmp_path / "keep" / "x").exists()


def test_a_runtime_imported_from_elsewhere_is_noted(monkeypatch):
    """A run notes when this Python imports zmpkit.runtime from somewhere other than the checkout (or from nowhere),
    and says nothing when it is the checkout's."""
    import importlib.util

    here = Path(importlib.util.find_spec("zmpkit.runtime").origin).resolve().parent
    assert regen.runtime_elsewhere_note(here.parent) is None
    note = regen.runtime_elsewhere_note(Path("/nonexistent/checkout"))
    assert note == (f"  note: this Python imports zmpkit.runtime from {here}, not /nonexistent/checkout/runtime: "
                    "it does not see this build; to use it, install the checkout editable: pip install -e '.[dev]'")
    for found in (None, ImportError("no zmpkit")):
        def find_spec(name, found=found):
            if isinstance(found, Exception):
                raise found
            return found
        monkeypatch.setattr(importlib.util, "find_spec", find_spec)
        assert regen.runtime_elsewhere_note(Path("/c")).startswith(
            "  note: this Python imports zmpkit.runtime from nowhere, not /c/runtime: ")


@pytest.mark.parametrize("where", ["not Linux", "no renameat2"])
def test_where_there_is_no_exchange_the_swap_commits_by_journal(tmp_path, monkeypatch, where):
    """Off Linux, or with a C library without renameat2, exchange fails with ENOSYS, one of the
    errors swap_in takes for "cannot exchange here" (not a failure): the journal commits the tree."""
    import ctypes

    if where == "not Linux":
        monkeypatch.setattr(sys, "platform", "darwin")
    else:
        monkeypatch.setattr(ctypes, "CDLL", lambda *args, **kwargs: object())
    with pytest.raises(OSError) as err:
        regen.exchange(tmp_path, tmp_path)
    assert err.value.errno == errno.ENOSYS
    generated = tmp_path / "generated"
    generated.mkdir()
    (generated / "old.c").write_bytes(b"old")
    regen.swap_in(generated, {"new.c": b"new", "manifest.json": b"{}"})
    assert {p.name: p.read_bytes() for p in generated.iterdir()} == {"new.c": b"new", "manifest.json": b"{}"}
    assert [p.name for p in tmp_path.iterdir()] == ["generated"]


# --- The derivation process's own work, in this process: `run` (what `zmpkit regenerate` does in
# its child) on a checkout whose derive/ is the package imported here and whose generated/ is a copy
# of the real one; --model point_mass keeps it to a second or two.


@pytest.fixture
def checkout(tmp_path):
    import shutil

    import zmpkit.derive
    (tmp_path / "derive").symlink_to(Path(zmpkit.derive.__file__).resolve().parent)
    shutil.copytree(GENERATED, tmp_path / "generated")
    return tmp_path


def _tree(path):
    return {p.name: p.read_bytes() for p in sorted(path.iterdir())}


def test_run_checks_a_model_against_generated_and_finds_it_up_to_date(checkout):
    """A --check run of one model on a fresh checkout prints the checkout, the model's line and that generated/ is up
    to date, nothing more."""
    lines = []
    assert regen.run(checkout, "point_mass", check=True, out=lines.append) == 0
    assert lines[0] == f"zmpkit regenerate: {checkout}"
    assert lines[1].startswith("  point_mass   ") and " functions derived and generated " in lines[1]
    n = len(_tree(checkout / "generated"))
    assert lines[2].startswith(f"generated/ is up to date ({n} files, ") and len(lines) == 3


def test_run_rewrites_a_model_byte_for_byte_and_says_what_it_wrote(checkout):
    """A model run refuses an edited file of another model without changing anything, and rewrites its own byte for
    byte, saying what it wrote and how long it took."""
    before = _tree(checkout / "generated")
    (checkout / "generated" / "point_mass.c").write_text("/* edited */\n")
    (checkout / "generated" / "manifest.json").write_bytes(before["manifest.json"])
    lines = []
    with pytest.raises(regen.RegenerateError, match=r"generated/point_mass.c differs from its digest in the manifest"):
        regen.run(checkout, "prismatic", check=False, build=False, out=lines.append)
    assert _tree(checkout / "generated")["point_mass.c"] == b"/* edited */\n"  # nothing was changed
    lines.clear()
    assert regen.run(checkout, "point_mass", check=False, build=False, out=lines.append) == 0
    assert _tree(checkout / "generated") == before
    assert lines[-2].startswith(f"  wrote generated/ ({len(before)} files, 1 changed)  ")
    assert lines[-1].startswith("done in ") and lines[-1].endswith(" s")
    assert not any(p.name.startswith(".") and p.name != ".regenerate.lock" for p in checkout.iterdir())


def test_the_child_runs_its_arguments_and_makes_any_failure_one_line(checkout, capsys):
    """The child runs the arguments it is given and turns a failure (an unknown model) into one error line saying
    generated/ is unchanged."""
    assert regen.child(checkout, ["--check", "--model", "point_mass"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0] == f"zmpkit regenerate: {checkout}" and out[-1].startswith("generated/ is up to date (")
    assert regen.child(checkout, ["--check", "--model", "no_such_model"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("zmpkit regenerate: error: ") and "no_such_model" in err[0]
    assert err[0].endswith("; generated/ is unchanged")


class _Flushes(io.StringIO):
    """stdout counting its flushes (the child's lines must reach the parent as they are printed)."""
    flushes = 0

    def flush(self):
        self.flushes += 1
        super().flush()


def test_the_child_hands_run_its_options_and_prints_each_line_as_it_comes(tmp_path, monkeypatch):
    """The child passes model, check and build through to run and flushes each output line as it comes."""
    calls = []

    def fake_run(root, model, check, build, out):
        calls.append((root, model, check, build))
        out("a line")
        return 5
    monkeypatch.setattr(regen, "run", fake_run)
    stdout = _Flushes()
    monkeypatch.setattr(sys, "stdout", stdout)
    assert regen.child(str(tmp_path), ["--model", "prismatic", "--check"]) == 5
    assert regen.child(str(tmp_path), ["--no-build"]) == 5
    assert calls == [(tmp_path, "prismatic", True, True), (tmp_path, None, False, False)]
    assert stdout.getvalue() == "a line\na line\n" and stdout.flushes >= 2


def test_the_child_says_an_interrupt_in_one_line_and_shows_a_traceback_only_with_debug(tmp_path, monkeypatch, capsys):
    """An interrupt is one line and exit 130, and an error is one line and exit 2, with its traceback shown only under
    --debug."""
    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt
    monkeypatch.setattr(regen, "run", interrupted)
    assert regen.child(tmp_path, []) == 130
    assert capsys.readouterr().err == "zmpkit regenerate: interrupted; generated/ holds the old or the new tree\n"

    def failing(*args, **kwargs):  # raised as if in the checkout's declaration file, named relative to it
        exc = RuntimeError("no such symbol")
        exc.filename, exc.lineno = str(tmp_path / "derive/models/odd.py"), 4
        raise exc
    monkeypatch.setattr(regen, "run", failing)
    line = "zmpkit regenerate: error: derive/models/odd.py, line 4: RuntimeError: no such symbol\n"
    assert regen.child(tmp_path, []) == 2
    assert capsys.readouterr().err == line
    assert regen.child(tmp_path, ["--debug"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("Traceback (most recent call last):\n") and err.endswith("RuntimeError: no such symbol\n" + line)


def test_spawn_derives_in_a_fresh_interpreter_on_the_checkouts_code(checkout, capfd):
    """spawn runs the derivation in a fresh interpreter on the checkout's code and passes its output through."""
    assert regen.spawn(checkout, ["--check", "--model", "point_mass"]) == 0
    out = capfd.readouterr().out.splitlines()
    assert out[0] == f"zmpkit regenerate: {checkout}" and out[-1].startswith("generated/ is up to date (")


def test_rebuild_runs_setup_py_in_place_and_names_a_failed_builds_first_error(tmp_path):
    """rebuild runs ROOT's setup.py build_ext --inplace there; a failure is one line naming the build's
    first error and the log, which holds the command and all it printed."""
    (tmp_path / "setup.py").write_text("import sys, pathlib; pathlib.Path('argv').write_text(' '.join(sys.argv[1:]))\n")
    regen.rebuild(tmp_path)
    assert (tmp_path / "argv").read_text() == "-q build_ext --inplace"
    (tmp_path / "setup.py").write_text("import sys\nprint('compiling')\nprint('a.c:1: warning: w', file=sys.stderr)\n"
                                       "print('a.c:2: Error: no such type', file=sys.stderr)\nsys.exit(1)\n")
    log = tmp_path / "build" / "regenerate-build.log"
    with pytest.raises(regen.RegenerateError) as raised:
        regen.rebuild(tmp_path)
    assert str(raised.value) == (f"building the runtime failed (a.c:2: Error: no such type); generated/ is written "
                                 f"but the compiled runtime is stale; the build's output is in {log}")
    assert log.read_text() == (f"$ {sys.executable} setup.py -q build_ext --inplace\ncompiling\n\n"
                               "a.c:1: warning: w\na.c:2: Error: no such type\n")
    (tmp_path / "setup.py").write_text("import sys\nprint('  last words  ')\nsys.exit(3)\n")
    with pytest.raises(regen.RegenerateError, match=r"^building the runtime failed \(last words\); "):
        regen.rebuild(tmp_path)
    (tmp_path / "setup.py").write_text("import sys\nsys.exit(3)\n")
    with pytest.raises(regen.RegenerateError, match=r"^building the runtime failed \(no output\); "):
        regen.rebuild(tmp_path)


class _Generate:
    """A stand-in for the checkout's generate module (no derivation): records what run hands render."""

    def __init__(self, files):
        from zmpkit.derive.codegen import generate

        self.files, self.calls, self.manifest_digest = files, [], generate.manifest_digest

    def render(self, names, previous, progress):
        self.calls.append((names, previous))
        progress("  stub         1 functions derived and generated   0.00 s")
        return dict(self.files)

    def seal_manifest(self, files):
        return files


def _stub_checkout(root, files, monkeypatch):
    """ROOT/generated holding ``files`` and a manifest recording them; run's helpers recorded."""
    from zmpkit.derive.codegen import generate

    manifest = json.dumps({"sources": {n: generate.manifest_digest(t) for n, t in files.items()}, "models": {}})
    (root / "generated").mkdir()
    for name, text in {**files, "manifest.json": manifest}.items():
        (root / "generated" / name).write_text(text)
    stub = _Generate({**files, "manifest.json": manifest})
    calls = {"lock": [], "recover": [], "writable": []}
    monkeypatch.setattr(regen, "load_generate", lambda r: stub)

    @contextlib.contextmanager
    def lock(r, exclusive=True, out=print):
        calls["lock"].append((r, exclusive, out))
        yield
    monkeypatch.setattr(regen, "lock", lock)
    monkeypatch.setattr(regen, "recover", lambda r: calls["recover"].append(r))
    monkeypatch.setattr(regen, "writable_or_raise", lambda *args: calls["writable"].append(args))
    return stub, calls, json.loads(manifest)


def test_run_hands_render_the_manifest_for_a_model_run_only_and_locks_shared_to_check(tmp_path, monkeypatch):
    """A full run rederives every model, so it hands render no manifest (whose entry of a model no
    longer declared would be kept); a --model run the current one. --check takes the lock shared and
    neither checks that it may write nor recovers a killed run; a write does all three."""
    stub, calls, manifest = _stub_checkout(tmp_path, {"a.c": "int a;\n"}, monkeypatch)
    out = []
    assert regen.run(tmp_path, None, check=True, out=out.append) == 0
    assert regen.run(tmp_path, "m", check=True, out=out.append) == 0
    assert stub.calls == [(None, None), (["m"], manifest)]
    assert calls == {"lock": [(tmp_path, False, out.append)] * 2, "recover": [], "writable": []}
    assert regen.run(tmp_path, None, check=False, build=False, out=out.append) == 0
    assert calls["lock"][-1] == (tmp_path, True, out.append) and calls["recover"] == [tmp_path]
    assert calls["writable"] == [(tmp_path, tmp_path / "generated", False)]


def test_run_refuses_to_delete_what_it_did_not_write_and_a_model_run_without_a_full_manifest(tmp_path, monkeypatch):
    """A full run refuses to delete entries it did not write (and --check names them), and a --model run needs a full
    run's manifest."""
    _stub_checkout(tmp_path, {"a.c": "int a;\n"}, monkeypatch)
    generated = tmp_path / "generated"
    (generated / "sub").mkdir()
    (generated / "link").symlink_to("sub")
    with pytest.raises(regen.RegenerateError) as err:
        regen.run(tmp_path, None, check=False, build=False, out=lambda line: None)
    assert str(err.value) == ("generated/link (a symlink (to sub)), generated/sub (a directory): not written by zmpkit "
                              "regenerate, which replaces the whole tree and would delete it; move it out of "
                              "generated/ first (nothing was changed)")
    out = []  # --check names them, as what it would not write, and fails
    assert regen.run(tmp_path, None, check=True, out=out.append) == 1
    assert "  generated/sub: a directory that zmpkit regenerate does not write" in out
    needs = ("--model needs the generated/manifest.json of a full zmpkit regenerate (it lists the files to keep): "
             "run zmpkit regenerate first")
    (generated / "manifest.json").write_text('{"models": {}}')  # no sources: not a full run's
    with pytest.raises(regen.RegenerateError) as err:
        regen.run(tmp_path, "m", check=True, out=lambda line: None)
    assert str(err.value) == needs
    (generated / "manifest.json").unlink()
    with pytest.raises(regen.RegenerateError) as err:
        regen.run(tmp_path, "m", check=True, out=lambda line: None)
    assert str(err.value) == needs


def test_run_says_what_it_removed_wrote_and_rebuilt_and_how_long_each_took(tmp_path, monkeypatch):
    """A run says what it removed, wrote and rebuilt with each step's elapsed time, and by default writes every model
    and rebuilds."""
    stub, _, _ = _stub_checkout(tmp_path, {"a.c": "int a;\n"}, monkeypatch)
    (tmp_path / "generated" / "stray.c").write_text("int s;\n")
    stub.files["a.c"] = "int a2;\n"
    rebuilt = []
    monkeypatch.setattr(regen, "rebuild", rebuilt.append)
    monkeypatch.setattr(regen, "runtime_elsewhere_note", lambda root: rebuilt.append(root) or "  note: elsewhere")
    out = []
    assert regen.run(tmp_path, None, check=False, build=True, out=out.append) == 0
    assert rebuilt == [tmp_path, tmp_path]
    assert (tmp_path / "generated" / "a.c").read_text() == "int a2;\n" and not (tmp_path / "generated" / "stray.c").exists()
    assert out[:3] == [f"zmpkit regenerate: {tmp_path}", "  stub         1 functions derived and generated   0.00 s",
                       "  removed generated/stray.c (not generated)"]
    timed = [re.fullmatch(pattern, line) for pattern, line in zip(
        [r"  wrote generated/ \(2 files, 2 changed\)  +(\d+\.\d\d) s", r"  rebuilt the runtime in place  +(\d+\.\d\d) s",
         r"  note: elsewhere()", r"done in (\d+\.\d\d) s"], out[3:])]
    assert len(out) == 7 and all(timed), out
    assert all(float(m.group(1) or 0) < 60 for m in timed)  # times since their start, not clock readings
    # by default a run writes every model and rebuilds
    rebuilt.clear()
    assert regen.run(tmp_path, out=out.append) == 0 and stub.calls[-1] == (None, None) and rebuilt == [tmp_path] * 2


@pytest.fixture
def no_derive(monkeypatch):
    """zmpkit.derive and its modules out of sys.modules for the test (put back after it; what the
    test imported under those names is removed)."""
    import zmpkit

    before = {n for n in sys.modules if n == "zmpkit.derive" or n.startswith("zmpkit.derive.")}
    for name in before:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setattr(zmpkit, "derive", None, raising=False)
    yield zmpkit
    for name in [n for n in sys.modules if n == "zmpkit.derive" or n.startswith("zmpkit.derive.")]:
        if name not in before:
            del sys.modules[name]


def _package(root, init, **modules):
    (root / "derive" / "codegen").mkdir(parents=True)
    (root / "derive" / "__init__.py").write_text(init)
    (root / "derive" / "codegen" / "__init__.py").write_text("")
    for name, text in modules.items():
        (root / "derive" / f"{name}.py").write_text(text)
    return root / "derive"


def test_load_derive_imports_the_checkouts_derive_once_and_refuses_one_from_elsewhere(tmp_path, no_derive):
    """load_derive imports the checkout's zmpkit.derive and its submodules once, and refuses when one from another
    checkout is already imported."""
    import importlib

    package = _package(tmp_path / "a", "MARK = 'checkout a'\n", sub="X = 1\n")
    module = regen.load_derive(tmp_path / "a")
    assert module.MARK == "checkout a" and Path(module.__file__) == package / "__init__.py"
    assert sys.modules["zmpkit.derive"] is module and no_derive.derive is module
    assert importlib.import_module("zmpkit.derive.sub").X == 1  # its submodules from the checkout too
    assert regen.load_derive(tmp_path / "a") is module  # imported already, from there: that one
    other = tmp_path / "b"
    with pytest.raises(regen.RegenerateError) as err:
        regen.load_derive(other)
    assert str(err.value) == (f"zmpkit.derive is already imported from {package}, not {other / 'derive'}: "
                              "cannot derive from the checkout in this process")


def test_load_derive_leaves_nothing_half_imported_and_needs_no_installed_zmpkit(tmp_path, no_derive, monkeypatch):
    """A derive package that fails on import leaves nothing in sys.modules, and one loads even when zmpkit itself is
    not installed."""
    _package(tmp_path / "broken", "from . import sub\nraise RuntimeError('a bad declaration')\n", sub="X = 1\n")
    with pytest.raises(RuntimeError, match="a bad declaration"):
        regen.load_derive(tmp_path / "broken")
    assert not [n for n in sys.modules if n == "zmpkit.derive" or n.startswith("zmpkit.derive.")]
    monkeypatch.setitem(sys.modules, "zmpkit", None)  # `import zmpkit` fails: a checkout never installed
    _package(tmp_path / "ok", "MARK = 1\n")
    module = regen.load_derive(tmp_path / "ok")
    bare = sys.modules["zmpkit"]
    assert bare.__name__ == "zmpkit" and bare.__path__ == [] and bare.derive is module and module.MARK == 1


def test_generate_must_be_the_checkouts_own(tmp_path, no_derive, monkeypatch):
    """A zmpkit.derive.codegen.generate imported from elsewhere is refused, naming both paths, and the checkout's own
    is used."""
    installed = INSTALLED_GENERATE
    _package(tmp_path, "")
    monkeypatch.setitem(sys.modules, "zmpkit.derive.codegen.generate", installed)  # imported from elsewhere
    with pytest.raises(regen.RegenerateError) as err:
        regen.load_generate(tmp_path)
    assert str(err.value) == (f"zmpkit.derive.codegen.generate resolves to {installed.__file__}, not the checkout "
                              f"{tmp_path}: cannot derive from the checkout's code")
    (tmp_path / "derive" / "codegen" / "generate.py").write_text("OWN = True\n")
    monkeypatch.delitem(sys.modules, "zmpkit.derive.codegen.generate")
    assert regen.load_generate(tmp_path).OWN is True


class _Proc:
    """A stand-in child process: ``wait`` raises each of ``raises`` once, then returns ``code``;
    ``reports`` what the bootstrap writes on the report pipe (the status child returned), if anything."""

    def __init__(self, code, raises=(), reports=True):
        self.code, self.raises, self.reports = code, list(raises), reports

    def wait(self):
        if self.raises:
            raise self.raises.pop(0)
        return self.code


def test_spawn_starts_an_isolated_interpreter_in_the_checkout_and_outlasts_ctrl_c(tmp_path, monkeypatch, capsys):
    """python -P (3.11+: the current directory not on sys.path), in ROOT, with the environment and
    PYTHONHASHSEED=0; a Ctrl-C while waiting lets the child finish (it got the same signal); a
    child killed by a signal is one line naming it."""
    started = []

    def popen(cmd, cwd=None, env=None, pass_fds=()):
        started.append((cmd, cwd, env))
        assert pass_fds == (int(env[regen.REPORT_FD]),)
        if proc.reports:
            os.write(pass_fds[0], str(proc.code).encode())
        return proc
    monkeypatch.setattr(regen.subprocess, "Popen", popen)
    monkeypatch.setenv("ZMPKIT_SPAWN_TEST", "kept")
    proc = _Proc(3, [KeyboardInterrupt(), KeyboardInterrupt()])
    assert regen.spawn(tmp_path, ["--check"]) == 3
    ((cmd, cwd, env),) = started
    assert cmd[:3] == [sys.executable, "-P", "-c"] and cmd[4:] == [str(tmp_path), "--check"] and cwd == tmp_path
    assert env["PYTHONHASHSEED"] == "0" and env["ZMPKIT_SPAWN_TEST"] == "kept" and env["PATH"] == os.environ["PATH"]
    monkeypatch.setattr(sys, "version_info", (3, 10, 14, "final", 0))  # before -P existed
    proc = _Proc(0)
    assert regen.spawn(tmp_path, []) == 0 and started[-1][0][1] == "-c"
    proc = _Proc(-9)
    assert regen.spawn(tmp_path, []) == 2
    assert capsys.readouterr().err == ("zmpkit regenerate: error: the derivation process was killed by signal 9; "
                                       "generated/ holds the old or the new tree and the next zmpkit regenerate "
                                       "removes what is left over\n")
    proc = _Proc(0, reports=False)  # the process ended (os._exit(0)) before child returned
    assert regen.spawn(tmp_path, []) == 2
    assert capsys.readouterr().err == ("zmpkit regenerate: error: the derivation process exited with status 0 "
                                       "before it finished (os._exit in the checkout's code?); nothing is known "
                                       "to be derived or checked\n")
