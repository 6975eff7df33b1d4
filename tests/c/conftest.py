"""The compiled-C tests' session fixtures: each generated C file compiled, and the embedded example
built, once per precision and flags, lazily, shared by every test of the session (support/compiled.py)."""
import pytest

from support.compiled import Examples, Objects


@pytest.fixture(scope="session")
def objects(tmp_path_factory):
    """objects(source, real="double", extra=()) -> the object file of generated/SOURCE.c."""
    return Objects(tmp_path_factory.mktemp("objects"))


@pytest.fixture(scope="session")
def examples(tmp_path_factory):
    """examples(model, real="double", extra=()) -> the embedded example's executable."""
    return Examples(tmp_path_factory)
