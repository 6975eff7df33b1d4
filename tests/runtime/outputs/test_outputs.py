"""runtime/outputs.py in process (the CLI tests in test_hardening.py run it in a subprocess, where a
mutation tool cannot see which tests reach it): each refusal of check() in full, and write_all's
temporary files, modes, order and clean-up."""
import os
import shutil
import socket
import stat
import tempfile
import threading

import pytest

from support.devices import is_device, null_device
from zmpkit.runtime import outputs


def test_check_refuses_each_bad_output_in_one_line_naming_its_flag(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "dir.png").mkdir()
    cases = [
        ({"--csv": ("", ())}, "--csv: give a file name, got an empty one"),
        ({"--plot": ("walk", (".png",))}, "--plot walk: the file name must end in .png"),
        ({"--plot": ("walk.svg", (".png", ".pdf"))}, "--plot walk.svg: the file name must end in .png or .pdf"),
        ({"--plot": ("dir.png", (".png",))}, "--plot dir.png: is a directory; give a file name"),
        ({"--csv": ("no/such/walk.csv", ())}, f"--csv no/such/walk.csv: the directory {tmp_path / 'no' / 'such'} does "
                                              "not exist"),
        ({"--csv": ("walk.csv", ()), "--plot": ("./walk.csv", ())},
         "--plot and --csv name the same file ./walk.csv: give each its own"),
    ]
    for outputs_, says in cases:
        with pytest.raises(ValueError) as error:
            outputs.check(outputs_)
        assert str(error.value) == says
    outputs.check({"--plot": ("WALK.PNG", (".png",)), "--csv": ("walk.csv", ()), "-o": ("m.xml", (".xml",))})
    assert sorted(p.name for p in tmp_path.iterdir()) == ["dir.png"]  # its probes removed, nothing written


def test_check_refuses_a_directory_it_cannot_write_in(tmp_path, monkeypatch):
    def refused(**_):
        raise PermissionError(13, "Permission denied")
    monkeypatch.setattr(tempfile, "mkstemp", refused)
    with pytest.raises(ValueError) as error:
        outputs.check({"--csv": (str(tmp_path / "walk.csv"), ())})
    assert str(error.value) == f"--csv {tmp_path / 'walk.csv'}: cannot write in {tmp_path} (Permission denied)"


def test_checks_probe_is_a_hidden_file_named_for_zmpkit_in_the_targets_directory_and_removed(tmp_path, monkeypatch):
    """The write probe is .zmpkit-probe-XXXX beside the target: hidden, and named for what made it
    should a kill between its creation and removal leave it behind."""
    made, mkstemp = [], tempfile.mkstemp

    def recorded(**kwargs):
        fd, path = mkstemp(**kwargs)
        made.append(path)
        return fd, path
    monkeypatch.setattr(tempfile, "mkstemp", recorded)
    outputs.check({"--csv": (str(tmp_path / "walk.csv"), ())})
    (probe,) = made
    assert os.path.dirname(probe) == str(tmp_path) and os.path.basename(probe).startswith(".zmpkit-probe-")
    assert not os.path.exists(probe)


def test_write_all_writes_each_to_a_fresh_file_beside_it_then_renames_them_in_order(tmp_path):
    """Each write gets a new file in its target's directory, named after it (.NAME.XXXX.SUFFIX),
    private until written; the targets appear only after every write succeeded, and are then
    announced in order. A failing write leaves no temporary file and no target."""
    seen, said = [], []

    def write(text):
        def to(path):
            seen.append((path, [p.name for p in tmp_path.iterdir()]))
            with open(path, "w") as fh:
                fh.write(text)
        return to

    outputs.write_all([(tmp_path / "a.csv", write("a")), (str(tmp_path / "b.png"), write("b"))], say=said.append)
    (first, before_a), (second, before_b) = seen
    assert os.path.dirname(first) == str(tmp_path) and os.path.basename(first).startswith(".a.csv.")
    assert first.endswith(".csv") and second.endswith(".png") and os.path.basename(second).startswith(".b.png.")
    assert "a.csv" not in before_b and "b.png" not in before_b  # nothing renamed before every write is done
    assert (tmp_path / "a.csv").read_text() == "a" and (tmp_path / "b.png").read_text() == "b"
    assert said == [f"wrote {tmp_path / 'a.csv'}", f"wrote {tmp_path / 'b.png'}"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.csv", "b.png"]

    def fails(path):
        raise KeyboardInterrupt
    with pytest.raises(KeyboardInterrupt):
        outputs.write_all([(tmp_path / "c.csv", write("c")), (tmp_path / "d.csv", fails)], say=said.append)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.csv", "b.png"] and len(said) == 2


# --- issue 35: devices and FIFOs, read-only targets, symlink loops, an interrupted swap ----------

def quiet(items):
    said = []
    outputs.write_all(items, say=said.append)
    return said


def text(data):
    def write(path):
        with open(path, "w") as fh:
            fh.write(data)
    return write


def test_a_character_device_is_written_as_a_stream_never_replaced(tmp_path, monkeypatch):
    """A device stays the device it was (the writer used to rename its temporary file over it, as
    root); its private temporary file is made in the temp folder and removed."""
    (tmp_path / "tmp").mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path / "tmp"))
    device = null_device(tmp_path)
    before = os.stat(device)
    outputs.check({"--csv": (device, ())})
    assert quiet([(device, text("t,x\n0,1\n"))]) == [f"wrote {device}"]
    assert is_device(device, before) and list((tmp_path / "tmp").iterdir()) == []


def test_a_fifo_is_written_as_a_stream_and_a_link_to_it_kept(tmp_path):
    fifo = tmp_path / "walk.csv"
    os.mkfifo(fifo)
    (tmp_path / "link.csv").symlink_to(fifo)
    for target in (fifo, tmp_path / "link.csv"):
        got = []
        reader = threading.Thread(target=lambda: got.append(open(fifo).read()))
        reader.start()
        assert quiet([(target, text("t,x\n0,1\n"))]) == [f"wrote {target}"]
        reader.join(10)
        assert got == ["t,x\n0,1\n"] and stat.S_ISFIFO(os.stat(fifo).st_mode)
    assert (tmp_path / "link.csv").is_symlink() and sorted(p.name for p in tmp_path.iterdir()) == ["link.csv",
                                                                                                    "walk.csv"]


def test_a_socket_or_a_block_device_is_refused_in_one_line(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # a short relative name: a unix socket's path is at most 107 bytes
    with socket.socket(socket.AF_UNIX) as sock:
        sock.bind("walk.csv")
        with pytest.raises(ValueError) as error:
            outputs.check({"--csv": ("walk.csv", ())})
        assert str(error.value) == "--csv walk.csv: is a socket; give a regular file, a character device or a FIFO"
        with pytest.raises(ValueError, match="walk.csv: is a socket"):
            quiet([("walk.csv", text("x"))])
    if os.geteuid() == 0:  # mknod of a block device needs root
        os.mknod("disk.csv", 0o600 | stat.S_IFBLK, os.makedev(7, 200))
        with pytest.raises(ValueError) as error:
            outputs.check({"--csv": ("disk.csv", ())})
        assert str(error.value) == "--csv disk.csv: is a block device; give a regular file, a character device or a FIFO"


def test_a_read_only_target_or_folder_is_refused_even_for_root(tmp_path):
    """As zmpkit regenerate refuses: by the mode bits (root passes access(2)), the file untouched."""
    ro = tmp_path / "ro.csv"
    ro.write_text("keep")
    ro.chmod(0o444)
    folder = tmp_path / "ro"
    folder.mkdir()
    try:
        folder.chmod(0o555)
        with pytest.raises(ValueError) as error:
            outputs.check({"--csv": (str(ro), ())})
        assert str(error.value) == f"--csv {ro}: is read-only (mode 0444); make it writable or give another name"
        with pytest.raises(ValueError) as error:
            outputs.check({"--plot": (str(folder / "walk.png"), (".png",))})
        assert str(error.value) == f"--plot {folder / 'walk.png'}: the directory {folder} is read-only (mode 0555)"
        for target in (ro, folder / "walk.png"):  # a Python caller of write_all is refused alike
            with pytest.raises(ValueError, match="is read-only"):
                quiet([(target, text("new"))])
        assert ro.read_text() == "keep" and list(folder.iterdir()) == []
    finally:
        folder.chmod(0o755)


def test_a_symlink_loop_is_refused_in_one_line(tmp_path):
    (tmp_path / "loop.csv").symlink_to(tmp_path / "loop.csv")
    with pytest.raises(ValueError) as error:
        outputs.check({"--csv": (str(tmp_path / "loop.csv"), ())})
    assert str(error.value) == f"--csv {tmp_path / 'loop.csv'}: symlink loop; give a file name that resolves"


def test_a_hard_link_names_the_same_file(tmp_path):
    (tmp_path / "a.csv").write_text("x")
    os.link(tmp_path / "a.csv", tmp_path / "b.csv")
    with pytest.raises(ValueError) as error:
        outputs.check({"--csv": (str(tmp_path / "a.csv"), ()), "--log": (str(tmp_path / "b.csv"), ())})
    assert str(error.value) == f"--log and --csv name the same file {tmp_path / 'b.csv'}: give each its own"


def three_outputs(tmp_path):
    """Two existing targets and a new one, and what the folder holds before."""
    (tmp_path / "a.csv").write_text("old a")
    (tmp_path / "b.png").write_text("old b")
    items = [(tmp_path / "a.csv", text("new a")), (tmp_path / "b.png", text("new b")),
             (tmp_path / "c.gif", text("new c"))]
    return items, sorted(p.name for p in tmp_path.iterdir())


def interrupt_at(monkeypatch, target, exc=KeyboardInterrupt):
    """os.replace raising ``exc`` when it first renames onto ``target``."""
    replace, raised = os.replace, []

    def replaced(src, dst):
        if os.fspath(dst) == os.fspath(target) and not raised:
            raised.append(dst)
            raise exc()
        return replace(src, dst)
    monkeypatch.setattr(os, "replace", replaced)


@pytest.mark.parametrize("at", ["b.png", "c.gif"])
def test_ctrl_c_during_the_swap_puts_back_the_targets_already_replaced(tmp_path, monkeypatch, at):
    """Ctrl-C between the renames: every target is as it was (the new one absent), no temporary
    file or backup is left, and the interrupt carries no message: "no output was written" is true."""
    items, before = three_outputs(tmp_path)
    interrupt_at(monkeypatch, tmp_path / at)
    with pytest.raises(KeyboardInterrupt) as error:
        quiet(items)
    assert str(error.value) == ""
    assert sorted(p.name for p in tmp_path.iterdir()) == before
    assert (tmp_path / "a.csv").read_text() == "old a" and (tmp_path / "b.png").read_text() == "old b"


def test_a_failing_rename_puts_back_the_targets_already_replaced(tmp_path, monkeypatch):
    items, before = three_outputs(tmp_path)
    interrupt_at(monkeypatch, tmp_path / "c.gif", exc=lambda: OSError(16, "Device or resource busy"))
    with pytest.raises(OSError, match="Device or resource busy"):
        quiet(items)
    assert sorted(p.name for p in tmp_path.iterdir()) == before
    assert (tmp_path / "a.csv").read_text() == "old a" and (tmp_path / "b.png").read_text() == "old b"


def test_what_cannot_be_put_back_is_named_with_its_backup(tmp_path, monkeypatch):
    """If a target cannot be put back, the interrupt says which file is new and where its old
    content is: the message is true either way."""
    items, _ = three_outputs(tmp_path)
    replace = os.replace

    def replaced(src, dst):
        if os.fspath(dst) == str(tmp_path / "c.gif"):
            raise KeyboardInterrupt
        if os.fspath(src).endswith(".old") and os.fspath(dst) == str(tmp_path / "a.csv"):
            raise PermissionError(1, "Operation not permitted")
        return replace(src, dst)
    monkeypatch.setattr(os, "replace", replaced)
    with pytest.raises(KeyboardInterrupt) as error:
        quiet(items)
    (backup,) = [p for p in tmp_path.iterdir() if p.name.endswith(".old")]
    assert str(error.value) == (f"wrote {tmp_path / 'a.csv'} (the old one is {backup}) before it stopped; every "
                                "other output is as it was")
    assert (tmp_path / "a.csv").read_text() == "new a" and backup.read_text() == "old a"
    assert (tmp_path / "b.png").read_text() == "old b" and not (tmp_path / "c.gif").exists()


def test_a_stream_stopped_halfway_is_named_and_the_files_put_back(tmp_path, monkeypatch):
    """Streams are fed after the renames; a Ctrl-C while feeding one puts the files back and says
    the stream got part of its output."""
    (tmp_path / "dev").mkdir()
    device = null_device(tmp_path / "dev")
    items, before = three_outputs(tmp_path)

    def stopped(src, dst, *args):
        dst.write(src.read(3))
        raise KeyboardInterrupt
    monkeypatch.setattr(shutil, "copyfileobj", stopped)
    with pytest.raises(KeyboardInterrupt) as error:
        quiet(items + [(device, text("t,x\n"))])
    assert str(error.value) == f"wrote {device} (in part) before it stopped; every other output is as it was"
    assert sorted(p.name for p in tmp_path.iterdir()) == before
    assert (tmp_path / "a.csv").read_text() == "old a" and (tmp_path / "b.png").read_text() == "old b"


def test_the_public_writers_go_through_outputs(tmp_path):
    """A Python caller of the figures, the sweep's CSV and the MuJoCo plot gets the CLI's
    guarantees: a device is streamed, a read-only file refused and left as it was."""
    import numpy as np

    from zmpkit.runtime import mujoco, plots, sweeps, walk
    ro = tmp_path / "ro.png"
    ro.write_text("keep")
    ro.chmod(0o444)
    t = np.linspace(0, 1, 5)
    walked = walk.simulate("articulated", steps=1)
    run = walk.Rollout("articulated", {**walked.columns, "cop": walked.delta}, None, {**walked.options, "engine": "mujoco"})
    writers = [lambda path: plots.figure3((t, t, t), (t, t), path=path),
               lambda path: sweeps.write_csv({"steps": [1, 2], "event": ["none", "fall"]}, path),
               lambda path: mujoco.plot_cop(run, path)]
    device = null_device(tmp_path)
    before = os.stat(device)
    for write in writers:
        with pytest.raises(ValueError, match="is read-only"):
            write(ro)
        write(device)
        write(tmp_path / "new.png")
        assert (tmp_path / "new.png").stat().st_size > 0
    assert ro.read_text() == "keep" and is_device(device, before)
