"""The size of every generated function: operations, arithmetic, trig instructions and trig calls
from the manifest, beside the committed per-model baseline tests/support/op_counts.json that no function
of its model may outgrow (a model with none is reported by tests/codegen/test_op_counts.py, not failed).

Run: python benchmarks/op_counts.py                  (print both)
     python benchmarks/op_counts.py --write NAME...  (take the manifest's counts as the named models'
                                                      baseline: a new model, or after a change that
                                                      shrank some; --write alone: every model's)
"""
import json
import sys
from pathlib import Path

from zmpkit import runtime

BASELINE = Path(__file__).resolve().parents[1] / "tests" / "support" / "op_counts.json"
COUNTS = ("operations", "arithmetic", "trig", "trig_calls")
ABOUT = ("per model, the generated-function sizes none of its functions may exceed (tests/codegen/test_op_counts.py); "
         "a model's baseline is written by python benchmarks/op_counts.py --write NAME")


def main(argv):
    now = {model: {f["symbol"]: {k: f[k] for k in COUNTS} for f in entry["functions"]}
           for model, entry in runtime.manifest()["models"].items()}
    base = json.loads(BASELINE.read_text())["models"] if BASELINE.exists() else {}
    print(f"{'function':42s} " + " ".join(f"{k:>19s}" for k in COUNTS))
    for model in sorted(now):
        for name in sorted(now[model]):
            was = base.get(model, {}).get(name, {})
            print(f"{name:42s} " + " ".join(f"{was.get(k, '-'):>8} -> {now[model][name][k]:<8}" for k in COUNTS))
    if "--write" in argv:
        names = argv[argv.index("--write") + 1:] or sorted(now)
        unknown = [n for n in names if n not in now]
        if unknown:
            sys.exit(f"op_counts: no model {', '.join(unknown)} in the manifest; models: {', '.join(sorted(now))}")
        base.update({n: now[n] for n in names})
        BASELINE.write_text(json.dumps({"about": ABOUT, "models": base}, indent=1, sort_keys=True) + "\n")
        print(f"wrote the baseline of {', '.join(names)} to {BASELINE}")


if __name__ == "__main__":
    main(sys.argv[1:])
