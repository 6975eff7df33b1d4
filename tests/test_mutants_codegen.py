"""The code generation, run in this process (as `zmpkit regenerate` runs it in a child process,
which the mutation tool's coverage does not see): the C and headers of the quick models, every
shared wrapper and the sealed manifest are rendered here byte for byte as generated/ holds them.
(test_regenerate.py proves the same of the whole tree through the CLI, in minutes.) One test, not
one per model: mutmut runs, for a mutant, the tests that first called its function, and a shared
fixture is called by the first test only."""
import json
from pathlib import Path

from zmpkit.derive.codegen import generate
from zmpkit.derive.codegen.functions import all_specs

GENERATED = Path(__file__).resolve().parents[1] / "generated"
QUICK = ["point_mass", "prismatic", "articulated"]  # 1-5 s each; the bipeds take 20-30 s


def test_the_quick_models_shared_wrappers_and_manifest_are_rendered_as_generated():
    manifest = json.loads((GENERATED / "manifest.json").read_text())
    files = {name: (GENERATED / name).read_text() for name in manifest["sources"]}
    entries = dict(manifest["models"])
    for name in QUICK:
        sources, entries[name] = generate.render_model(next(all_specs([name])))
        assert sorted(sources) == [f"{name}.c", f"{name}.h"]
        for file, text in sources.items():
            assert text == files[file], f"generated/{file} differs from its rendering here"
    assert json.loads(json.dumps(entries)) == manifest["models"]  # the quick models' entries, rederived
    shared = generate.render_shared(entries)
    for file, text in shared.items():
        if file != "manifest.json":
            assert text == files[file], f"generated/{file} differs from its rendering here"
    assert generate.seal_manifest({**files, **shared})["manifest.json"] == (GENERATED / "manifest.json").read_text()
