"""runtime/outputs.py in process (the CLI tests in test_hardening.py run it in a subprocess, where a
mutation tool cannot see which tests reach it): each refusal of check() in full, and write_all's
temporary files, modes, order and clean-up."""
import os
import tempfile

import pytest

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
