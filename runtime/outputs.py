"""The files a command writes, all or none: checked before any work starts, written to temporary
files made safely beside their targets, renamed over the targets only once every one succeeded.

>>> check({"--csv": ("walk.csv", ()), "--plot": ("walk", (".png",))})
Traceback (most recent call last):
...
ValueError: --plot walk: the file name must end in .png
"""
from __future__ import annotations

import os
import tempfile
from pathlib import Path


def check(outputs):
    """``outputs``: {flag: (path, allowed suffixes or ())}. Refuses, with one line naming the flag, an
    empty name, a wrong suffix, a directory, a missing parent directory, and one path for two flags."""
    seen = {}
    for flag, (path, suffixes) in outputs.items():
        if not path:
            raise ValueError(f"{flag}: give a file name, got an empty one")
        target = Path(path)
        if suffixes and target.suffix.lower() not in suffixes:
            raise ValueError(f"{flag} {path}: the file name must end in {' or '.join(suffixes)}")
        if target.is_dir():
            raise ValueError(f"{flag} {path}: is a directory; give a file name")
        parent = target.resolve().parent
        if not parent.is_dir():
            raise ValueError(f"{flag} {path}: the directory {parent} does not exist")
        try:  # a file that cannot be made is refused now, not after the work
            fd, probe = tempfile.mkstemp(prefix=".zmpkit-probe-", dir=parent)
            os.close(fd)
            os.unlink(probe)
        except OSError as exc:
            raise ValueError(f"{flag} {path}: cannot write in {parent} ({exc.strerror})") from None
        key = target.resolve()
        if key in seen:
            raise ValueError(f"{flag} and {seen[key]} name the same file {path}: give each its own")
        seen[key] = flag


def write_all(items, say=print):
    """``items``: [(path, write)] where ``write(tmp_path)`` writes the file. Each is written to a new
    temporary file in the target's directory (an unpredictable name, created exclusively, so no
    symlink is followed); only when all succeeded are they renamed over their targets. On any failure
    (Ctrl-C included) the temporary files are removed and no target is touched."""
    written = []
    umask = os.umask(0)
    os.umask(umask)
    try:
        for path, write in items:
            target = Path(os.path.realpath(path))  # a target that is a symlink: its file is replaced, the link kept
            fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=target.suffix, dir=target.parent)
            os.close(fd)
            written.append((tmp, target))
            write(tmp)
            # mkstemp makes the file private (0600): give it the mode the target has, else the umask's
            mode = target.stat().st_mode & 0o7777 if target.exists() else 0o666 & ~umask
            os.chmod(tmp, mode)
        for tmp, target in written:
            os.replace(tmp, target)
    finally:
        for tmp, _ in written:
            if os.path.exists(tmp):
                os.unlink(tmp)
    for _, target in written:
        say(f"wrote {target}")
