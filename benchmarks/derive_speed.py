"""Derivation speed, all from one run (compare ratios, not absolute numbers).

Run: python benchmarks/derive_speed.py
Times are CPU seconds (time.process_time), each in a fresh interpreter (no SymPy cache), best of 3:
the machine is shared, and wall time there measures the other jobs as much as this one.
- every result of every declared model (what ``zmpkit derive NAME`` prints), imports excluded
  (issue 11: at most 2 s)
- the articulated leg's dynamics, zmpkit's derivation side by side with sympy.physics.mechanics'
  KanesMethod for the same system (benchmarks/kane_articulated.py), like with like:
  * the equations of motion: zmpkit's tau = M(q) ddq + b(q, dq) (Lagrange, then the trig normal
    form: M and b expanded and reduced) against KanesMethod's mass matrix and forcing (as Kane's
    method gives them: factored, not simplified);
  * the forward dynamics in a simplified closed form: zmpkit's ddq (M^-1 (tau - b), cancelled in
    the trig ring) against KanesMethod's M.LUsolve(forcing) simplified by sympy.simplify, the form
    a researcher would generate code from; KanesMethod's unsimplified LUsolve is shown too.
  Both forward dynamics are checked to agree to 1e-12 at a posture before anything is timed.
"""
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent

ALL_MODELS = """
from zmpkit import derive
from zmpkit.derive import report
names = derive.models()
derive.geometries()
t = time.process_time()
for name in names:
    report.results(name)
"""
ZMPKIT_EOM = """
from zmpkit import derive
leg = derive.model("articulated")
t = time.process_time()
leg.mass_matrix, leg.bias
"""
ZMPKIT_DDQ = ZMPKIT_EOM + "leg.forward_dynamics\n"
KANE = """
from kane_articulated import articulated_kane
t = time.process_time()
kane = articulated_kane()[0]
kane.mass_matrix, kane.forcing
"""
KANE_SOLVED = KANE + "ddq = kane.mass_matrix.LUsolve(kane.forcing)\n"
KANE_SIMPLIFIED = KANE_SOLVED + "ddq.applyfunc(sympy.simplify)\n"

AGREE = """
import math, sympy
import sympy.physics.mechanics as me
from kane_articulated import articulated_kane
from zmpkit import derive
leg = derive.model("articulated")
kane, q, u, consts, tau = articulated_kane()
ddq = kane.mass_matrix.LUsolve(kane.forcing)
point = [0.4, -0.3, 0.7, -1.1, 0.2, -0.5]  # theta1, theta2, their rates, tau1, tau2
values = dict(zip(consts, [1.54, 0.138, 9.81]))
ours = leg.forward_dynamics.xreplace({**dict(zip(leg.parameters, values.values())),
                                      **dict(zip(leg.coordinates + leg.velocities + leg.torques, point))})
theirs = me.msubs(ddq, {**values, **dict(zip(q + u + tau, point))})
print(max(abs(float(a) - float(b)) / max(1.0, abs(float(b))) for a, b in zip(ours, theirs)))
"""


def fresh(body):
    """CPU seconds a snippet takes after its imports, in a fresh interpreter, best of 3."""
    code = "import time, sympy\n" + body + "print(time.process_time() - t)\n"
    return min(float(subprocess.run([sys.executable, "-c", code], cwd=HERE, capture_output=True, text=True,
                                    check=True).stdout) for _ in range(3))


def main():
    gap = float(subprocess.run([sys.executable, "-c", AGREE], cwd=HERE, capture_output=True, text=True,
                               check=True).stdout)
    if not gap < 1e-12:
        raise SystemExit(f"zmpkit's and KanesMethod's forward dynamics differ (relative {gap:.1e}): not timed")
    print("CPU seconds, fresh interpreter, best of 3")
    print(f"  every result of every model (zmpkit derive)      {fresh(ALL_MODELS):6.3f} s  (goal <= 2 s)")
    print(f"articulated dynamics (forward dynamics of both agree to {gap:.0e})")
    eom, kane = fresh(ZMPKIT_EOM), fresh(KANE)
    print(f"  equations of motion: zmpkit M, b (normal form)       {eom:6.3f} s")
    print(f"                       KanesMethod M, forcing          {kane:6.3f} s  Kane / zmpkit {kane / eom:5.2f}"
          "  (goal >= 1)")
    ddq, solved, simplified = fresh(ZMPKIT_DDQ), fresh(KANE_SOLVED), fresh(KANE_SIMPLIFIED)
    print(f"  forward dynamics:    zmpkit ddq (cancelled)          {ddq:6.3f} s")
    print(f"                       KanesMethod + LUsolve, simplify {simplified:6.3f} s  Kane / zmpkit "
          f"{simplified / ddq:5.2f}  (goal >= 1)")
    print(f"                       KanesMethod + LUsolve (raw)     {solved:6.3f} s  Kane / zmpkit {solved / ddq:5.2f}"
          "  (unsimplified: not the same form)")


if __name__ == "__main__":
    main()
