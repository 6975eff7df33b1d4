"""The size of every generated function: operations, arithmetic, trig instructions and trig calls
from the manifest, beside the committed baseline tests/support/op_counts.json that no function may outgrow.

Run: python benchmarks/op_counts.py            (print both)
     python benchmarks/op_counts.py --write    (take the manifest's counts as the new baseline:
                                                for new functions, or after a change that shrank some)
"""
import json
import sys
from pathlib import Path

from zmpkit import runtime

BASELINE = Path(__file__).resolve().parents[1] / "tests" / "op_counts.json"
COUNTS = ("operations", "arithmetic", "trig", "trig_calls")


def main(argv):
    now = {f["symbol"]: {k: f[k] for k in COUNTS}
           for entry in runtime.manifest()["models"].values() for f in entry["functions"]}
    base = json.loads(BASELINE.read_text())["functions"] if BASELINE.exists() else {}
    print(f"{'function':42s} " + " ".join(f"{k:>19s}" for k in COUNTS))
    for name in sorted(now):
        cells = [f"{base.get(name, {}).get(k, '-'):>8} -> {now[name][k]:<8}" for k in COUNTS]
        print(f"{name:42s} " + " ".join(cells))
    if "--write" in argv:
        BASELINE.write_text(json.dumps({"about": "generated-function sizes no function may exceed "
                                        "(tests/codegen/test_op_counts.py); rewrite with python benchmarks/op_counts.py --write",
                                        "functions": now}, indent=1, sort_keys=True) + "\n")
        print(f"wrote {BASELINE}")


if __name__ == "__main__":
    main(sys.argv[1:])
