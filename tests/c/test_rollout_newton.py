"""The rollouts' one Newton and its n x n solve (rollout_helpers.c.jinja's zk_newton, zk_solve), which
NAME_joint_state runs over all of a model's coordinates: zk_solve by partial pivoting against numpy,
and its refusals, in the generated C of the model with the most coordinates and a joint map."""
import subprocess

import numpy as np
import pytest

from zmpkit import runtime

MODELS = runtime.manifest()["models"]
# the largest system NAME_joint_state solves: the model with the most coordinates that has a joint map
NAME = max((name for name, entry in MODELS.items() if "error" not in entry["mjcf"]),
           key=lambda name: len(MODELS[name]["coordinates"]))
N = len(MODELS[NAME]["coordinates"])
RNG = np.random.default_rng(7)
SYSTEMS = [RNG.uniform(-1, 1, (N, N)),                             # general
           np.eye(N)[::-1] + 1e-3 * RNG.uniform(-1, 1, (N, N)),    # a zero-ish diagonal: rows must be swapped
           np.triu(RNG.uniform(0.5, 1, (N, N)))[::-1]]             # anti-triangular: every step swaps
SINGULAR = [np.ones((N, N)), np.r_[np.eye(N)[:-1], np.eye(N)[:1]],  # rank 1, two equal rows
            np.where(np.eye(N) == 1, np.nan, 0.0), np.where(np.eye(N) == 1, np.inf, 0.0)]

HARNESS = """#include <stdio.h>
#include "{name}_rollout.c"
int main(void) {{
  static const double A[][{nn}] = {{ {matrices} }};
  static const double b[{n}] = {{ {b} }};
  double x[{n}], det;
  int k, i, code;
  for (k = 0; k < (int)(sizeof(A) / sizeof(A[0])); ++k) {{
    for (i = 0; i < {n}; ++i) x[i] = b[i];
    code = zk_solve({n}, A[k], x, &det);
    printf("%d %.17g", code, det);
    for (i = 0; i < {n}; ++i) printf(" %.17g", x[i]);
    printf("\\n");
  }}
  return 0;
}}
"""


def _c(values):
    return ", ".join("NAN" if np.isnan(v) else ("INFINITY" if np.isinf(v) else repr(float(v))) for v in values)


@pytest.mark.slow
def test_the_n_by_n_solve_is_gaussian_elimination_with_partial_pivoting(tmp_path, objects):
    """zk_solve(n, A, b) on n x n systems that need no swap, some and one at every step: x within 1e-13
    (relative) of numpy's solve, det its determinant; a singular A (rank 1, two equal rows) or one
    with a NaN or an infinity: code 1, det 0 (NAME_joint_state then gives no state)."""
    b = RNG.uniform(-1, 1, N)
    main = tmp_path / "solve.c"
    main.write_text(HARNESS.format(name=NAME, n=N, nn=N * N, b=_c(b),
                                   matrices=", ".join("{" + _c(A.ravel()) + "}" for A in SYSTEMS + SINGULAR)))
    exe = objects.link(main, tmp_path / "solve", [objects(NAME)])
    rows = [line.split() for line in subprocess.run([str(exe)], capture_output=True, text=True,
                                                    check=True).stdout.splitlines()]
    for A, row in zip(SYSTEMS, rows):
        code, det, x = int(row[0]), float(row[1]), np.array(row[2:], float)
        expected = np.linalg.solve(A, b)
        assert code == 0 and abs(det - np.linalg.det(A)) < 1e-13 * abs(np.linalg.det(A))
        assert np.abs(x - expected).max() < 1e-13 * np.abs(expected).max()
    assert [(int(row[0]), float(row[1])) for row in rows[len(SYSTEMS):]] == [(1, 0.0)] * len(SINGULAR)


def test_joint_state_refuses_a_model_without_a_joint_map_and_a_wrong_shape_in_one_line():
    """_zmpkit.joint_state(name, q_guess, s, ds, p): a model whose mjcf entry is an error (no chain of
    links) has no joint map; joint values of the wrong length are named. Each a ValueError of one line."""
    from zmpkit.runtime import _zmpkit
    without = next(name for name, entry in MODELS.items() if "error" in entry["mjcf"] and entry["rollout"])
    p = runtime.load(without).p
    n = len(MODELS[without]["coordinates"])
    with pytest.raises(ValueError, match=f"^joint_state: model {without} has no MJCF joint map$"):
        _zmpkit.joint_state(without, np.zeros(n), np.zeros(n), np.zeros(n), p)
    p = runtime.load(NAME).p
    with pytest.raises(ValueError, match=rf"^joint_state: argument 's' must have shape \({N},\), got an array "
                                         rf"of 1 dimension\(s\) and {N + 1} values$"):
        _zmpkit.joint_state(NAME, np.zeros(N), np.zeros(N + 1), np.zeros(N), p)
