"""Builds of generated/: a stale build is caught at load, setup.py refuses a tree that
disagrees with its manifest, and a non-editable install carries its own manifest and passes
``zmpkit regenerate --check`` on its checkout (what CI runs)."""
import base64
import hashlib
import os
import shutil
import subprocess
import sys
import zipfile

import pytest

from support.regenerate_checkout import BUILD, ROOT, copy_checkout, environment, regenerate

pytestmark = pytest.mark.slow  # builds the runtime (a wheel, an in-place build)

# zmpkit.runtime loaded from a checkout's runtime/ (as an in-place build is), whatever is installed.
LOAD = """
import importlib.util, sys, types
sys.modules['zmpkit'] = zmpkit = types.ModuleType('zmpkit'); zmpkit.__path__ = []
spec = importlib.util.spec_from_file_location('zmpkit.runtime', sys.argv[1] + '/runtime/__init__.py',
                                              submodule_search_locations=[sys.argv[1] + '/runtime'])
runtime = sys.modules['zmpkit.runtime'] = importlib.util.module_from_spec(spec)
spec.loader.exec_module(runtime)
for call in (lambda: runtime.load('articulated'), runtime.library_path):
    try:
        call()
        print('ok')
    except runtime.StaleBuildError as exc:
        print('StaleBuildError:', exc)
"""


def load_in(root):
    proc = subprocess.run([sys.executable, "-P", "-c", LOAD, str(root)], capture_output=True, text=True, cwd=root)
    assert proc.returncode == 0, proc.stderr
    return proc.stdout.splitlines()


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """A checkout built in place by zmpkit regenerate."""
    root = copy_checkout(tmp_path_factory.mktemp("built"), BUILD)
    proc = regenerate(root, build=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "rebuilt the runtime in place" in proc.stdout
    return root


def test_an_in_place_build_reads_the_manifest_beside_it(built):
    link = built / "runtime" / "manifest.json"
    assert link.is_symlink() and os.readlink(link) == os.path.join("..", "generated", "manifest.json")
    assert load_in(built) == ["ok", "ok"]


def test_a_changed_template_without_a_rebuild_is_a_stale_build(built):
    template = built / "derive" / "codegen" / "templates" / "rollout_point_mass.c.jinja"
    original, generated = template.read_text(), (built / "generated").resolve()
    saved = {p.name: p.read_bytes() for p in generated.iterdir()}
    template.write_text(original + "/* a changed rollout */\n")
    try:
        proc = regenerate(built)  # --no-build
        assert proc.returncode == 0, proc.stderr
        assert ", 2 changed)" in proc.stdout  # point_mass_rollout.c and the manifest sealing it
        stale = load_in(built)
        assert len(stale) == 2 and all(line.startswith("StaleBuildError: the compiled runtime ") for line in stale)
        assert "_zmpkit" in stale[0] and "libzmpkit" in stale[1] and "zmpkit regenerate" in stale[0]
    finally:
        template.write_text(original)
        for name, data in saved.items():
            (generated / name).write_bytes(data)
    assert load_in(built) == ["ok", "ok"]


def test_setup_refuses_a_generated_tree_that_disagrees_with_its_manifest(built):
    source = built / "generated" / "articulated_rollout.c"
    original = source.read_bytes()
    source.write_bytes(original.replace(b"zk_real", b"double", 1))
    try:
        proc = subprocess.run([sys.executable, "setup.py", "-q", "build_ext", "--inplace"], cwd=built,
                              capture_output=True, text=True)
        assert proc.returncode != 0
        assert ("error: generated/ does not match generated/manifest.json (articulated_rollout.c differs from its "
                "digest in the manifest): edited by hand or half-written; run zmpkit regenerate") in proc.stderr
    finally:
        source.write_bytes(original)
    assert load_in(built) == ["ok", "ok"]


def test_a_wheel_carries_its_manifest_and_checks_its_checkout(tmp_path):
    """What CI runs: a non-editable install (here a wheel built by pip and unpacked, which is what
    pip install puts in site-packages), then zmpkit regenerate --check on the checkout. The wheel's
    manifest is a copy equal to the checkout's, its RECORD hash is the checkout manifest's, and both
    binaries carry that manifest's digest. (The one C build of this file's tests that pip does:
    ~60 s on the shared machine.)"""
    from zmpkit.runtime import compiled_digest
    root = copy_checkout(tmp_path / "clone", BUILD)
    dist = tmp_path / "dist"
    proc = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(dist), str(root)],
                          capture_output=True, text=True, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    (wheel,) = dist.glob("zmpkit-*.whl")
    site = tmp_path / "site"
    with zipfile.ZipFile(wheel) as zf:
        zf.extractall(site)
        record = zf.read(next(n for n in zf.namelist() if n.endswith(".dist-info/RECORD"))).decode()
    expected = (ROOT / "generated" / "manifest.json").read_bytes()
    assert (root / "generated" / "manifest.json").read_bytes() == expected
    manifest = site / "zmpkit" / "runtime" / "manifest.json"
    assert manifest.is_file() and not manifest.is_symlink() and manifest.read_bytes() == expected
    sha = base64.urlsafe_b64encode(hashlib.sha256(expected).digest()).rstrip(b"=").decode()
    assert f"zmpkit/runtime/manifest.json,sha256={sha},{len(expected)}" in record.splitlines()
    binaries = sorted((site / "zmpkit" / "runtime").glob("*.so"))
    assert {b.name.split(".")[0] for b in binaries} == {"_zmpkit", "libzmpkit"}
    assert {compiled_digest(b) for b in binaries} == {hashlib.sha256(expected).hexdigest()[:16]}
    env = environment(PYTHONPATH=str(site))
    proc = regenerate(root, "--check", env=env, cwd=root)
    assert proc.returncode == 0, proc.stdout + proc.stderr

    shutil.rmtree(root)  # the installed runtime never reads the repository
    code = ("from zmpkit import runtime; print(runtime.__file__); print(runtime.load('prismatic')); "
            "print(runtime.library_path())")
    proc = subprocess.run([sys.executable, "-P", "-c", code], capture_output=True, text=True, env=env, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.splitlines()[0] == str(site / "zmpkit" / "runtime" / "__init__.py")
    assert proc.stdout.splitlines()[1].startswith("<zmpkit model prismatic")
