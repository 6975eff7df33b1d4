"""zmpkit against the tools a researcher would use instead, side by side in one run.

Run: pip install -e ".[bench]" && python benchmarks/peers.py [--n 1000000] [--runs 3]

A batch of n points for the articulated leg's zmp, inverse and forward dynamics, each peer
checked first to compute the same values as zmpkit (to 1e-9, relative to max(1, |value|)),
then timed: in each of --runs runs, the best of 7 interleaved rounds; medians over the runs
are reported. Ratios are peer time / zmpkit time, taken within each run: above 1, zmpkit is
faster. A last table gives the figures issue 11 sets goals for (SymForce and numba over zmpkit,
zmpkit over the faster plain C loop, one call from Python).
- zmpkit: the runtime's batch call from Python (numpy in, numpy out, finiteness checked)
- C loop over _eval: a C loop calling zmpkit's typed NAME_FN_eval (gcc -O2, as setup.py)
- C loop, CasADi conv.: a C loop over zmpkit's CasADi-convention function, no checks
- SymForce: C++ that SymForce generates from the derived SymPy expressions (g++ -O2), in a loop
- numba: @njit loop over the same compact closed form zmpkit generates from
- pydy: its generated ODE right-hand side (cython) of a KanesMethod model (forward dynamics)
- Pinocchio: rnea / aba of a 2-joint planar chain (inverse / forward dynamics)
pydy and Pinocchio are called point by point from Python (what their APIs offer): they are
timed on a subset of the points and reported per point.
"""
from __future__ import annotations

import argparse
import ctypes
import subprocess
import sys
import tempfile
import timeit
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(Path(__file__).resolve().parent))
MODEL = "articulated"
FUNCTIONS = ("zmp", "inverse_dynamics", "forward_dynamics")
TOLERANCE = 1e-9
SUBSET = 20_000  # points for the peers called point by point from Python


def best(fn, repeat=5):
    return min(timeit.repeat(fn, number=1, repeat=repeat))


def agree(got, want):
    got, want = np.asarray(got, dtype=float).reshape(want.shape), np.asarray(want)
    return float(np.max(np.abs(got - want) / np.maximum(1.0, np.abs(want))))


def sample(entry, n, rng):
    """Inputs of a manifest function (p excluded) at n points: angles in the leg's working
    range, everything else uniform in [-1, 1]."""
    out = []
    for port in entry["inputs"][:-1]:
        if port["name"] == "q":
            out.append(np.column_stack([rng.uniform(0.1, 0.9, n), rng.uniform(-0.9, -0.1, n)]))
        else:
            out.append(rng.uniform(-1.0, 1.0, (n, port["size"])))
    return out


# -- peers ---------------------------------------------------------------------------------
def plain_c(entries, tmp, typed):
    """{name: fn(args, p) -> output}: a C loop over the generated function, nothing else:
    the typed NAME_FN_eval (``typed``, which checks finiteness) or the CasADi convention."""
    loops = []
    for e in entries:
        sym = e["symbol"]
        n_in, size = len(e["inputs"]), e["outputs"][0]["size"]
        params = ", ".join(f"const double* in{i}" for i in range(n_in))
        offsets = [f"in{i} + k * {p['size'] if i < n_in - 1 else 0}" for i, p in enumerate(e["inputs"])]
        if typed:
            body = f"{sym}_eval({', '.join(offsets)}, out + k * {size});"
            setup = ""
        else:
            body = " ".join(f"arg[{i}] = {o};" for i, o in enumerate(offsets))
            body += f" res[0] = out + k * {size}; {sym}(arg, res, iw, w, 0);"
            setup = (f"casadi_int iw[{sym}_SZ_IW + 1]; double w[{sym}_SZ_W + 1]; "
                     f"const double* arg[{sym}_SZ_ARG]; double* res[{sym}_SZ_RES];")
        loops.append(f"""
void run_{sym}(long n, {params}, double* out) {{
  {setup} long k;
  for (k = 0; k < n; ++k) {{ {body} }}
}}""")
    src = Path(tmp, f"plain_{typed}.c")
    src.write_text(f'#include "{MODEL}.h"\n' + "\n".join(loops) + "\n")
    lib = Path(tmp, f"libplain_{typed}.so")
    subprocess.run(["gcc", "-std=c99", "-O2", "-shared", "-fPIC", "-I", str(ROOT / "generated"), "-o", str(lib),
                    str(src), str(ROOT / "generated" / f"{MODEL}.c"), "-lm"], check=True)
    return _ctypes_runners(ctypes.CDLL(str(lib)), entries, lambda e: f"run_{e['symbol']}")


def _ctypes_runners(cdll, entries, name_of):
    runners = {}
    for e in entries:
        fn = getattr(cdll, name_of(e))
        size = e["outputs"][0]["size"]

        def run(args, p, fn=fn, size=size):
            n = len(args[0])
            out = np.empty((n, size))
            ptrs = [np.ascontiguousarray(a).ctypes.data_as(ctypes.c_void_p) for a in (*args, p)]
            fn(ctypes.c_long(n), *ptrs, out.ctypes.data_as(ctypes.c_void_p))
            return out
        runners[e["name"]] = run
    return runners


def symforce_cpp(entries, specs, tmp):
    """{name: fn}: SymForce's C++ of the derived expressions, called in a C++ loop."""
    import casadi
    import symforce
    symforce.set_symbolic_api("sympy")
    symforce.set_epsilon_to_number()  # the expressions use no epsilon; this only silences a warning
    from symforce import codegen
    import symforce.symbolic as sf
    from symforce.values import Values

    loops, includes = [], []
    for e in entries:
        spec = specs[e["symbol"]]
        ports = spec.inputs

        inputs = Values(**{f"in{i}": sf.Matrix(port.size, 1, list(port.symbols)) for i, port in enumerate(ports)})
        outputs = Values(res=sf.Matrix(spec.outputs[0].size, 1, list(spec.outputs[0].symbols)))
        gen = codegen.Codegen(inputs=inputs, outputs=outputs, config=codegen.CppConfig(), name=e["symbol"])
        data = gen.generate_function(output_dir=tmp, skip_directory_nesting=True)
        header = Path(data.generated_files[0])
        includes.append(f'#include "{header.name}"')
        cpp_name = "".join(w.capitalize() for w in e["symbol"].split("_"))
        n_in, size = len(ports), spec.outputs[0].size
        params = ", ".join(f"const double* in{i}" for i in range(n_in))
        maps = ", ".join(f"Eigen::Map<const Eigen::Matrix<double, {p.size}, 1>>(in{i} + k * {p.size if i < n_in - 1 else 0})"
                         for i, p in enumerate(ports))
        loops.append(f"""
extern "C" void run_{e['symbol']}(long n, {params}, double* out) {{
  Eigen::Matrix<double, {size}, 1> r;
  for (long k = 0; k < n; ++k) {{
    sym::{cpp_name}<double>({maps}, &r);
    Eigen::Map<Eigen::Matrix<double, {size}, 1>>(out + k * {size}) = r;
  }}
}}""")
        for h in Path(tmp).rglob("*.h"):
            if h.parent != Path(tmp):
                h.rename(Path(tmp, h.name))
    src = Path(tmp, "symforce_loops.cc")
    src.write_text("#include <Eigen/Core>\n" + "\n".join(includes) + "\n" + "\n".join(loops) + "\n")
    lib = Path(tmp, "libsymforce.so")
    eigen = Path(casadi.__file__).parent / "include" / "eigen3"
    subprocess.run(["g++", "-std=c++14", "-O2", "-shared", "-fPIC", "-DNDEBUG", "-I", str(eigen), "-I", tmp,
                    "-o", str(lib), str(src)], check=True)
    return _ctypes_runners(ctypes.CDLL(str(lib)), entries, lambda e: f"run_{e['symbol']}")


def numba_loops(entries, specs):
    """{name: fn}: an @njit loop over the compact closed form of each function."""
    import numba
    import sympy as sp
    from sympy.printing.pycode import PythonCodePrinter
    from zmpkit.derive.codegen.compact import compact_function

    runners = {}
    for e in entries:
        spec = specs[e["symbol"]]
        replacements, exprs = compact_function(list(spec.outputs[0].symbols))
        lines = [f"def kernel({', '.join(f'in{i}' for i in range(len(spec.inputs)))}, out):",
                 "    for k in range(out.shape[0]):"]
        for i, port in enumerate(spec.inputs):
            row = "0" if i == len(spec.inputs) - 1 else "k"
            for j, s in enumerate(port.symbols):
                lines.append(f"        {s.name} = in{i}[{row}, {j}]")
        printer = PythonCodePrinter({"fully_qualified_modules": False})
        for sym, expr in replacements:
            lines.append(f"        {sym} = {printer.doprint(expr)}")
        for j, expr in enumerate(exprs):
            lines.append(f"        out[k, {j}] = {printer.doprint(expr)}")
        namespace = {}
        exec("from math import sin, cos, sqrt\n" + "\n".join(lines), namespace)  # noqa: S102
        kernel = numba.njit(cache=False, fastmath=False)(namespace["kernel"])

        def run(args, p, kernel=kernel, size=spec.outputs[0].size):
            out = np.empty((len(args[0]), size))
            kernel(*args, p.reshape(1, -1), out)
            return out
        runners[e["name"]] = run
    return runners


def pydy_rhs():
    """{name: fn}: pydy's generated right-hand side (forward dynamics) of the KanesMethod model."""
    from pydy.codegen.ode_function_generators import generate_ode_function
    from kane_articulated import articulated_kane

    kane, q, u, constants, tau = articulated_kane()
    try:
        import Cython  # noqa: F401
        generator = "cython"
    except ImportError:
        generator = "lambdify"
    rhs = generate_ode_function(kane.forcing_full, q, u, constants, mass_matrix=kane.mass_matrix_full,
                                specifieds=tau, generator=generator)

    def run(args, p):
        Q, DQ, TAU = args
        out = np.empty((len(Q), 2))
        for k in range(len(Q)):
            out[k] = rhs(np.concatenate([Q[k], DQ[k]]), 0.0, TAU[k], p)[2:]
        return out
    return {"forward_dynamics": run}, generator


def pinocchio_chain(p):
    """{name: fn}: Pinocchio's rnea / aba of a planar chain of two revolute joints about z,
    massless links of length l, the mass m at the end. Pinocchio's joint angles are relative
    and turn the other way: q_pin = -(theta1, theta2 - theta1); the torques map by T^T."""
    import pinocchio as pin

    m, l, g = p[:3]  # then I_trunk: the trunk here is a point mass, as in the paper
    model = pin.Model()
    tiny = pin.Inertia(0.0, np.zeros(3), np.zeros((3, 3)))
    j1 = model.addJoint(0, pin.JointModelRZ(), pin.SE3.Identity(), "ankle")
    model.appendBodyToJoint(j1, tiny, pin.SE3.Identity())
    j2 = model.addJoint(j1, pin.JointModelRZ(), pin.SE3(np.eye(3), np.array([0.0, l, 0.0])), "knee")
    model.appendBodyToJoint(j2, pin.Inertia(m, np.array([0.0, l, 0.0]), np.zeros((3, 3))), pin.SE3.Identity())
    model.gravity.linear = np.array([0.0, -g, 0.0])
    data = model.createData()
    T = np.array([[-1.0, 0.0], [1.0, -1.0]])  # q_pin = T theta, so tau_pin = T^-T tau, theta'' = T^-1 q_pin''
    T_inv = np.linalg.inv(T)

    def inverse(args, p_):
        Q, DQ, DDQ = args
        out = np.empty((len(Q), 2))
        for k in range(len(Q)):
            out[k] = T.T @ pin.rnea(model, data, T @ Q[k], T @ DQ[k], T @ DDQ[k])
        return out

    def forward(args, p_):
        Q, DQ, TAU = args
        out = np.empty((len(Q), 2))
        for k in range(len(Q)):
            out[k] = T_inv @ pin.aba(model, data, T @ Q[k], T @ DQ[k], T_inv.T @ TAU[k])
        return out
    return {"inverse_dynamics": inverse, "forward_dynamics": forward}


# -- the run ------------------------------------------------------------------------------
ROUNDS = 7  # interleaved rounds per run; a run reports each peer's best round
PLAIN_C = ("C loop over _eval", "C loop, CasADi conv.")
SINGLE_GOAL_US = 0.25
PLAIN_C_GOAL = 1.15


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=1_000_000, help="points per batch (default 10^6)")
    parser.add_argument("--runs", type=int, default=3,
                        help="independent timing runs (default 3); medians over them are reported")
    options = parser.parse_args(argv)
    n, n_runs = options.n, options.runs
    from zmpkit import runtime
    from zmpkit.derive.codegen.functions import all_specs

    leg = runtime.load(MODEL)
    entries = [f for f in runtime.manifest()["models"][MODEL]["functions"] if f["name"] in FUNCTIONS]
    specs = {f.name: f for f in next(all_specs([MODEL])).functions}
    rng = np.random.default_rng(0)
    inputs = {e["name"]: sample(e, n, rng) for e in entries}
    p = leg.p.copy()

    with tempfile.TemporaryDirectory() as tmp:
        peers = {PLAIN_C[0]: plain_c(entries, tmp, typed=True), PLAIN_C[1]: plain_c(entries, tmp, typed=False),
                 "SymForce C++": symforce_cpp(entries, specs, tmp), "numba": numba_loops(entries, specs)}
        pydy, generator = pydy_rhs()
        peers[f"pydy ({generator})"] = pydy
        peers["Pinocchio"] = pinocchio_chain(p)
        looped = {f"pydy ({generator})", "Pinocchio"}
        print(f"{MODEL}: batch of {n} points, ns per point: median over {n_runs} runs of the best of "
              f"{ROUNDS} interleaved rounds; ratio = peer time / zmpkit time, within each run (median)")
        goals = {}
        for e in entries:
            name, args = e["name"], inputs[e["name"]]
            fn = getattr(leg, name)
            want = np.asarray(fn(*args)).reshape(n, -1)
            runs = {"zmpkit": (lambda args_, p_, fn=fn: fn(*args_), n)}
            for peer, fns in peers.items():
                if name in fns:
                    m = SUBSET if peer in looped else n
                    err = agree(fns[name]([a[:m] for a in args], p), want[:m])
                    if err > TOLERANCE:
                        raise SystemExit(f"{peer} disagrees with zmpkit on {name}: {err:.2e} > {TOLERANCE:g}")
                    runs[peer] = (fns[name], m, err)
            per_run = [interleaved(runs, args, p) for _ in range(n_runs)]
            times = {peer: float(np.median([r[peer] for r in per_run])) for peer in runs}
            ratios = {peer: float(np.median([r[peer] / r["zmpkit"] for r in per_run])) for peer in runs}
            print(f"\n{name}")
            for peer in ["zmpkit", *peers]:
                if peer not in runs:
                    print(f"  {peer:22s}       n/a")
                    continue
                line = f"  {peer:22s} {times[peer] * 1e9:9.1f} ns"
                if peer != "zmpkit":
                    line += f"  ratio {ratios[peer]:6.2f}  agrees to {runs[peer][2]:.0e}"
                    if peer in looped:
                        line += f"  (a Python loop, timed on {runs[peer][1]} points)"
                print(line)
            point = [a[0] for a in args]
            # one point from Python, as runtime_speed.py, in many short repeats: on a loaded machine
            # the best of them is the one the least interrupted
            single = float(np.median([min(timeit.repeat(lambda: fn(*point), number=2_000, repeat=50)) / 2_000
                                      for _ in range(n_runs)]))
            goals[name] = (ratios, single)
        print_goals(goals)


def print_goals(goals):
    """The figures issue 11 sets goals for, one row per function: SymForce's and numba's time
    over zmpkit's (goal > 1), zmpkit's over the faster plain C loop over the same generated
    function (goal <= 1.15), and one call from Python (goal <= 0.25 us)."""
    print(f"\ngoals (issue 11): batch faster than SymForce C++ and numba (ratio > 1), within {PLAIN_C_GOAL}x "
          f"of a plain C loop (zmpkit / C loop), single call <= {SINGLE_GOAL_US} us")
    print(f"  {'function':18s} {'SymForce/zmpkit':>16s} {'numba/zmpkit':>13s} {'zmpkit/C loop':>14s} "
          f"{'single call':>12s}")
    for name, (ratios, single) in goals.items():
        plain = 1.0 / min(ratios[peer] for peer in PLAIN_C)  # against the faster of the two loops
        cells = [_goal(f"{ratios['SymForce C++']:.2f}", ratios["SymForce C++"] > 1),
                 _goal(f"{ratios['numba']:.2f}", ratios["numba"] > 1),
                 _goal(f"{plain:.2f}", plain <= PLAIN_C_GOAL),
                 _goal(f"{single * 1e6:.3f} us", single * 1e6 <= SINGLE_GOAL_US)]
        print(f"  {name:18s} {cells[0]:>16s} {cells[1]:>13s} {cells[2]:>14s} {cells[3]:>12s}")


def _goal(text, met):
    return f"{text} {'ok' if met else 'NO'}"


def interleaved(runs, args, p):
    """Seconds per point of each run, best of ROUNDS rounds that take every run in turn, so
    that load from elsewhere on the machine falls on all of them alike."""
    best_ = {peer: float("inf") for peer in runs}
    for _ in range(ROUNDS):
        for peer, (fn, m, *_) in runs.items():
            sub = [a[:m] for a in args]
            best_[peer] = min(best_[peer], best(lambda: fn(sub, p), repeat=1) / m)
    return best_


if __name__ == "__main__":
    main()
