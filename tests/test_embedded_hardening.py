"""The generated rollouts at the edges of their arguments (issue 35, defect 7).

Every model of the manifest with a rollout, none named here, built with AddressSanitizer and
UndefinedBehaviorSanitizer, every report fatal: NAME_rollout given no room (n_max <= 0) writes
*n_out = 0 and touches no row, as NAME_rollout.h says. Slow: it compiles C."""
import subprocess

import pytest

from test_embedded_example import STRICT
from test_generated import GENERATED
from zmpkit import runtime

pytestmark = pytest.mark.slow

MANIFEST = runtime.manifest()
MODELS = sorted(name for name, entry in MANIFEST["models"].items() if entry["rollout"])
SANITIZE = "-fsanitize=address,undefined -fno-sanitize-recover=all -g"
POISON = -12345


def run(exe, *args):
    return subprocess.run([str(exe), *args], capture_output=True, text=True, errors="replace", timeout=300)


def no_room_source(model):
    """A main calling MODEL_rollout at its defaults with no room (n_max 0, -1, the most negative) and
    rec NULL, so that any row written is a fault; *n_out poisoned before each call, printed after."""
    upper = model.upper()
    return "\n".join([
        "#include <stdio.h>", f'#include "{model}_rollout.h"', "int main(void) {",
        f"  zk_real p[ZK_{upper}_N_P], opt[ZK_{upper}_N_OPT];",
        "  const zk_index none[3] = {0, -1, -0x7fffffffffffffffLL - 1};",
        "  zk_index n_out;",
        "  int i;",
        f"  if ({model}_defaults(p, opt)) return 3;",
        "  for (i = 0; i < 3; ++i) {",
        f"    n_out = {POISON};",
        f"    (void){model}_rollout(p, opt, NULL, none[i], &n_out, NULL);",
        '    printf("%lld\\n", (long long)n_out);',
        "  }",
        "  return 0;", "}"]) + "\n"


@pytest.mark.parametrize("model", MODELS)
def test_rollout_with_no_room_writes_zero_rows(model, tmp_path):
    """n_max <= 0: *n_out = 0 (not left as it was) and no row touched, for every model's rollout."""
    main, exe = tmp_path / "no_room.c", tmp_path / "no_room"
    main.write_text(no_room_source(model))
    subprocess.run(["gcc", *STRICT.split(), *SANITIZE.split(), "-I", str(GENERATED), "-o", str(exe), str(main),
                    str(GENERATED / f"{model}.c"), str(GENERATED / f"{model}_rollout.c"), "-lm"],
                   check=True, capture_output=True, text=True)
    proc = run(exe)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.split() == ["0", "0", "0"], \
        f"{model}_rollout with n_max 0, -1, LLONG_MIN left *n_out = {proc.stdout.split()}"
