"""The code generation, run in this process (as `zmpkit regenerate` runs it in a child process,
which the mutation tool's coverage does not see): the C and headers of the quick models, every
shared wrapper and the sealed manifest are rendered here byte for byte as generated/ holds them.
(test_regenerate.py proves the same of the whole tree through the CLI, in minutes.)"""
import json
from pathlib import Path

import pytest

from zmpkit.derive.codegen import generate
from zmpkit.derive.codegen.functions import all_specs

GENERATED = Path(__file__).resolve().parents[1] / "generated"
QUICK = ["point_mass", "prismatic", "articulated"]  # 1-5 s each; the bipeds take 20-30 s


@pytest.fixture(scope="module")
def rendered():
    return {name: generate.render_model(next(all_specs([name]))) for name in QUICK}


@pytest.mark.parametrize("name", QUICK)
def test_a_models_c_and_header_are_rendered_as_generated(rendered, name):
    sources, _ = rendered[name]
    assert sorted(sources) == [f"{name}.c", f"{name}.h"]
    for file, text in sources.items():
        assert text == (GENERATED / file).read_text(), f"generated/{file} differs from its rendering here"


def test_the_shared_wrappers_and_the_sealed_manifest_are_rendered_as_generated(rendered):
    manifest = json.loads((GENERATED / "manifest.json").read_text())
    entries = {**manifest["models"], **{name: entry for name, (_, entry) in rendered.items()}}
    assert json.loads(json.dumps(entries)) == manifest["models"]  # the quick models' entries, rederived
    files = {name: (GENERATED / name).read_text() for name in manifest["sources"]}
    files.update({file: text for sources, _ in rendered.values() for file, text in sources.items()})
    shared = generate.render_shared(entries)
    for file, text in shared.items():
        if file != "manifest.json":
            assert text == files[file], f"generated/{file} differs from its rendering here"
    sealed = generate.seal_manifest({**files, **shared})
    assert sealed["manifest.json"] == (GENERATED / "manifest.json").read_text()
