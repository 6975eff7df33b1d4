"""The derivation, run here, reproduces what generated/manifest.json records of every model: each
function's name, doc, equations, ports and derivation digest (the hash of its exact SymPy
expressions), and the coordinates, parameters, gait and joint chain. `zmpkit regenerate --check`
proves the same with CasADi and the C (tests/regenerate/test_regenerate.py, minutes); this is its fast part, so
that a change to derive/ that alters any derived expression or any description fails in seconds."""
import json

import pytest

from zmpkit import runtime
from zmpkit.derive.codegen.functions import model_spec

MANIFEST = runtime.manifest()["models"]


def plain(value):
    """As JSON holds it (tuples become lists)."""
    return json.loads(json.dumps(value))


@pytest.fixture(scope="module", params=sorted(MANIFEST))
def derived(request):
    return model_spec(request.param), MANIFEST[request.param]


def test_every_function_is_derived_as_generated(derived):
    """Each model's functions derive with the names, docs, equation labels, port sizes and digests the manifest
    records."""
    spec, entry = derived
    ours = [(f.name, f.doc, f.equations, [(p.name, p.size) for p in f.inputs], [(p.name, p.size) for p in f.outputs],
             f.digest) for f in spec.functions]
    recorded = [(f["symbol"], f["doc"], f["equations"], [(p["name"], p["size"]) for p in f["inputs"]],
                 [(p["name"], p["size"]) for p in f["outputs"]], f["derivation"]) for f in entry["functions"]]
    assert ours == recorded
    assert all(isinstance(f.doc, str) and f.doc and f.equations for f in spec.functions)


def test_the_declaration_is_described_as_generated(derived):
    """Each declaration's section, coordinates, parameters, gait, MJCF and rollout kind are recorded in the manifest as
    declared."""
    spec, entry = derived
    assert spec.section == entry["section"]
    assert plain([[n, u, list(lim) if lim else None, note, force] for n, u, lim, note, force in spec.coordinates]) == \
        [[c["name"], c["unit"], c["limits"], c["note"], c["force"]] for c in entry["coordinates"]]
    assert plain([list(p) for p in spec.parameters]) == \
        [[p["name"], p["unit"], p["value"], p["note"], p["bound"]] for p in entry["parameters"]]
    assert plain(spec.gait) == entry["gait"]
    assert plain(spec.mjcf) == entry["mjcf"]
    assert spec.rollout == ((entry["rollout"] or {}).get("kind"))
