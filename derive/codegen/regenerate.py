"""``zmpkit regenerate``: rederive from a checkout, replace its generated/ atomically, rebuild in place.

``--check`` writes nothing and exits 1 describing every difference (a unified diff of each
changed text, binary and stray files, line endings, directories). Every error is one line on
stderr and a nonzero exit (2; 130 when interrupted); ``--debug`` adds the traceback.

How it stays safe:

- The checkout's own code. The derivation runs in a fresh interpreter (with PYTHONHASHSEED=0,
  so two runs are byte-identical), started with cwd=ROOT and no current-directory entry on
  sys.path (``-P``), which imports ``zmpkit.derive`` from ROOT/derive whatever copy is
  installed. Nothing runs from the caller's current directory; an installed copy of derive is
  never used.
- One run at a time: an exclusive ``fcntl.flock`` on ROOT/.regenerate.lock (shared for
  ``--check``); a second run waits for the first.
- Checks before anything is written: generated/ must be a real, writable directory holding
  only files, and ROOT writable; a failing derivation or rendering writes nothing.
- The swap (:func:`swap_in`). The new tree is written whole (each file fsynced, the old
  directory's and files' modes kept) into a staging directory ROOT/.generated-XXXX beside
  generated/. On Linux, ``renameat2(RENAME_EXCHANGE)`` then swaps the two directory entries in
  one atomic step: at every instant ``generated`` names a complete tree, the old or the new,
  and after the swap the staging name holds the old tree, which is removed. Where the
  filesystem cannot exchange (not Linux, NFS, ...), the staged tree is committed with a
  journal: a file listing what to remove is written into the complete staging directory, then
  every file is moved over its old version with ``os.replace`` (manifest.json last) and the
  journal removed. An interrupted commit is rolled forward (by the same run's cleanup on
  Ctrl-C, else by the next run), so generated/ ends up old or new, never neither; and setup.py
  refuses to compile a half-committed tree, whose files disagree with its manifest. A journal
  empty or partial (a run killed while writing it) means "not committed": no file had moved, and
  the next run removes that staging directory, keeping the old tree.
- Leftovers of a killed run (ROOT/.generated-*, ignored by git) are removed, or their journal
  rolled forward, by the next run, under the lock.

Importing this module imports no sympy, casadi or jinja2; :func:`main` is the entry point.
"""
from __future__ import annotations

import argparse
import contextlib
import difflib
import errno
import json
import os
import shutil
import stat
import subprocess
import sys
import tempfile
import time
import traceback
from pathlib import Path

LOCK = ".regenerate.lock"
STAGING = ".generated-"
JOURNAL = ".zmpkit-commit"
MANIFEST = "manifest.json"
DIFF_LINES = 200  # per file in --check's unified diff
INSTALL = "pip install -e '.[dev]'"


class RegenerateError(Exception):
    """What stops a regenerate, as the one line it prints."""


class RootError(RegenerateError, ValueError):
    pass


def find_root(root=None):
    root = Path(root or os.getcwd()).resolve()
    pyproject = root / "pyproject.toml"
    if not (pyproject.is_file() and 'name = "zmpkit"' in pyproject.read_text()
            and (root / "derive" / "__init__.py").is_file()):
        raise RootError(f"{root} is not the zmpkit repository root (no pyproject.toml naming zmpkit "
                        "beside derive/): run from the repository root or pass --root DIR")
    return root


# ---------------------------------------------------------------- the caller's process

class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise RegenerateError(message)


def add_arguments(parser):
    parser.add_argument("--model", help="rederive only this model (the others keep their manifest entries)")
    parser.add_argument("--check", action="store_true",
                        help="write nothing; exit 1 describing every difference (unified diffs capped "
                             f"at {DIFF_LINES} lines per file)")
    parser.add_argument("--root", help="the checkout to rederive and regenerate (default: the current directory)")
    parser.add_argument("--no-build", action="store_true", help="do not rebuild the compiled runtime")
    parser.add_argument("--debug", action="store_true", help="print the traceback of an error")


def parser():
    p = _Parser(prog="zmpkit regenerate", description=__doc__.split("\n\n")[0])
    add_arguments(p)
    return p


def _child_argv(args):
    """The options the derivation process gets (its root is passed apart)."""
    return ((["--model", args.model] if args.model else []) + (["--check"] if args.check else [])
            + (["--no-build"] if args.no_build else []) + (["--debug"] if args.debug else []))


def _error(message):
    print(f"zmpkit regenerate: error: {message}", file=sys.stderr)
    return 2


def main(argv=None):
    """``zmpkit regenerate [--model NAME] [--check] [--root DIR] [--no-build] [--debug]``."""
    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        args = parser().parse_args(argv)
    except RegenerateError as exc:
        return _error(exc)
    return command(args)


def command(args):
    try:
        return spawn(find_root(args.root), _child_argv(args))
    except RegenerateError as exc:
        return _error(exc)


# Loads ROOT's own copy of this module by path (it imports nothing of zmpkit at module level)
# and hands over; sys.path keeps no entry for the current directory.
_BOOTSTRAP = """\
import importlib.util, sys
sys.path[:] = [p for p in sys.path if p not in ('', '.')]
root = sys.argv[1]
path = root + '/derive/codegen/regenerate.py'
try:
    spec = importlib.util.spec_from_file_location('_zmpkit_regenerate', path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    child = module.child
except Exception as exc:
    print(f"zmpkit regenerate: error: cannot use the checkout's {path} ({type(exc).__name__}: {exc}); "
          "install the checkout editable there (pip install -e .) and run its zmpkit regenerate", file=sys.stderr)
    sys.exit(2)
code = child(root, sys.argv[2:])
import os
os.write(int(os.environ['ZMPKIT_REGENERATE_REPORT_FD']), str(code).encode())
sys.exit(code)
"""

REPORT_FD = "ZMPKIT_REGENERATE_REPORT_FD"


def spawn(root, argv):
    """Run the derivation in a fresh interpreter on ROOT's code; its exit status. The child reports
    the status ``child`` returned on a pipe before exiting: a 0 without that report is a process
    ended early (``os._exit(0)`` in a declaration, say), never a success."""
    isolate = ["-P"] if sys.version_info >= (3, 11) else []
    cmd = [sys.executable, *isolate, "-c", _BOOTSTRAP, str(root), *argv]
    report, to_parent = os.pipe()
    try:
        proc = subprocess.Popen(cmd, cwd=root, env=dict(os.environ, PYTHONHASHSEED="0", **{REPORT_FD: str(to_parent)}),
                                pass_fds=(to_parent,))
    finally:
        os.close(to_parent)
    with os.fdopen(report, "rb") as fh:
        while True:
            try:
                code = proc.wait()
                break
            except KeyboardInterrupt:  # the child got the same Ctrl-C: let it finish its cleanup
                continue
        reported = fh.read()
    if code < 0:
        return _error(f"the derivation process was killed by signal {-code}; generated/ holds the old or "
                      "the new tree and the next zmpkit regenerate removes what is left over")
    if code == 0 and reported != b"0":
        return _error("the derivation process exited with status 0 before it finished (os._exit in the "
                      "checkout's code?); nothing is known to be derived or checked")
    return code


# ---------------------------------------------------------------- the derivation process

def child(root, argv):
    """Entry point of the derivation process (see _BOOTSTRAP): run, errors as one line."""
    debug = "--debug" in argv
    root = Path(root)
    try:
        args = parser().parse_args(argv)
        return run(root, args.model, args.check, build=not args.no_build, out=lambda line: print(line, flush=True))
    except KeyboardInterrupt:
        print("zmpkit regenerate: interrupted; generated/ holds the old or the new tree", file=sys.stderr)
        return 130
    except Exception as exc:  # noqa: BLE001 - every failure becomes one line
        if debug:
            traceback.print_exc()
        return _error(describe_error(exc, root))


def describe_error(exc, root):
    """One line for any failure, naming the checkout's file where it arose."""
    if isinstance(exc, RegenerateError):
        return str(exc)
    if isinstance(exc, ImportError) and exc.name and exc.name.split(".")[0] in ("sympy", "casadi", "jinja2"):
        return (f"deriving needs the derive extra ({exc}): install the checkout with {INSTALL}")
    if getattr(exc, "filename", None) and getattr(exc, "lineno", None):  # SyntaxError, a template's syntax
        where = f"{_relative(exc.filename, root)}, line {exc.lineno}"
        return f"{where}: {type(exc).__name__}: {getattr(exc, 'msg', None) or getattr(exc, 'message', None) or exc}"
    message = str(exc) if type(exc) is ValueError else f"{type(exc).__name__}: {exc}".rstrip(": ")
    where = _origin(exc, root)
    if where and where.split(":")[0] not in message:
        message = f"{where}: {message}"
    return message if isinstance(exc, ValueError) else f"{message} (run with --debug for the traceback)"


def _relative(filename, root):
    try:
        return str(Path(filename).resolve().relative_to(root))
    except ValueError:
        return str(filename)


def _origin(exc, root):
    """file:line in the checkout where ``exc`` arose, a geometry declaration preferred."""
    frames = [f for f in traceback.extract_tb(exc.__traceback__) if _relative(f.filename, root) != f.filename]
    frames = [f for f in frames if "codegen/regenerate.py" not in f.filename] or frames
    if not frames:
        return None
    models = [f for f in frames if "/models/" in f.filename]
    frame = (models or frames)[-1]
    return f"{_relative(frame.filename, root)}:{frame.lineno}"


def load_derive(root):
    """``zmpkit.derive`` imported from ROOT/derive, never from an installed copy."""
    import importlib.util
    import types

    package = root / "derive"
    loaded = sys.modules.get("zmpkit.derive")
    if loaded is not None:
        if Path(loaded.__file__).resolve().parent != package.resolve():
            raise RegenerateError(f"zmpkit.derive is already imported from {Path(loaded.__file__).parent}, "
                                  f"not {package}: cannot derive from the checkout in this process")
        return loaded
    try:
        import zmpkit
    except ImportError:  # a checkout with no zmpkit installed: a bare namespace will do
        zmpkit = types.ModuleType("zmpkit")
        zmpkit.__path__ = []
        sys.modules["zmpkit"] = zmpkit
    spec = importlib.util.spec_from_file_location("zmpkit.derive", package / "__init__.py",
                                                  submodule_search_locations=[str(package)])
    module = importlib.util.module_from_spec(spec)
    sys.modules["zmpkit.derive"] = module
    try:
        spec.loader.exec_module(module)
    except BaseException:
        for name in [n for n in sys.modules if n == "zmpkit.derive" or n.startswith("zmpkit.derive.")]:
            del sys.modules[name]
        raise
    zmpkit.derive = module
    return module


def load_generate(root):
    """The checkout's zmpkit.derive.codegen.generate (through :func:`load_derive`); a RegenerateError
    if the module that import resolves to is not the checkout's own file."""
    import importlib

    load_derive(root)
    generate = importlib.import_module("zmpkit.derive.codegen.generate")
    if Path(generate.__file__).resolve().parent != (root / "derive" / "codegen").resolve():
        raise RegenerateError(f"zmpkit.derive.codegen.generate resolves to {generate.__file__}, not the "
                              f"checkout {root}: cannot derive from the checkout's code")
    return generate


def run(root, model=None, check=False, build=True, out=print):
    root = Path(root)
    generated = root / "generated"
    if not check:
        writable_or_raise(root, generated, build)
    with lock(root, exclusive=not check, out=out):
        if not check:
            recover(root)
        current, others = read_tree(generated)
        if others and not check:
            named = ", ".join(f"generated/{name} ({_kind(generated / name)})" for name in others)
            raise RegenerateError(f"{named}: not written by zmpkit regenerate, which replaces the whole tree "
                                  "and would delete it; move it out of generated/ first (nothing was changed)")
        previous = json.loads(current[MANIFEST]) if model and MANIFEST in current else None
        if model and (previous is None or "sources" not in previous):
            raise RegenerateError("--model needs the generated/manifest.json of a full zmpkit regenerate "
                                  "(it lists the files to keep): run zmpkit regenerate first")
        start = time.perf_counter()
        out(f"zmpkit regenerate: {root}")
        try:
            generate = load_generate(root)
            files = generate.render([model] if model else None, previous=previous, progress=out)
            if model:
                files = generate.seal_manifest({**kept_files(current, previous, files, generate), **files})
        except (RegenerateError, KeyboardInterrupt):
            raise
        except BaseException as exc:  # noqa: BLE001 - the checkout's code may raise SystemExit too: not a success
            raise RegenerateError(f"{describe_error(exc, root)}; generated/ is unchanged") from exc
        wanted = {name: text.encode() for name, text in files.items()}
        if check:
            return report(generated, current, others, wanted, start, out)
        removed = sorted(set(current) - set(wanted))
        changed = [n for n in sorted(wanted) if current.get(n) != wanted[n]]
        swap_in(generated, wanted)
        for name in removed:
            out(f"  removed generated/{name} (not generated)")
        out(f"  wrote generated/ ({len(wanted)} files, {len(changed) + len(removed)} changed)"
            f"  {time.perf_counter() - start:5.2f} s")
        if build:
            t0 = time.perf_counter()
            rebuild(root)
            out(f"  rebuilt the runtime in place  {time.perf_counter() - t0:5.2f} s")
            note = runtime_elsewhere_note(root)
            if note:
                out(note)
    out(f"done in {time.perf_counter() - start:.2f} s")
    return 0


def kept_files(current, previous, rendered, generate):
    """The files a --model run keeps ({name: text}): the manifest's others than those ``rendered``,
    as it records them; a RegenerateError naming every one edited or missing (a hand edit is
    refused, not sealed into the new manifest)."""
    names = [name for name in previous["sources"] if name not in rendered]
    kept = {name: current[name].decode(errors="replace") for name in names if name in current}
    edited = [name for name, text in kept.items() if generate.manifest_digest(text) != previous["sources"][name]]
    missing = sorted(set(names) - set(kept))
    if edited or missing:
        named = ", ".join([f"generated/{n} differs from its digest in the manifest" for n in edited]
                          + [f"generated/{n} is missing" for n in missing])
        raise RegenerateError(f"{named}: --model keeps the other files as they are; run a full zmpkit "
                              "regenerate (nothing was changed)")
    return kept


# ---------------------------------------------------------------- what is there, what differs

def read_tree(generated):
    """({name: bytes} of generated/'s regular files, [names of anything else]); follows a
    symlinked generated/ (only --check reads one)."""
    if not generated.is_dir():
        return {}, []
    files, others = {}, []
    for path in sorted(generated.iterdir()):
        if path.is_file() and not path.is_symlink() and path.name != JOURNAL:
            files[path.name] = path.read_bytes()
        else:
            others.append(path.name)
    return files, others


def _kind(path):
    if path.is_symlink():
        return f"a symlink (to {os.readlink(path)})"
    return "a directory" if path.is_dir() else "a special file"


def _is_binary(data):
    if b"\0" in data:
        return True
    try:
        data.decode("utf-8")
    except UnicodeDecodeError:
        return True
    return False


def differences(current, others, wanted, generated=None):
    """Lines describing how generated/ (``current`` files, ``others`` entries) differs from
    ``wanted``: each text change as a unified diff, binary and stray files and line endings named."""
    lines = [f"  generated/{name}: {_kind(generated / name) if generated else 'not a regular file'} "
             "that zmpkit regenerate does not write" for name in others]
    for name in sorted(set(current) | set(wanted)):
        old, new = current.get(name), wanted.get(name)
        if old == new:
            continue
        if new is None:
            binary = " binary" if _is_binary(old) else ""
            lines.append(f"  generated/{name}: a{binary} file zmpkit regenerate does not write (it would remove it)")
        elif old is None:
            lines.append(f"  generated/{name}: missing")
        elif _is_binary(old):
            lines.append(f"  generated/{name}: binary, where zmpkit regenerate writes text")
        elif old.replace(b"\r\n", b"\n").replace(b"\r", b"\n") == new:
            lines.append(f"  generated/{name}: line endings differ (CR/CRLF where zmpkit regenerate writes LF)")
        else:
            diff = list(difflib.unified_diff(old.decode().splitlines(keepends=True),
                                             new.decode().splitlines(keepends=True),
                                             f"a/generated/{name}", f"b/generated/{name}"))
            lines.append(f"  generated/{name}: differs")
            lines += [d.rstrip("\r\n") for d in diff[:DIFF_LINES]]
            if len(diff) > DIFF_LINES:
                lines.append(f"  ... ({len(diff) - DIFF_LINES} more diff lines in generated/{name})")
    return lines


def report(generated, current, others, wanted, start, out):
    lines = differences(current, others, wanted, generated)
    if lines:
        out("generated/ is out of date; how it differs from what zmpkit regenerate writes:")
        for line in lines:
            out(line)
        n = len(others) + sum(current.get(n) != wanted.get(n) for n in set(current) | set(wanted))
        print(f"zmpkit regenerate: error: generated/ is out of date ({n} entries differ): run zmpkit regenerate",
              file=sys.stderr)
        return 1
    out(f"generated/ is up to date ({len(wanted)} files, {time.perf_counter() - start:.2f} s)")
    return 0


# ---------------------------------------------------------------- before anything is written

def _read_only(path):
    """Why ``path`` cannot be written (no write bit, no access, a read-only mount), else None.
    The mode is checked as well as access(2): root may write anything, but a directory made
    read-only says it should not be."""
    st = path.stat()
    if not st.st_mode & 0o222 or not os.access(path, os.W_OK):
        return f"read-only (mode {stat.S_IMODE(st.st_mode):04o})"
    if hasattr(os, "statvfs") and os.statvfs(path).f_flag & os.ST_RDONLY:
        return "on a read-only filesystem"
    return None


def writable_or_raise(root, generated, build):
    if generated.is_symlink():
        raise RegenerateError(f"{generated} is a symlink (to {os.readlink(generated)}); zmpkit regenerate "
                              "replaces a real directory only: make generated/ a directory")
    if generated.exists() and not generated.is_dir():
        raise RegenerateError(f"{generated} is not a directory")
    checks = [(root, "the checkout"), (generated, "generated/")] + ([(root / "runtime", "runtime/")] if build else [])
    for path, what in checks:
        why = path.exists() and _read_only(path)
        if why:
            raise RegenerateError(f"{what} {path} is {why}: zmpkit regenerate writes there; make it writable "
                                  "(nothing was changed)")


@contextlib.contextmanager
def lock(root, exclusive=True, out=print):
    """Hold ROOT/.regenerate.lock: exclusive to write, shared to --check; waits for the holder.
    A --check of a checkout it cannot write runs unlocked (nobody regenerates it either)."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX: no locking
        yield
        return
    try:
        fd = os.open(root / LOCK, os.O_RDWR | os.O_CREAT, 0o666)
    except OSError:
        if exclusive:
            raise
        yield
        return
    try:
        mode = fcntl.LOCK_EX if exclusive else fcntl.LOCK_SH
        try:
            fcntl.flock(fd, mode | fcntl.LOCK_NB)
        except BlockingIOError:
            out(f"zmpkit regenerate: waiting for another zmpkit regenerate of {root} (lock {LOCK})")
            fcntl.flock(fd, mode)
        yield
    finally:
        os.close(fd)  # releases the lock


# ---------------------------------------------------------------- the swap

def _fsync_dir(path):
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _write(path, data, mode=None):
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
    try:
        with os.fdopen(fd, "wb", closefd=False) as f:
            f.write(data)
            f.flush()
            os.fsync(fd)
    finally:
        os.close(fd)
    if mode is not None:
        os.chmod(path, mode)


def _mode(path):
    return stat.S_IMODE(path.stat().st_mode) if path.exists() else None


def exchange(a, b):
    """Swap two directory entries in one atomic step: Linux renameat2(RENAME_EXCHANGE), relative
    paths from the current directory. An OSError if it cannot: ENOSYS off Linux or without
    renameat2, else the kernel's errno naming ``b`` (swap_in falls back to its journal on those
    in _CANNOT_EXCHANGE)."""
    if not sys.platform.startswith("linux"):
        raise OSError(errno.ENOSYS, "renameat2 is Linux only")
    import ctypes

    renameat2 = getattr(ctypes.CDLL(None, use_errno=True), "renameat2", None)
    if renameat2 is None:
        raise OSError(errno.ENOSYS, "this C library has no renameat2")
    at_fdcwd, rename_exchange = -100, 2
    if renameat2(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange) != 0:
        code = ctypes.get_errno()
        raise OSError(code, os.strerror(code), str(b))


_CANNOT_EXCHANGE = {errno.EINVAL, errno.ENOSYS, errno.EXDEV, getattr(errno, "ENOTSUP", -1), errno.EOPNOTSUPP}


def swap_in(generated, files):
    """Replace the tree ``generated`` by ``files`` ({name: bytes}) atomically (see the module doc)."""
    generated = Path(generated)
    dir_mode = _mode(generated)
    staging = Path(tempfile.mkdtemp(prefix=STAGING, dir=generated.parent))
    journaled = False
    try:
        for name, data in files.items():
            _write(staging / name, data, _mode(generated / name))
        os.chmod(staging, dir_mode if dir_mode is not None else 0o777 & ~_umask())
        _fsync_dir(staging)
        if dir_mode is None:
            os.rename(staging, generated)  # nothing to replace: one atomic rename
        else:
            try:
                exchange(staging, generated)  # staging now holds the old tree
            except OSError as exc:
                if exc.errno not in _CANNOT_EXCHANGE:
                    raise
                removed = sorted(p.name for p in generated.iterdir() if p.name not in files)
                _write(staging / JOURNAL, json.dumps(removed).encode())
                _fsync_dir(staging)
                journaled = True
                roll_forward(staging, generated)
        _fsync_dir(generated.parent)
    finally:
        if journaled and (staging / JOURNAL).exists():
            roll_forward(staging, generated)  # a commit under way is finished, not abandoned
        shutil.rmtree(staging, ignore_errors=True)


def read_journal(staging):
    """The names a journaled commit removes, or None when its journal is empty or partial (not a
    whole JSON list of names): a run killed while writing it. The journal is written whole and
    fsynced before the first file moves, so a commit whose journal cannot be read never began:
    generated/ is the old tree, and the staging directory an abandoned one (issue 35, defect 4)."""
    try:
        removed = json.loads((staging / JOURNAL).read_bytes())
    except (ValueError, UnicodeDecodeError):  # JSONDecodeError is a ValueError
        return None
    if not isinstance(removed, list) or not all(isinstance(name, str) for name in removed):
        return None
    return removed


def roll_forward(staging, generated, removed=None):
    """Finish a journaled commit: move each staged file over its old version (the manifest
    last), remove what the journal lists (``removed``, read from it if not given), then the
    journal and the staging directory."""
    removed = read_journal(staging) if removed is None else removed
    if removed is None:
        raise RegenerateError(f"{staging / JOURNAL} is empty or partial: the commit never began")
    names = sorted((p.name for p in staging.iterdir() if p.name != JOURNAL), key=lambda n: (n == MANIFEST, n))
    for name in names:
        os.replace(staging / name, generated / name)
    for name in removed:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(generated / name)
    _fsync_dir(generated)
    os.unlink(staging / JOURNAL)
    shutil.rmtree(staging, ignore_errors=True)


def recover(root):
    """Clean up after a killed run (call under the lock): roll a journaled commit forward,
    remove any other staging directory (a tree never swapped in, the old tree after one, or one
    whose journal is empty or partial: :func:`read_journal`)."""
    for path in sorted(Path(root).glob(STAGING + "*")):
        if not path.is_dir() or path.is_symlink():
            continue
        removed = read_journal(path) if (path / JOURNAL).is_file() else None
        if removed is not None:
            roll_forward(path, Path(root) / "generated", removed)
        else:
            shutil.rmtree(path)


def _umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask


# ---------------------------------------------------------------- the build

def rebuild(root):
    """Compile generated/ into the runtime package in place (what pip install -e . builds)."""
    cmd = [sys.executable, "setup.py", "-q", "build_ext", "--inplace"]
    proc = subprocess.run(cmd, cwd=root, capture_output=True, text=True)
    if proc.returncode:
        log = root / "build" / "regenerate-build.log"
        log.parent.mkdir(exist_ok=True)
        log.write_text(f"$ {' '.join(cmd)}\n{proc.stdout}\n{proc.stderr}")
        lines = [ln.strip() for ln in (proc.stderr + proc.stdout).splitlines() if ln.strip()]
        first = next((ln for ln in lines if "error" in ln.lower()), lines[-1] if lines else "no output")
        raise RegenerateError(f"building the runtime failed ({first}); generated/ is written but the compiled "
                              f"runtime is stale; the build's output is in {log}")


def runtime_elsewhere_note(root):
    """The line a run prints when this Python imports zmpkit.runtime from elsewhere than ROOT/runtime
    (another install, or none), which would not see the build; None when it is ROOT's own."""
    import importlib.util

    try:
        spec = importlib.util.find_spec("zmpkit.runtime")
    except (ImportError, ValueError):
        spec = None
    where = Path(spec.origin).resolve().parent if spec and spec.origin else None
    if where == (root / "runtime").resolve():
        return None
    return (f"  note: this Python imports zmpkit.runtime from {where or 'nowhere'}, not {root / 'runtime'}: "
            f"it does not see this build; to use it, install the checkout editable: {INSTALL}")


if __name__ == "__main__":
    sys.exit(main())
