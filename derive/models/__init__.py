"""The declared systems: every module in this package that defines ``GEOMETRY`` is one.

Dropping a file here is all it takes to add a model: :func:`geometries` finds it.

What a declaration file may do (one rule, for ``zmpkit regenerate`` and every other caller of
:func:`geometries`; issue 35, defect 3): importing it defines ``GEOMETRY`` (a declaration with a
``derive`` method, of a name no other file declares) and does nothing else. Whatever else it
does is a :class:`GeometryError` naming the file and the line, ``regenerate``'s one line (exit 2,
nothing written, ``--check`` included):

- raising anything but KeyboardInterrupt (a Ctrl-C stays one): any Exception, and SystemExit
  (``sys.exit()``) or any other BaseException, which would otherwise end the process with the
  status it carries (``sys.exit(0)``: a CI check passing on a checkout where nothing was derived);
- writing to ``sys.stdout`` or ``sys.stderr`` (``print``), or a warning the active filters do not
  ignore: captured while the file is imported, never shown, the first line quoted in the error;
- writing to the filesystem (opening a file to write, creating, renaming or removing a file or
  directory, changing its mode or times) or starting a process: refused as it is attempted (an
  audit hook, active only while a declaration file is imported; Python's own bytecode cache in
  ``__pycache__`` aside), and an error even if the file catches the refusal;
- declaring nothing, or a name declared already.

A file refused is not left imported, so the next call reports it again.
"""
from __future__ import annotations

import contextlib
import importlib
import io
import os
import pkgutil
import sys
import traceback
import warnings
from functools import lru_cache
from pathlib import Path

from ..geometry import GeometryError

ONLY = "a declaration file may only declare GEOMETRY"


def _located(path, exc, line=None):
    """A GeometryError "path:line: problem" for ``exc`` raised by the declaration file ``path``; it
    keeps ``filename``, ``lineno`` and ``msg`` (the problem alone) for tools that say where."""
    if isinstance(exc, SyntaxError):
        line, problem = exc.lineno, f"syntax error: {exc.msg}"
    else:
        if line is None:
            frames = [f for f in traceback.extract_tb(exc.__traceback__) if Path(f.filename) == path]
            line = frames[-1].lineno if frames else 1
        if isinstance(exc, GeometryError):
            problem = str(exc)
        elif isinstance(exc, SystemExit):
            problem = f"SystemExit({exc.code!r}): exits while it is imported; {ONLY}"
        else:
            problem = f"{type(exc).__name__}: {exc}"
    error = GeometryError(f"{path}:{line}: {problem}")
    error.filename, error.lineno, error.msg = str(path), line, problem
    return error


# -- what a declaration file does while it is imported ---------------------------------------

_WRITE_FLAGS = os.O_WRONLY | os.O_RDWR | os.O_CREAT | os.O_TRUNC | os.O_APPEND
_CHANGES = {"os.rename": "rename", "os.remove": "remove", "os.mkdir": "create the directory",
            "os.rmdir": "remove the directory", "os.truncate": "truncate", "os.symlink": "create the symlink",
            "os.link": "create the link", "os.chmod": "change the mode of", "os.chown": "change the owner of",
            "os.utime": "change the times of", "shutil.rmtree": "remove the tree", "shutil.copyfile": "copy",
            "shutil.move": "move"}
_PROCESSES = ("subprocess.Popen", "os.system", "os.exec", "os.posix_spawn", "os.spawn", "os.fork", "os.forkpty")
_watches = []  # the _Watch of the declaration file being imported (the innermost last)


def _in_bytecode_cache(args):
    return any(isinstance(a, (str, bytes, os.PathLike)) and "__pycache__" in Path(os.fsdecode(a)).parts[-2:]
               for a in args)


def _audit(event, args):
    """The audit hook: a write to the filesystem or a new process, attempted by a declaration
    file being imported, is noted and refused (PermissionError)."""
    if not _watches:
        return
    if event == "open":
        flags = args[2] if len(args) > 2 and isinstance(args[2], int) else 0
        what = f"open {os.fsdecode(args[0])} to write" if flags & _WRITE_FLAGS and isinstance(
            args[0], (str, bytes, os.PathLike)) else None
    elif event in _CHANGES:
        what = f"{_CHANGES[event]} {os.fsdecode(args[0])}" if isinstance(args[0], (str, bytes, os.PathLike)) \
            else _CHANGES[event]
    elif event.startswith(_PROCESSES):
        what = f"start a process ({event})"
    else:
        return
    if what is None or _in_bytecode_cache(args):
        return
    _watches[-1].note(what)
    raise PermissionError(f"{what}: {ONLY}")


_hooked = []


class _Output(io.TextIOBase):
    """sys.stdout or sys.stderr while a declaration file is imported: notes the first write."""

    def __init__(self, watch, name):
        self.watch, self.name, self.written = watch, name, False

    def writable(self):
        return True

    def write(self, text):
        if text and not self.written:
            self.written = True
            first = next((ln for ln in text.splitlines() if ln.strip()), text.strip())
            self.watch.note(f"writes to {self.name} ({first[:60]!r})")
        return len(text)


class _Watch:
    """The context in which a declaration file ``path`` is imported: its writes to stdout and
    stderr captured, its writes to the filesystem and new processes refused, each noted with the
    line of the file it came from (:meth:`note`)."""

    def __init__(self, path):
        self.path, self.done = path, []

    def note(self, what, line=None):
        if line is None:
            frames = [f for f in traceback.extract_stack() if Path(f.filename) == self.path]
            line = frames[-1].lineno if frames else 1
        self.done.append((line, what))

    def error(self):
        """The GeometryError for the first thing the file did, or None."""
        if not self.done:
            return None
        line, what = self.done[0]
        return _located(self.path, GeometryError(f"{what}: {ONLY}"), line)

    def __enter__(self):
        if not _hooked:
            sys.addaudithook(_audit)  # for good (an audit hook cannot be removed): idle but here
            _hooked.append(True)
        self._streams = contextlib.ExitStack()
        self._streams.enter_context(contextlib.redirect_stdout(_Output(self, "stdout")))
        self._streams.enter_context(contextlib.redirect_stderr(_Output(self, "stderr")))
        self._warned = self._streams.enter_context(warnings.catch_warnings(record=True))
        _watches.append(self)
        return self

    def __exit__(self, *exc):
        _watches.remove(self)
        self._streams.close()
        for w in self._warned:
            line = w.lineno if Path(w.filename) == self.path else None
            self.note(f"warns ({w.category.__name__}: {str(w.message)[:60]})", line)
        return False


def _load(name, path):
    """The module of the declaration file ``path``, imported under the rule of the module doc."""
    module_name = f"{__name__}.{name}"
    watch = _Watch(path)
    try:
        with watch:
            module = importlib.import_module(module_name)
    except KeyboardInterrupt:
        raise
    except BaseException as exc:  # noqa: BLE001 - any failure of a declaration file is named with the file and line
        sys.modules.pop(module_name, None)
        raise (watch.error() or _located(path, exc)) from exc
    if watch.done:
        sys.modules.pop(module_name, None)
        raise watch.error()
    return module


@lru_cache(maxsize=None)
def geometries():
    """{name: declaration} of every module in derive/models/, in file-name order, each imported
    under the rule of the module doc."""
    found = {}
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda i: i.name):
        path = Path(__path__[0], f"{info.name}.py")
        module = _load(info.name, path)
        declaration = getattr(module, "GEOMETRY", None)
        if declaration is None or not hasattr(declaration, "derive"):
            raise _located(path, GeometryError("declares no GEOMETRY (a LegGeometry or another declaration)"))
        if declaration.name in found:
            raise _located(path, GeometryError(f"a model named {declaration.name!r} is declared twice"))
        found[declaration.name] = declaration
    return found
