"""Every file zmpkit writes goes through here (the CLI's outputs, the figures, the sweep's CSV and
map, export-mjcf): all or none, checked before any work starts.

- A regular file (or a new name) is written to a temporary file made safely beside it and renamed
  over it only once every output was written; a symlink is kept and the file it names replaced.
- A character device or a FIFO (``--csv /dev/stdout``, a named pipe) is never replaced: what is
  for it is written to a private temporary file first, then streamed into it (opened for writing,
  never created, truncated or renamed). Sockets, block devices and other special files are refused.
- A target without any write bit (or one access(2) refuses), or a directory without any, is
  refused, as ``zmpkit regenerate`` refuses read-only targets: root may write anything, but a mode
  made read-only says it should not be.
- Ctrl-C or a failure while the targets are being replaced puts back the ones already replaced
  (from hard-linked backups), so either every output is new or none; what could not be put back,
  and what was streamed, is named in the exception.

>>> check({"--csv": ("walk.csv", ()), "--plot": ("walk", (".png",))})
Traceback (most recent call last):
...
ValueError: --plot walk: the file name must end in .png
"""
from __future__ import annotations

import errno
import os
import shutil
import signal
import stat
import tempfile
import threading
from pathlib import Path

KINDS = {stat.S_IFSOCK: "a socket", stat.S_IFBLK: "a block device", stat.S_IFDIR: "a directory"}


class _Target:
    """Where one output goes: ``stream`` (a character device or FIFO, written at ``path`` as given,
    /dev/stdout included) or a regular file at ``real`` (the symlinks resolved: the link is kept)."""

    def __init__(self, path, stream, real):
        self.path, self.stream, self.real = path, stream, real


def _read_only(path, st):
    """The mode says read-only (no write bit at all) or access(2) refuses; regenerate's rule
    (derive/codegen/regenerate.py _read_only), which runtime may not import."""
    return not st.st_mode & 0o222 or not os.access(path, os.W_OK)


def _target(path, name):
    """``path`` checked as an output; ``name`` (the flag and path) starts each one-line refusal."""
    try:
        st = os.stat(path)  # follows symlinks: what is written is what the link names
    except FileNotFoundError:
        st = None  # a new file (or a dangling link: the file it names is made)
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise ValueError(f"{name}: symlink loop; give a file name that resolves") from None
        raise ValueError(f"{name}: cannot reach it ({exc.strerror})") from None
    if st is not None:
        if stat.S_ISDIR(st.st_mode):
            raise ValueError(f"{name}: is a directory; give a file name")
        if not (stat.S_ISREG(st.st_mode) or stat.S_ISCHR(st.st_mode) or stat.S_ISFIFO(st.st_mode)):
            what = KINDS.get(stat.S_IFMT(st.st_mode), "a special file")
            raise ValueError(f"{name}: is {what}; give a regular file, a character device or a FIFO")
        if _read_only(path, st):
            raise ValueError(f"{name}: is read-only (mode {stat.S_IMODE(st.st_mode):04o}); "
                             "make it writable or give another name")
        if not stat.S_ISREG(st.st_mode):
            return _Target(os.fspath(path), True, None)
    real = Path(os.path.realpath(path))
    parent = real.parent
    if not parent.is_dir():
        raise ValueError(f"{name}: the directory {parent} does not exist")
    try:  # a file that cannot be made is refused now, not after the work
        fd, probe = tempfile.mkstemp(prefix=".zmpkit-probe-", dir=parent)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise ValueError(f"{name}: cannot write in {parent} ({exc.strerror})") from None
    pst = os.stat(parent)  # root makes files anywhere: the mode says whether it should
    if _read_only(parent, pst):
        raise ValueError(f"{name}: the directory {parent} is read-only (mode {stat.S_IMODE(pst.st_mode):04o})")
    return _Target(os.fspath(path), False, real)


def _plan(named):
    """[(flag or None, path)] -> [_Target], each checked, no file named twice (through a link, a
    hard link or ./x alike)."""
    seen, targets = {}, []
    for flag, path in named:
        name = f"{flag} {path}" if flag else str(path)
        target = _target(path, name)
        key = _inode(path) or target.real  # a new file: its resolved path
        if key in seen:
            raise ValueError(f"{flag or path} and {seen[key]} name the same file {path}: give each its own")
        seen[key] = flag or path
        targets.append(target)
    return targets


def check(outputs):
    """``outputs``: {flag: (path, allowed suffixes or ())}. Refuses, with one line naming the flag, an
    empty name, a wrong suffix, a directory, a missing or read-only parent directory, a read-only
    target, a socket or block device, a symlink loop, and one path for two flags."""
    for flag, (path, suffixes) in outputs.items():
        if not path:
            raise ValueError(f"{flag}: give a file name, got an empty one")
        if suffixes and Path(path).suffix.lower() not in suffixes:
            raise ValueError(f"{flag} {path}: the file name must end in {' or '.join(suffixes)}")
    _plan([(flag, path) for flag, (path, _) in outputs.items()])


def write(path, writer):
    """One file through :func:`write_all`, silently: the public API's writers (figures, the sweep's
    CSV, the MuJoCo plot) use it, so a Python caller gets the CLI's guarantees. A ``path`` that is
    no file name (an open file, a buffer) is the caller's own: ``writer`` writes into it."""
    if not isinstance(path, (str, bytes, os.PathLike)):
        writer(path)
        return
    write_all([(path, writer)], say=lambda _: None)


def write_all(items, say=print):
    """``items``: [(path, write)] where ``write(tmp_path)`` writes the file. Each path is checked as
    :func:`check` does; each is written to a new temporary file (beside a regular target: an
    unpredictable name, created exclusively, so no symlink is followed; for a stream, a private one)
    and only when all succeeded are they committed, the regular files renamed over their targets,
    then the streams fed. On a failure (Ctrl-C included) before the commit, the temporary files are
    removed and no target is touched; during it, see :func:`_commit`."""
    targets = _plan([(None, path) for path, _ in items])
    temps = []
    umask = os.umask(0)
    os.umask(umask)
    try:
        for target, (_, writer) in zip(targets, items):
            if target.stream:
                fd, tmp = tempfile.mkstemp(prefix=".zmpkit-stream-", suffix=Path(target.path).suffix)
            else:
                fd, tmp = tempfile.mkstemp(prefix=f".{target.real.name}.", suffix=target.real.suffix,
                                           dir=target.real.parent)
            os.close(fd)
            temps.append(tmp)
            writer(tmp)
            if not target.stream:  # mkstemp makes the file private (0600): give it the target's mode, else the umask's
                mode = target.real.stat().st_mode & 0o7777 if target.real.exists() else 0o666 & ~umask
                os.chmod(tmp, mode)
        _commit(list(zip(temps, targets)))
    finally:
        for tmp in temps:
            for left in (tmp, f"{tmp}.old.part"):
                if os.path.lexists(left):
                    os.unlink(left)
    for target in targets:
        say(f"wrote {target.path if target.stream else target.real}")


def _commit(pairs):
    """Rename every regular file over its target, an existing target hard-linked (or copied) to a
    backup first, with Ctrl-C held off until the last rename (it is then acted on); then stream
    the rest. On any exception, Ctrl-C included, the replaced targets are put back (a new one
    removed), Ctrl-C held off meanwhile; the exception is re-raised as it came if then nothing was
    written, else as one naming exactly what was."""
    replaced, streamed = [], []  # (target, backup or None, the new file's inode); [target, finished]
    try:
        files = [(tmp, target) for tmp, target in pairs if not target.stream]
        if _held_off(lambda: _replace(files, replaced))[1]:
            raise KeyboardInterrupt
        for tmp, target in pairs:
            if target.stream:
                with _open_stream(target.path) as out, open(tmp, "rb") as src:
                    streamed.append([target, False])
                    shutil.copyfileobj(src, out)
                streamed[-1][1] = True
    except BaseException as exc:
        kept, interrupted = _held_off(lambda: _roll_back(replaced))
        written = [t.path if done else f"{t.path} (in part)" for t, done in streamed] + kept
        if not written and not interrupted:
            raise
        if not written:
            raise KeyboardInterrupt from exc
        say = f"wrote {', '.join(written)} before it stopped; every other output is as it was"
        if interrupted or isinstance(exc, KeyboardInterrupt):
            raise KeyboardInterrupt(say) from exc
        raise OSError(f"{' '.join(str(exc).split()) or type(exc).__name__}; {say}") from exc
    # every output written: a Ctrl-C now changes nothing, so it is let go
    _held_off(lambda: [os.unlink(backup) for _, backup, _ in replaced if backup is not None])


def _replace(files, replaced):
    """Each (tmp, target) of ``files`` renamed over its target, recorded in ``replaced`` first."""
    for tmp, target in files:
        st = os.stat(tmp)
        backup = f"{tmp}.old" if target.real.exists() else None
        replaced.append((target, backup, (st.st_dev, st.st_ino)))
        if backup is not None:
            try:
                os.link(target.real, backup)
            except OSError:  # a file system without hard links: a copy, whole before it is a backup
                shutil.copy2(target.real, f"{backup}.part")
                os.replace(f"{backup}.part", backup)
        os.replace(tmp, target.real)


def _roll_back(replaced):
    """Put back what ``replaced`` lists, last first; returns the targets it could not put back."""
    kept = []
    for target, backup, new in reversed(replaced):
        try:
            if backup is not None:
                if not os.path.lexists(backup):  # interrupted before its backup, so before its rename
                    continue
                if _inode(backup) == _inode(target.real):  # not renamed over yet; rename(2) of two links
                    os.unlink(backup)                      # to one file would do nothing and keep both
                else:
                    os.replace(backup, target.real)
            elif _inode(target.real) == new:  # ours (a file made since by another is left alone)
                os.unlink(target.real)
        except OSError:
            kept.append(f"{target.real}" + (f" (the old one is {backup})" if backup else ""))
    return kept


def _inode(path):
    try:
        st = os.stat(path)
    except FileNotFoundError:
        return None
    return st.st_dev, st.st_ino


def _held_off(action):
    """(``action()``, whether Ctrl-C came meanwhile), Ctrl-C held off until it is done (in the
    main thread, where Python handles it; elsewhere it cannot come)."""
    if threading.current_thread() is not threading.main_thread():
        return action(), False
    pending = []
    previous = signal.signal(signal.SIGINT, lambda *_: pending.append(True))
    try:
        return action(), bool(pending)
    finally:
        signal.signal(signal.SIGINT, previous)


def _open_stream(path):
    """The character device or FIFO ``path`` opened for writing only: never created (a device gone
    since the check does not become a file), never truncated, checked still to be one."""
    fd = os.open(path, os.O_WRONLY | getattr(os, "O_NOCTTY", 0))
    if stat.S_ISREG(os.fstat(fd).st_mode):
        os.close(fd)
        raise OSError(f"{path} became a regular file after it was checked: not written")
    return open(fd, "wb")
