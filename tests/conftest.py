"""Shared by every test folder: tests/ on sys.path (so ``support`` imports from any depth, also in
the subprocesses that name it), the mutation tooling kept out of collection, the session fixtures."""
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
# tests/mutation holds the mutation campaign's tooling (run by hand, docs/MUTATION.md), not tests;
# its ledger's tests (test_ledger.py) are collected.
collect_ignore = ["mutation/mutation.py", "mutation/mutation_probe.py", "mutation/hooks"]


@pytest.fixture(scope="session")
def articulated():
    from zmpkit import derive
    return derive.model("articulated")


@pytest.fixture(scope="session")
def prismatic():
    from zmpkit import derive
    return derive.model("prismatic")


@pytest.fixture(scope="session")
def pm():
    from zmpkit import derive
    return derive.point_mass()
