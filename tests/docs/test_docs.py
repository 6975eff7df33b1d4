"""Docs that run: every ``>>>`` example in the modules of zmpkit.derive and zmpkit.runtime, and the
README's Python examples, as doctests."""
import doctest
import importlib
import pkgutil
import re

import pytest

import zmpkit.derive
import zmpkit.runtime

from support.paths import README



def _modules():
    for package in (zmpkit.derive, zmpkit.runtime):
        yield package.__name__
        for info in pkgutil.walk_packages(package.__path__, package.__name__ + "."):
            if not info.name.startswith(("zmpkit.runtime._", "zmpkit.runtime.libzmpkit")):
                yield info.name


MODULES = sorted(set(_modules()))


def test_the_modules_have_examples():
    with_examples = [name for name in MODULES if doctest.DocTestFinder().find(importlib.import_module(name))
                     and any(t.examples for t in doctest.DocTestFinder().find(importlib.import_module(name)))]
    assert {"zmpkit.derive", "zmpkit.derive.geometry", "zmpkit.derive.trig", "zmpkit.runtime",
            "zmpkit.runtime.walk"} <= set(with_examples)


@pytest.mark.parametrize("name", MODULES)
def test_module_examples_run(name):
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0


def test_readme_examples_run():
    result = doctest.testfile(str(README), module_relative=False, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0 and result.failed == 0


def _table_rows(heading):
    """The body rows of the first Markdown table after ``heading`` in the README, as lists of cells."""
    lines = README.read_text().split(heading, 1)[1].splitlines()
    first = next(i for i, line in enumerate(lines) if line.startswith("|"))
    block = []
    for line in lines[first:]:
        if not line.startswith("|"):
            break
        block.append([c.strip() for c in re.split(r"(?<!\\)\|", line.strip().strip("|"))])  # not at \|
    return block[2:]  # less the header and the rule


def test_readme_states_every_option():
    """Every user option of every rollout kind is in the README, by its name in backticks."""
    text = README.read_text()
    for kind, table in zmpkit.runtime.manifest()["rollouts"].items():
        for opt in table["options"]:
            if not opt["computed"]:
                assert f"`{opt['name']}`" in text, f"README does not state option {opt['name']!r} ({kind})"


def test_readme_gait_table_is_the_manifests():
    """The README's table of the paper robots' gaits holds the defaults the runtime uses."""
    from zmpkit.runtime import walk
    rows = _table_rows("The paper robots' gaits")
    header = ["articulated", "prismatic"]  # by name: the README prints the paper robots' own gaits
    for row in rows:
        keys = [k.strip() for k in row[0].split(",")]
        for name, cell in zip(header, row[1:]):
            opts = walk.walk_options(name)
            values = [float(v) for v in cell.split(",")]
            want = [x for k in keys for x in (opts[k] if isinstance(opts[k], list) else [opts[k]])]
            assert values == want, (row[0], name)


def _default_matches(cell, key, opts, gait):
    """One option's README default ``cell`` against the value the runtime uses: a number, a word, {},
    "gait" (the model's gait, given in the gait table), "gait (v)", another option's name, or
    "step_length / 2"."""
    value = opts[key]
    if cell == "gait" or cell.startswith("gait ("):
        if key not in gait or value != gait[key]:
            return False
        return cell == "gait" or float(cell[6:-1]) == value
    if cell == "{}":
        return value == {}
    if cell in opts:
        return value == opts[cell]
    if cell.endswith(" / 2") and cell[:-4] in opts:
        return value == opts[cell[:-4]] / 2
    if cell == "the plant's":
        return value == {}
    try:
        number = float(cell)
    except ValueError:
        return value == cell
    return value == number or (isinstance(value, list) and value == [number] * len(value))


@pytest.mark.parametrize("heading,model", [
    ("The options of a walking leg", "articulated"),
    ("The options of a walking leg", "prismatic"),
    ("options are the walking leg's", "articulated_biped"),
    ("The point mass (`zmpkit simulate point_mass`)", "point_mass"),
])
def test_readme_option_defaults_are_the_manifests(heading, model):
    """The default column of each option table: a changed default (dt, steps, a gain, mu...) fails."""
    from zmpkit.runtime import walk
    opts = walk.walk_options(model)
    gait = zmpkit.runtime.manifest()["models"][model]["gait"]
    checked = 0
    for names, _, defaults in _table_rows(heading):
        keys = [k.strip(" `") for k in names.split(",")]
        cells = [c.strip() for c in defaults.split(",")] if len(keys) > 1 else [defaults]
        cells = cells if len(cells) == len(keys) else cells * len(keys)  # one default for all ("gait", "0")
        for key, cell in zip(keys, cells):
            assert _default_matches(cell, key, opts, gait), (model, key, cell, opts[key])
            checked += 1
    assert checked >= 6
