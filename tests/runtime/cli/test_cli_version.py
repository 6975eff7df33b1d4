"""``zmpkit --version``: the installed version and the digest of the generated code it runs."""
import subprocess
import sys
from importlib import metadata

import pytest

from zmpkit import runtime
from zmpkit.runtime import cli


def test_version_names_the_package_and_the_generated_code():
    proc = subprocess.run([sys.executable, "-m", "zmpkit.runtime.cli", "--version"], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == f"zmpkit {metadata.version('zmpkit')} (generated code {runtime.digest()})"


def test_digest_is_the_one_compiled_into_the_binding():
    assert runtime.digest() == runtime.compiled_digest(runtime._zmpkit.__file__)


def test_the_version_of_a_checkout_never_installed_says_so(monkeypatch, capsys):
    """The version of a checkout never installed says '(not installed)' with the generated code's digest instead of
    failing."""
    from importlib import metadata

    from zmpkit import runtime

    def missing(name):
        raise metadata.PackageNotFoundError(name)
    monkeypatch.setattr(metadata, "version", missing)
    with pytest.raises(SystemExit) as done:
        cli.main(["--version"])
    assert done.value.code == 0
    assert capsys.readouterr().out == f"zmpkit (not installed) (generated code {runtime.digest()})\n"
