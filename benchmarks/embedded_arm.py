"""Each model on a Cortex-M4F (single-precision FPU): flash and RAM, stack depth and instructions
per call of its controller step and of one closed-loop sample, written into docs/EMBEDDED.md.

    python benchmarks/embedded_arm.py          # prints the tables and rewrites the docs' section

Everything is read from generated/manifest.json (the models, a controller step's ports) and built
with examples/embedded/Makefile's flags (`make -s TARGET=arm flags`, `link-flags`, `qemu-flags`):
- flash, RAM: arm-none-eabi-size of a minimal image linking only the step (or only the rollout),
  less the same image linking neither (examples/embedded/arm/measure.c, -DZK_ONLY=1, 2, 0);
- stack: -fstack-usage with -fcallgraph-info=su, the worst call path from the function through
  the generated C (libm's calls on it, sinf ..., not counted: their stack is not in the .su files),
  and as measured in QEMU (the stack painted, one call, scanned: libm included);
- instructions: measure.c under QEMU with -icount shift=0 (1 ns per instruction), SysTick on the
  processor clock, ticks converted by a calibration loop of known length; the step replayed at
  the rollout's own samples of its first support phase (and checked equal to them), the rollout
  over 1 s of samples. A model without a compiled step (today the leg kinds and the point mass)
  has the closed-loop figures only."""
import json
import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
GENERATED = ROOT / "generated"
EXAMPLE = ROOT / "examples" / "embedded"
MEASURE = EXAMPLE / "arm" / "measure.c"
DOC = ROOT / "docs" / "EMBEDDED.md"
BEGIN, END = "<!-- embedded_arm.py: begin -->", "<!-- embedded_arm.py: end -->"


def manifest():
    return json.loads((GENERATED / "manifest.json").read_text())


def make(target):
    out = subprocess.run(["make", "-s", "-C", str(EXAMPLE), "TARGET=arm", f"GENERATED={GENERATED}", target],
                         capture_output=True, text=True, check=True).stdout
    return out.split()


def step_macros(name, layout):
    """-D flags for measure.c: the controller step's ports from a record row, and the check that
    its outputs the record holds too are the record's; none when the model has no step."""
    step = layout.get("controller")
    if not step:
        return []
    record = {c["name"]: c for c in layout["record"]}
    column = f"ZK_{name.upper()}_REC_"
    missing = [p["name"] for p in step["inputs"] if p["name"] not in record]
    if missing:
        sys.exit(f"embedded_arm.py: {name}'s controller step reads {', '.join(missing)}, which its record lacks")
    args = [f"row + {column}{p['name'].upper()}" for p in step["inputs"]]
    args += [f"out + {p['offset']}" for p in step["outputs"]]
    same = [f"memcmp(out + {p['offset']}, row + {column}{p['name'].upper()}, {p['size']} * sizeof(zk_real))"
            for p in step["outputs"] if p["name"] in record and record[p["name"]]["size"] == p["size"]]
    return [f"-DZK_STEP_ARGS(row, out)={', '.join(args)}", f"-DZK_STEP_DIFFERS(row, out)=({' || '.join(same) or '0'})"]


def build(name, layout, out, only=None):
    """measure.c with the model's NAME.c and NAME_rollout.c, linked for the mps2-an386: its ELF."""
    elf = out / f"measure_{name}_{'all' if only is None else only}.elf"
    defines = [f"-DZK_MODEL={name}", f"-DZK_MODEL_UPPER={name.upper()}", f'-DZK_MODEL_HEADER="{name}_rollout.h"']
    defines += step_macros(name, layout) + ([] if only is None else [f"-DZK_ONLY={only}"])
    cmd = [*make("flags"), f"-I{GENERATED}", *defines, "-o", str(elf), str(MEASURE), str(GENERATED / f"{name}.c"),
           str(GENERATED / f"{name}_rollout.c"), *make("link-flags"), "-lm"]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode:
        sys.exit(f"embedded_arm.py: building {elf.name} failed:\n{proc.stderr}")
    return elf


def size(elf):
    """(flash, RAM) of an image in bytes: text + data, data + bss (arm-none-eabi-size)."""
    text, data, bss = map(int, subprocess.run(["arm-none-eabi-size", str(elf)], capture_output=True, text=True,
                                              check=True).stdout.splitlines()[1].split()[:3])
    return text + data, data + bss


def call_graph(name, out):
    """{function: (own stack bytes, [callees])} of NAME.c and NAME_rollout.c, from GCC's
    -fcallgraph-info=su (the functions of other files, libm's, are callees without a node)."""
    graph = {}
    for source in (GENERATED / f"{name}.c", GENERATED / f"{name}_rollout.c"):
        obj = out / f"{source.stem}.o"
        subprocess.run([*make("flags"), f"-I{GENERATED}", "-fstack-usage", "-fcallgraph-info=su", "-c", str(source),
                        "-o", str(obj)], check=True, cwd=out)
        text = obj.with_suffix(".ci").read_text()
        for title, label in re.findall(r'node: \{ title: "([^"]+)" label: "([^"]*)"', text):
            found = re.search(r"(\d+) bytes \(static\)", label)
            if found:
                graph[title] = (int(found.group(1)), graph.get(title, (0, []))[1])
        for src, dst in re.findall(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"', text):
            graph.setdefault(src, (0, []))[1].append(dst)
    return graph


def worst_path(graph, root, seen=()):
    """(bytes, path) of the deepest call path from root through the graph's functions."""
    if root not in graph or root in seen:
        return 0, [root]
    own, callees = graph[root]
    deepest = max((worst_path(graph, c, seen + (root,)) for c in callees if c in graph), default=(0, []))
    return own + deepest[0], [root] + deepest[1]


def run(elf):
    """{key: [numbers]} of measure.c's lines, run in QEMU with -icount shift=0."""
    proc = subprocess.run([*make("qemu-flags"), "-icount", "shift=0", "-semihosting-config", "enable=on,target=native",
                           "-kernel", str(elf)], capture_output=True, text=True, timeout=600)
    if proc.returncode:
        sys.exit(f"embedded_arm.py: {elf.name} failed in QEMU ({proc.returncode}): {proc.stderr}")
    return {line.split()[0]: [int(x) for x in line.split()[1:]] for line in proc.stdout.splitlines()}


def measure(name, layout, out):
    """The figures of one model: the closed loop's, and its step's if it has one."""
    base = size(build(name, layout, out, 0))
    got = run(build(name, layout, out))
    per_tick = got["calibration"][0] / got["calibration"][1]
    graph = call_graph(name, out)
    rows, rollout_ticks, _ = got["rollout"]
    parts = {"closed loop (one sample)": dict(
        image=size(build(name, layout, out, 2)), stack=worst_path(graph, f"{name}_rollout"),
        per_call=rollout_ticks * per_tick / rows, most=None, measured_stack=None, calls=rows, differ=None)}
    if "step" in got:
        calls, total, most, differ = got["step"]
        parts["controller step"] = dict(
            image=size(build(name, layout, out, 1)), stack=worst_path(graph, f"{name}_controller_step"),
            per_call=total * per_tick / calls, most=most * per_tick, measured_stack=got["stack"][0], calls=calls,
            differ=differ)
    return base, per_tick, parts


def table(name, base, per_tick, parts):
    lines = [f"#### `{name}`", "",
             "| part | flash [B] | RAM [B] | stack, worst path [B] | stack, measured [B] | instructions per call |",
             "|---|---|---|---|---|---|"]
    for part, p in parts.items():
        flash, ram = p["image"][0] - base[0], p["image"][1] - base[1]
        measured = "-" if p["measured_stack"] is None else str(p["measured_stack"])
        count = f"{p['per_call']:,.0f}" + ("" if p["most"] is None else f" (most {p['most']:,.0f})")
        lines.append(f"| {part} | {flash:,} | {ram:,} | {p['stack'][0]:,} | {measured} | {count} |")
    lines.append("")
    for part, p in parts.items():
        path = " -> ".join(f"`{f.split(':')[-1]}`" for f in p["stack"][1])  # a static function is file:name
        lines.append(f"- {part}, worst path: {path}")
        if p["differ"] is not None:
            lines.append(f"- {part}: {p['calls']} calls at the rollout's samples of the first support phase, "
                         f"{p['differ']} of them different from the rollout's outputs")
    lines.append("")
    return lines


def main():
    models = manifest()["models"]
    lines = [BEGIN, "", f"Measured by `python benchmarks/embedded_arm.py` ({make('flags')[0]}, "
             f"{' '.join(make('flags')[1:])}; QEMU mps2-an386, -icount shift=0). Flash and RAM are the "
             "image's growth over the same image without the part (its static data; RAM excludes the stack, "
             "in its own columns); the closed loop is NAME_rollout, controller and plant (RK4), per sample.", ""]
    with tempfile.TemporaryDirectory() as tmp:
        for name in sorted(models):
            if not models[name]["rollout"]:
                continue
            base, per_tick, parts = measure(name, models[name]["rollout"], Path(tmp))
            lines += table(name, base, per_tick, parts)
            print("\n".join(table(name, base, per_tick, parts)), flush=True)
    lines.append(END)
    doc = DOC.read_text()
    if BEGIN in doc:
        doc = doc[:doc.index(BEGIN)] + "\n".join(lines) + doc[doc.index(END) + len(END):]
    else:
        doc = doc.rstrip("\n") + "\n\n## On a Cortex-M4F\n\n" + "\n".join(lines) + "\n"
    DOC.write_text(doc)


if __name__ == "__main__":
    main()
