"""The checkout the tests run on: its root and generated/ (never the installed package's copy, so a
non-editable install tests the checkout's tree, as CI does)."""
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
GENERATED = ROOT / "generated"
README = ROOT / "README.md"
