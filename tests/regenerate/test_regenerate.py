"""zmpkit regenerate: --check describes every difference, two runs are byte-identical, unknown
entries are never deleted silently."""
import pytest

from support.regenerate_checkout import ROOT, copy_checkout, regenerate, tree

pytestmark = pytest.mark.slow  # full re-derivations of every model


@pytest.fixture(scope="module")
def checkout(tmp_path_factory):
    """A copy of the repository's inputs to generation, and its generated/."""
    return copy_checkout(tmp_path_factory.mktemp("repo"))


@pytest.fixture(scope="module")
def regenerated(tmp_path_factory):
    """(checkout, its first full zmpkit regenerate, the tree it wrote) of a fresh copy: one full
    derivation shared by the tests that regenerate the checked-in tree as it is."""
    root = copy_checkout(tmp_path_factory.mktemp("regenerated"))
    proc = regenerate(root)
    return root, proc, tree(root / "generated")


def test_checked_in_generated_is_current(regenerated):
    """A full regenerate of the checkout changes no file: the committed generated/ is what it derives."""
    _, proc, written = regenerated
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert f"  wrote generated/ ({len(written)} files, 0 changed)  " in proc.stdout, proc.stdout
    assert written == tree(ROOT / "generated")


def test_check_describes_every_kind_of_difference(checkout):
    generated = checkout / "generated"
    before = tree(generated)
    edited = before["prismatic.c"].replace(b"casadi_real", b"double", 1)
    (generated / "prismatic.c").write_bytes(edited)
    (generated / "articulated.h").write_bytes(before["articulated.h"].replace(b"\n", b"\r\n"))
    (generated / "stray.c").write_text("int x;\n")
    (generated / "blob.bin").write_bytes(b"\x89PNG\r\n\x1a\n\0\0")
    (generated / "sub").mkdir()
    (generated / "sub" / "notes.txt").write_text("mine\n")
    try:
        proc = regenerate(checkout, "--check")
        assert proc.returncode == 1
        out = proc.stdout
        assert "generated/sub: a directory that zmpkit regenerate does not write" in out
        assert "generated/blob.bin: a binary file zmpkit regenerate does not write" in out
        assert "generated/stray.c: a file zmpkit regenerate does not write" in out
        assert "generated/articulated.h: line endings differ (CR/CRLF where zmpkit regenerate writes LF)" in out
        assert "--- a/generated/prismatic.c\n+++ b/generated/prismatic.c\n@@ " in out  # a unified diff
        removed = next(line for line in out.splitlines() if line.startswith("-") and "double" in line)
        assert "+" + removed[1:].replace("double", "casadi_real", 1) in out.splitlines()
        assert "generated/articulated.c" not in out and "generated/manifest.json" not in out
        assert proc.stderr.splitlines() == [
            "zmpkit regenerate: error: generated/ is out of date (5 entries differ): run zmpkit regenerate"]
        assert (generated / "prismatic.c").read_bytes() == edited  # --check wrote nothing

        # Writing refuses the unknown subdirectory, naming it, and changes nothing.
        proc = regenerate(checkout)
        assert proc.returncode == 2
        assert proc.stderr.splitlines() == [
            "zmpkit regenerate: error: generated/sub (a directory): not written by zmpkit regenerate, which "
            "replaces the whole tree and would delete it; move it out of generated/ first (nothing was changed)"]
        assert (generated / "prismatic.c").read_bytes() == edited and (generated / "sub" / "notes.txt").is_file()

        # Without it, regenerate restores the tree and names each stray file it removes.
        (generated / "sub" / "notes.txt").unlink()
        (generated / "sub").rmdir()
        proc = regenerate(checkout)
        assert proc.returncode == 0, proc.stderr
        assert "removed generated/blob.bin (not generated)" in proc.stdout
        assert "removed generated/stray.c (not generated)" in proc.stdout
        assert tree(generated) == before
    finally:
        for name, data in before.items():
            (generated / name).write_bytes(data)
        for name in ("stray.c", "blob.bin", "sub/notes.txt"):
            (generated / name).unlink(missing_ok=True)
        if (generated / "sub").exists():
            (generated / "sub").rmdir()


def test_two_regenerations_are_byte_identical(regenerated):
    checkout, proc, first = regenerated
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert regenerate(checkout).returncode == 0
    assert tree(checkout / "generated") == first
    assert first == tree(ROOT / "generated")
    assert not any(p.name.startswith(".generated") for p in checkout.iterdir())  # no leftovers


def test_model_option_rederives_one_model(checkout):
    proc = regenerate(checkout, "--model", "prismatic", "--check")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "prismatic" in proc.stdout and "articulated " not in proc.stdout


def test_model_option_refuses_to_keep_a_hand_edited_file(checkout):
    target = checkout / "generated" / "prismatic.c"
    original = target.read_bytes()
    target.write_bytes(original + b"/* edited */\n")
    try:
        proc = regenerate(checkout, "--model", "point_mass")
        assert proc.returncode == 2
        assert proc.stderr.splitlines() == [
            "zmpkit regenerate: error: generated/prismatic.c differs from its digest in the manifest: --model keeps "
            "the other files as they are; run a full zmpkit regenerate (nothing was changed)"]
        assert target.read_bytes() == original + b"/* edited */\n"
    finally:
        target.write_bytes(original)


def test_unknown_model_and_wrong_root(checkout, tmp_path):
    proc = regenerate(checkout, "--model", "hopper")
    assert proc.returncode == 2 and "known models" in proc.stderr
    assert len(proc.stderr.splitlines()) == 1
    proc = regenerate(tmp_path)
    assert proc.returncode == 2 and "not the zmpkit repository root" in proc.stderr


def test_generated_files_carry_the_banner():
    for path in (ROOT / "generated").iterdir():
        head = path.read_text()[:400]
        if path.suffix in (".c", ".h"):
            assert head.startswith("/* DO NOT EDIT. Generated by zmpkit from ")
            assert "Regenerate with: zmpkit regenerate" in head and "Operation counts" in head
        else:
            assert "DO NOT EDIT" in head
