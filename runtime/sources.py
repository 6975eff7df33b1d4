"""generated/ against its manifest: the one comparison that setup.py makes before compiling (it
refuses a hand-edited or half-written tree) and that the runtime makes at load in a checkout (a
generated/ edited after the build raises StaleBuildError). Standard library only: setup.py loads
this file by its path, before the runtime it builds exists.
"""
from __future__ import annotations

from pathlib import Path

MANIFEST = "manifest.json"


def digest(data):
    """sha256 of ``data`` (bytes), 16 hex digits: the manifest's digest of a file and of itself."""
    import hashlib  # here, not at import: import zmpkit.runtime stays numpy and the binding alone

    return hashlib.sha256(data).hexdigest()[:16]


def differences(folder, recorded):
    """What in ``folder`` (a generated/) differs from ``recorded`` (the manifest's ``sources``, file
    name -> digest), one phrase per file in name order; [] when every file matches."""
    folder = Path(folder)
    present = {p.name: p for p in folder.iterdir() if p.name != MANIFEST}
    problems = []
    for name in sorted(set(present) | set(recorded)):
        if name not in recorded:
            problems.append(f"{name} is not in the manifest")
        elif name not in present:
            problems.append(f"{name} is missing")
        elif not present[name].is_file() or digest(present[name].read_bytes()) != recorded[name]:
            problems.append(f"{name} differs from its digest in the manifest")
    return problems
