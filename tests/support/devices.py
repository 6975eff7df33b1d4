"""Character devices for the tests of the writers (tests/runtime/outputs, tests/runtime/cli)."""
import os
import stat


def null_device(folder):
    """A character device to write to: as root, a null device made in ``folder`` (a writer that
    replaced devices would otherwise replace the machine's /dev/null, as the one before issue 35
    did); else /dev/null, which only root could replace."""
    if os.geteuid() != 0:
        return "/dev/null"
    path = os.path.join(folder, "null")
    os.mknod(path, 0o666 | stat.S_IFCHR, os.stat("/dev/null").st_rdev)
    return path


def is_device(path, before):
    after = os.stat(path)
    return stat.S_ISCHR(after.st_mode) and (after.st_ino, after.st_rdev) == (before.st_ino, before.st_rdev)
