"""The swap of generated/: old or new tree at every instant under kill -9 and Ctrl-C, leftovers
cleaned by the next run, one run at a time, permissions kept, unwritable trees refused."""
import errno
import fcntl
import json
import os
import subprocess
import sys
import time

import pytest

from support.regenerate_checkout import ROOT, copy_checkout, load_regenerate_module, regenerate, tree

# kill -9 and Ctrl-C at every filesystem call, in child processes: hundreds of runs per mutant
# reached; test_regenerate_in_process.py runs swap_in and recover in process for the mutation run.
pytestmark = pytest.mark.no_mutation


class _Loaded:
    """derive/codegen/regenerate.py, loaded on first use, not at collection (mutmut collects this file
    in a tree without derive/ before deselecting it by its no_mutation mark)."""

    def __getattr__(self, name):
        if "module" not in vars(self):
            self.module = load_regenerate_module()
        return getattr(self.module, name)


regen = _Loaded()
OLD = {"a.c": b"old a\n", "b.h": b"old b\n", "manifest.json": b'{"old": 1}\n'}
NEW = {"a.c": b"new a\n", "c.c": b"new c\n", "manifest.json": b'{"new": 1}\n'}  # b.h removed, c.c added
MUTATIONS = ("open", "mkdir", "chmod", "rename", "replace", "unlink", "rmdir")

# Counts every filesystem call of swap_in; at call number KILL_AT sends itself SIGKILL.
HARNESS = """
import errno, os, signal, sys
sys.path.insert(0, {tests!r})
from support.regenerate_checkout import load_regenerate_module
regen = load_regenerate_module()
generated, kill_at, exchange = sys.argv[1], int(sys.argv[2]), sys.argv[3] == "exchange"
calls = [0]
def counted(fn):
    def call(*args, **kwargs):
        calls[0] += 1
        if calls[0] == kill_at:
            os.kill(os.getpid(), signal.SIGKILL)
        return fn(*args, **kwargs)
    return call
def cannot_exchange(a, b):
    raise OSError(errno.EINVAL, "no RENAME_EXCHANGE here")
for name in {mutations!r}:
    setattr(os, name, counted(getattr(os, name)))
regen.exchange = counted(regen.exchange if exchange else cannot_exchange)
regen.swap_in(generated, {new!r})
print(calls[0])
""".format(tests=str(ROOT / "tests"), mutations=MUTATIONS, new=NEW)


def fresh(root):
    generated = root / "generated"
    generated.mkdir(parents=True)
    for name, data in OLD.items():
        (generated / name).write_bytes(data)
    return generated


def leftovers(root):
    return sorted(p.name for p in root.iterdir() if p.name != "generated")


@pytest.mark.parametrize("method", ["exchange", "journal"])
def test_kill_at_every_step_leaves_the_old_or_the_new_tree(tmp_path, method):
    """kill -9 before each filesystem call of the swap (both renames of a two-step swap
    included): generated/ is the old or the new tree; the next run removes what is left."""
    def swap(root, kill_at):
        return subprocess.run([sys.executable, "-c", HARNESS, str(fresh(root)), str(kill_at), method],
                              capture_output=True, text=True)

    proc = swap(tmp_path / "whole", 0)
    assert proc.returncode == 0, proc.stderr
    assert tree(tmp_path / "whole" / "generated") == NEW and leftovers(tmp_path / "whole") == []
    calls = int(proc.stdout)
    outcomes = set()
    for kill_at in range(1, calls + 1):
        root = tmp_path / f"kill{kill_at}"
        proc = swap(root, kill_at)
        assert proc.returncode == -9, proc.stderr
        generated = root / "generated"
        journal = any((p / regen.JOURNAL).is_file() for p in root.glob(".generated-*"))
        if method == "exchange" or not journal:
            assert tree(generated) in (OLD, NEW), f"killed at call {kill_at}: {tree(generated)}"
        regen.recover(root)  # what the next run does first, under the lock
        assert tree(generated) in ((NEW,) if journal else (OLD, NEW)), f"killed at call {kill_at}"
        assert leftovers(root) == [], f"killed at call {kill_at}"
        outcomes.add("new" if tree(generated) == NEW else "old")
    assert outcomes == {"old", "new"}


@pytest.mark.parametrize("exchange", [True, False])
def test_ctrl_c_at_every_step_leaves_the_old_or_the_new_tree(tmp_path, monkeypatch, exchange):
    originals = {name: getattr(os, name) for name in MUTATIONS}
    calls, interrupt_at = [0], [0]

    def counted(fn):
        def call(*args, **kwargs):
            calls[0] += 1
            if calls[0] == interrupt_at[0]:
                raise KeyboardInterrupt
            return fn(*args, **kwargs)
        return call

    def cannot_exchange(a, b):
        raise OSError(errno.EXDEV, "no RENAME_EXCHANGE here")

    monkeypatch.setattr(regen, "exchange", counted(regen.exchange if exchange else cannot_exchange))
    for name, fn in originals.items():
        monkeypatch.setattr(os, name, counted(fn))
    generated = fresh(tmp_path / "whole")
    calls[0] = 0
    regen.swap_in(generated, NEW)
    total = calls[0]
    assert tree(generated) == NEW
    outcomes = set()
    for n in range(1, total + 1):
        root = tmp_path / f"int{n}"
        generated = fresh(root)
        calls[0], interrupt_at[0] = 0, n
        with pytest.raises(KeyboardInterrupt):
            regen.swap_in(generated, NEW)
        interrupt_at[0] = 0
        assert tree(generated) in (OLD, NEW), f"interrupted at call {n}"
        outcomes.add("new" if tree(generated) == NEW else "old")
        regen.recover(root)
        assert tree(generated) in (OLD, NEW) and leftovers(root) == []
    assert outcomes == {"old", "new"}


def test_leftovers_and_the_lock_are_ignored_by_git():
    for name in (".generated-k2j4_x/", ".generated-k2j4_x/manifest.json", ".regenerate.lock"):
        assert subprocess.run(["git", "check-ignore", "-q", name], cwd=ROOT).returncode == 0, name


def test_permissions_of_generated_and_its_files_are_kept(tmp_path):
    generated = fresh(tmp_path)
    os.chmod(generated, 0o751)
    os.chmod(generated / "a.c", 0o640)
    regen.swap_in(generated, NEW)
    assert tree(generated) == NEW
    assert generated.stat().st_mode & 0o7777 == 0o751
    assert (generated / "a.c").stat().st_mode & 0o7777 == 0o640


@pytest.fixture
def checkout(tmp_path):
    return copy_checkout(tmp_path / "repo")


def test_read_only_generated_fails_first_with_one_line(checkout):
    generated = checkout / "generated"
    before = tree(generated)
    os.chmod(generated, 0o555)
    try:
        proc = regenerate(checkout)
    finally:
        os.chmod(generated, 0o755)
    assert proc.returncode == 2
    assert proc.stderr.splitlines() == [
        f"zmpkit regenerate: error: generated/ {generated} is read-only (mode 0555): zmpkit regenerate writes "
        "there; make it writable (nothing was changed)"]
    assert tree(generated) == before and leftovers(checkout) == sorted(p.name for p in checkout.iterdir()
                                                                       if p.name != "generated")


def test_symlinked_generated_and_read_only_checkout_fail_first(checkout, tmp_path, capsys):
    real = tmp_path / "elsewhere"
    (checkout / "generated").rename(real)
    (checkout / "generated").symlink_to(real)
    before = tree(real)
    assert regen.child(str(checkout), ["--no-build"]) == 2
    assert capsys.readouterr().err.splitlines() == [
        f"zmpkit regenerate: error: {checkout / 'generated'} is a symlink (to {real}); zmpkit regenerate "
        "replaces a real directory only: make generated/ a directory"]
    assert tree(real) == before and (checkout / "generated").is_symlink()

    (checkout / "generated").unlink()
    real.rename(checkout / "generated")
    os.chmod(checkout, 0o555)
    try:
        assert regen.child(str(checkout), ["--no-build"]) == 2
    finally:
        os.chmod(checkout, 0o755)
    assert capsys.readouterr().err.splitlines() == [
        f"zmpkit regenerate: error: the checkout {checkout} is read-only (mode 0555): zmpkit regenerate writes "
        "there; make it writable (nothing was changed)"]
    assert tree(checkout / "generated") == before


def test_a_second_regenerate_waits_for_the_first(checkout):
    """While another run holds the lock, regenerate waits and writes nothing; then it runs."""
    target = checkout / "generated" / "point_mass.c"
    original = target.read_bytes()
    target.write_bytes(original + b"/* edited */\n")
    with open(checkout / ".regenerate.lock", "w") as held:
        fcntl.flock(held, fcntl.LOCK_EX)
        cmd = [sys.executable, "-P", "-c", "import sys; from zmpkit.derive.codegen.regenerate import main; "
               "sys.exit(main(sys.argv[1:]))", "--root", str(checkout), "--no-build", "--model", "point_mass"]
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        first = proc.stdout.readline()  # the child flushes each line; today's code prints no such line
        assert "waiting for another zmpkit regenerate" in first, first + proc.stderr.read()
        time.sleep(0.5)
        assert proc.poll() is None and target.read_bytes() == original + b"/* edited */\n"
    out, err = proc.communicate(timeout=300)
    assert proc.returncode == 0, err
    assert target.read_bytes() == original


def test_an_empty_or_partial_journal_is_not_committed_and_the_next_run_removes_it(checkout):
    """Issue 35, defect 4: a run killed after creating .generated-*/.zmpkit-commit but before it was
    written whole (the non-renameat2 path) left a journal that is empty or cut short. The commit
    never began (the journal is whole before the first file moves): the next run keeps the old
    tree, removes that staging directory and succeeds."""
    generated = checkout / "generated"
    before = tree(generated)
    journal = json.dumps(sorted(before)).encode()
    for suffix, planted in (("empty", b""), ("partial", journal[:len(journal) // 2])):
        staging = checkout / f"{regen.STAGING}{suffix}"
        staging.mkdir()
        for name in before:  # a complete staged tree, never committed
            (staging / name).write_bytes(b"staged, never committed\n")
        (staging / regen.JOURNAL).write_bytes(planted)
        assert regen.read_journal(staging) is None
    proc = regenerate(checkout, "--model", "point_mass")
    assert proc.returncode == 0, proc.stderr
    assert tree(generated) == before
    assert not list(checkout.glob(regen.STAGING + "*"))
