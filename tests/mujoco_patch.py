"""A name of zmpkit.runtime.mujoco stood in for in every module of the package that holds it.

The package's modules import a name from the one module that owns it (``from .bridge import
read_state``), so a test standing in for it must do so in each that holds it: what patching the
one module ``runtime/mujoco.py`` did before it became a package."""
import sys

PACKAGE = "zmpkit.runtime.mujoco"


def everywhere(monkeypatch, name, value):
    """``name`` set to ``value`` (through ``monkeypatch``, undone with it) in every module of the
    package holding it; returns the value it had."""
    held = [module for key, module in sorted(sys.modules.items())
            if (key == PACKAGE or key.startswith(PACKAGE + ".")) and name in vars(module)]
    assert held, f"no module of {PACKAGE} holds {name!r}"
    real = vars(held[0])[name]
    for module in held:
        monkeypatch.setattr(module, name, value)
    return real
