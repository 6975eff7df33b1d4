"""tests/mutation/mutation.py's ledger (tests/mutation/mutation_results.json): the full mutation run takes
longer than a session and build/ does not outlive one, so the results a run decided are kept in the
checkout and carried into the next session's stage, function by function, where mutmut's hash of
the function's source is unchanged."""
import importlib.util
import json
import os
import signal
import sys
import time
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
_spec = importlib.util.spec_from_file_location("zmpkit_mutation_script", HERE / "mutation.py")
mutation = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(mutation)

LEG = "zmpkit.derive.leg"


def _stage(tmp_path, name, codes, hashes):
    """A stage holding mutmut's meta file of zmpkit/derive/leg.py: ``codes`` {mutant: exit code}."""
    stage = tmp_path / name
    meta = stage / "mutants" / "src" / "zmpkit" / "derive" / "leg.py.meta"
    meta.parent.mkdir(parents=True)
    meta.write_text(json.dumps({"exit_code_by_key": {f"{LEG}.{k}": v for k, v in codes.items()},
                                "hash_by_function_name": hashes, "type_check_error_by_key": {},
                                "durations_by_key": {}, "estimated_durations_by_key": {}}))
    return stage, meta


def _ledger():
    return {"mutmut": mutation.MUTMUT, "runs": [], "functions": {}}


def test_a_new_stage_gets_the_decided_results_of_the_functions_whose_source_is_unchanged(tmp_path):
    """A new mutmut stage is seeded with the decided results of functions whose source hash is unchanged, and a changed
    function's mutants are run again."""
    first, _ = _stage(tmp_path, "first", {"x_a__mutmut_1": 1, "x_a__mutmut_2": 0, "x_a__mutmut_3": 33,
                                          "x_a__mutmut_4": None, "x_b__mutmut_1": 1}, {"x_a": "h1", "x_b": "h2"})
    ledger = mutation.record(first, _ledger(), {"started": 0, "ended": 60, "decided_before": 0})
    assert ledger["functions"] == {f"{LEG}.x_a": {"hash": "h1", "exit": {"1": 1, "2": 0, "3": 33, "4": None}},
                                   f"{LEG}.x_b": {"hash": "h2", "exit": {"1": 1}}}
    assert mutation.decided(ledger) == 4 and mutation.python_seconds(ledger) == 60

    # x_b's source changed (another hash): its mutant is run again; "no tests" is decided again by
    # the new stage's stats, and a mutant never run stays to be run
    second, meta = _stage(tmp_path, "second", {"x_a__mutmut_1": None, "x_a__mutmut_2": None, "x_a__mutmut_3": None,
                                               "x_a__mutmut_4": None, "x_b__mutmut_1": None},
                          {"x_a": "h1", "x_b": "changed"})
    assert mutation.seed(second, ledger) == 2
    seeded = json.loads(meta.read_text())
    assert seeded["exit_code_by_key"] == {f"{LEG}.x_a__mutmut_1": 1, f"{LEG}.x_a__mutmut_2": 0,
                                          f"{LEG}.x_a__mutmut_3": None, f"{LEG}.x_a__mutmut_4": None,
                                          f"{LEG}.x_b__mutmut_1": None}
    assert set(seeded) == {"exit_code_by_key", "hash_by_function_name", "type_check_error_by_key",
                           "durations_by_key", "estimated_durations_by_key"}  # what mutmut's load() asserts


def test_recording_keeps_the_ledgers_results_of_what_the_stage_did_not_run_and_drops_removed_functions(tmp_path):
    """Recording keeps the ledger's results for mutants the stage did not run, drops functions that are gone, and
    start_over forgets the old ones."""
    ledger = _ledger()
    ledger["functions"] = {f"{LEG}.x_a": {"hash": "h1", "exit": {"1": 1, "2": 0}},
                           f"{LEG}.x_b": {"hash": "h2", "exit": {"1": 1}},
                           f"{LEG}.x_gone": {"hash": "h3", "exit": {"1": 1}}}
    ledger["runs"] = [{"started": 0, "ended": 10, "decided_before": 0, "decided_after": 4}]
    stage, _ = _stage(tmp_path, "stage", {"x_a__mutmut_1": None, "x_a__mutmut_2": 1, "x_b__mutmut_1": None},
                      {"x_a": "h1", "x_b": "new"})
    mutation.record(stage, ledger, {"started": 20, "ended": 50, "decided_before": 4})
    assert ledger["functions"] == {f"{LEG}.x_a": {"hash": "h1", "exit": {"1": 1, "2": 1}},
                                   f"{LEG}.x_b": {"hash": "new", "exit": {"1": None}}}
    assert mutation.python_seconds(ledger) == 40

    mutation.record(stage, ledger, {"started": 60, "ended": 61, "decided_before": 0}, start_over=True)
    assert ledger["functions"][f"{LEG}.x_a"]["exit"] == {"1": None, "2": 1}
    assert ledger["runs"] == [{"started": 60, "ended": 61, "decided_before": 0}]


def test_the_ledger_is_written_a_function_a_line_and_read_back_only_for_the_pinned_mutmut(tmp_path):
    """The ledger is written one function a line in numeric mutant order, atomically, and is refused when it holds
    another mutmut version's results."""
    path = tmp_path / "mutation_results.json"
    ledger = _ledger()
    ledger["functions"] = {f"{LEG}.xǁLegǁresults": {"hash": "h", "exit": {"10": 1, "2": None, "1": 0}},
                           f"{LEG}.x_a": {"hash": "g", "exit": {"1": 0}}}
    mutation.save_ledger(ledger, path)
    assert mutation.load_ledger(path) == ledger
    lines = path.read_text().splitlines()
    assert [line for line in lines if LEG in line] == [
        f'    "{LEG}.x_a": {{"hash": "g", "exit": {{"1": 0}}}},',
        f'    "{LEG}.xǁLegǁresults": {{"hash": "h", "exit": {{"1": 0, "2": null, "10": 1}}}}']
    assert not path.with_suffix(".tmp").exists()

    ledger["mutmut"] = "0.1"
    mutation.save_ledger(ledger, path)
    with pytest.raises(SystemExit, match=r"holds results of mutmut 0\.1, not of 3\.8\.1 .*without --resume"):
        mutation.load_ledger(path)
    assert mutation.load_ledger(tmp_path / "none.json") == _ledger()


def _sleeper(seconds):
    return lambda stage, *args: ([sys.executable, "-c", f"import time; time.sleep({seconds})"], dict(os.environ))


def test_a_run_writes_the_ledger_while_mutmut_works_and_stops_it_on_sigterm(monkeypatch, tmp_path):
    """A run saves the ledger periodically while mutmut works, and SIGTERM stops mutmut promptly and restores the
    default handler."""
    monkeypatch.setattr(mutation, "_mutmut_command", _sleeper(1.0))
    calls = []
    assert mutation.mutmut_run(tmp_path, [], lambda: calls.append(time.monotonic()), every=0.2) == 0
    assert len(calls) >= 3  # about every 0.2 s of the 1 s

    # stopped (SIGTERM to the script, as `kill` sends): mutmut is stopped too, and the caller
    # records what was decided (KeyboardInterrupt, like SIGINT)
    monkeypatch.setattr(mutation, "_mutmut_command", _sleeper(60))
    start = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        mutation.mutmut_run(tmp_path, [], lambda: os.kill(os.getpid(), signal.SIGTERM), every=0.2)
    assert time.monotonic() - start < 10
    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL


def test_a_meta_file_mutmut_is_rewriting_is_read_again(monkeypatch, tmp_path):
    """A half-written mutmut meta file is read again after a pause, and one that stays broken raises."""
    meta = tmp_path / "leg.py.meta"
    meta.write_text('{"exit_code_by_key": {"a": ')  # half-written
    monkeypatch.setattr(mutation.time, "sleep", lambda s: meta.write_text('{"exit_code_by_key": {"a": 1}}'))
    assert mutation._read_meta(meta) == {"exit_code_by_key": {"a": 1}}
    meta.write_text("{")
    monkeypatch.setattr(mutation.time, "sleep", lambda s: None)
    with pytest.raises(json.JSONDecodeError):
        mutation._read_meta(meta)


def test_an_equivalent_mutant_counts_only_for_the_source_of_its_function_it_was_read_against():
    """An equivalent mutant counts only while its function's hash matches the one it was judged against, and
    docs/MUTATION.md's table parses whole."""
    text = ("| mutant | verdict | its function's hash | why |\n| --- | --- | --- | --- |\n"
            f"| `{LEG}.x_a__mutmut_2` | equivalent | `0123456789ab` | a reason |\n"
            f"| `{LEG}.xǁLegǁresults__mutmut_10` | equivalent | `ba9876543210` | another |\n"
            f"| `{LEG}.x_b__mutmut_1` | equivalent | as on 12-14 |\n"  # no hash: history, not counted
            f"| `{LEG}.x_c__mutmut_1` | killed | `0123456789ab` | |\n")
    listed = mutation.equivalents(text)
    assert listed == {f"{LEG}.x_a__mutmut_2": "0123456789ab", f"{LEG}.xǁLegǁresults__mutmut_10": "ba9876543210"}
    hashes = {f"{LEG}.x_a": "0123456789ab", f"{LEG}.xǁLegǁresults": "changed00000"}
    assert mutation.is_equivalent(f"{LEG}.x_a__mutmut_2", listed, hashes)
    assert not mutation.is_equivalent(f"{LEG}.x_a__mutmut_3", listed, hashes)  # another mutant of it
    assert not mutation.is_equivalent(f"{LEG}.xǁLegǁresults__mutmut_10", listed, hashes)  # its source changed
    assert not mutation.is_equivalent(f"{LEG}.x_a__mutmut_2", listed, {})  # a function no longer there
    # the checkout's own table: every row names a mutant of a function by a hash of 12 hex digits
    doc = (ROOT / "docs" / "MUTATION.md").read_text()
    assert len(mutation.equivalents(doc)) == doc.count(" | equivalent | `") >= 30


def test_a_stage_refreshes_mutants_copies_of_the_non_python_files_that_changed_or_went(tmp_path):
    """mutmut copies a template into mutants/ once: the stage writes the copy of one changed since
    anew and removes one src/ no longer has; an unchanged copy keeps its time, and mutmut's own files
    (the mutated python file, its .meta and .spans) stay as they are."""
    src, copies = tmp_path / "src" / "zmpkit", tmp_path / "mutants" / "src" / "zmpkit"
    for tree in (src, copies):
        (tree / "templates").mkdir(parents=True)
        (tree / "templates" / "same.jinja").write_text("same")
        (tree / "leg.py").write_text("x = 1\n")
    (src / "templates" / "changed.jinja").write_text("new")
    (copies / "templates" / "changed.jinja").write_text("old")
    (copies / "templates" / "gone.jinja").write_text("gone")
    (copies / "leg.py").write_text("x = 2  # mutated\n")
    for kept in ("leg.py.meta", "leg.py.spans"):
        (copies / kept).write_text("{}")
    os.utime(copies / "templates" / "same.jinja", (1, 1))
    mutation._refresh(src, copies, files=mutation._copied_once)
    assert sorted(p.relative_to(copies).as_posix() for p in copies.rglob("*") if p.is_file()) == [
        "leg.py", "leg.py.meta", "leg.py.spans", "templates/changed.jinja", "templates/same.jinja"]
    assert (copies / "templates" / "changed.jinja").read_text() == "new"
    assert (copies / "leg.py").read_text() == "x = 2  # mutated\n"
    assert (copies / "templates" / "same.jinja").stat().st_mtime == 1


@pytest.mark.slow  # 4-7 s: the default tier keeps this file's quicker cases of the same behaviour
def test_the_probe_runs_each_mutant_of_a_stage_against_the_tests_given_in_a_fresh_process(tmp_path, monkeypatch):
    """tests/mutation/mutation_probe.py on a stage of one function with three mutants, as mutmut's
    trampolines pick them (from MUTANT_UNDER_TEST): the one the test tells apart is killed, the one
    it cannot is let pass, one that breaks the import is killed too; a pattern picks the mutants, and
    tests that fail unmutated are refused. A module-level cache set under one mutant is not seen
    under the next (each runs in a process of its own)."""
    monkeypatch.syspath_prepend(str(HERE))
    import mutation_probe

    stage, meta = _stage(tmp_path, "stage", {f"x_double__mutmut_{k}": None for k in (1, 2, 3)}, {"x_double": "h"})
    src = stage / "mutants" / "src" / "probe_pkg"
    src.mkdir(parents=True)
    (src / "__init__.py").write_text("")
    (src / "mod.py").write_text(
        "import os\n"
        "MUTANT = os.environ['MUTANT_UNDER_TEST']\n"
        "if MUTANT.endswith('_3'):\n"
        "    raise ImportError('a broken import')\n"
        "SEEN = []\n"
        "def double(x):\n"
        "    SEEN.append(MUTANT)\n"
        "    return x * 3 if MUTANT.endswith('_1') else x + x if MUTANT.endswith('_2') else 2 * x\n")
    (meta.parent / "leg.py").write_text("")
    tests = tmp_path / "test_mod.py"
    tests.write_text("from probe_pkg import mod\n"
                     "def test_double():\n"
                     "    assert mod.double(3) == 6 and len(mod.SEEN) == 1\n")
    reported = []
    results = mutation_probe.probe(stage, [f"{LEG}.x_double__*"], [str(tests)], preload=(),
                                   report=lambda *decided: reported.append(decided))
    assert reported == list(results.items())
    assert results == {f"{LEG}.x_double__mutmut_1": "killed", f"{LEG}.x_double__mutmut_2": "survived",
                       f"{LEG}.x_double__mutmut_3": "killed (exit 2)"}
    assert list(mutation_probe.probe(stage, [f"{LEG}.x_double__mutmut_2"], [str(tests)], preload=())) == [
        f"{LEG}.x_double__mutmut_2"]
    with pytest.raises(SystemExit, match="no mutant of .* matches nothing"):
        mutation_probe.probe(stage, ["nothing"], [str(tests)], preload=())
    tests.write_text("def test_fails():\n    assert False\n")
    with pytest.raises(SystemExit, match=r"do not pass unmutated \(pytest exit 1\)"):
        mutation_probe.probe(stage, [f"{LEG}.*"], [str(tests)], preload=())


def test_survivors_are_run_again_but_those_listed_equivalent_for_their_source(tmp_path, monkeypatch):
    """--survivors: every survivor and mutant without a test, not one listed as equivalent against
    its function's source as the ledger has it (it would survive again at the cost of all its
    tests); a row read against another source does not count. (mutmut's names of the exit codes
    stood in: the dev extra does not hold mutmut.)"""
    words = {0: "survived", 1: "killed", 33: "no tests"}
    monkeypatch.setattr(mutation, "ledger_results", lambda ledger: {
        f"{function}__mutmut_{n}": words[code] for function, entry in ledger["functions"].items()
        for n, code in entry["exit"].items()})
    ledger = _ledger()
    ledger["functions"] = {f"{LEG}.x_a": {"hash": "a" * 12, "exit": {"1": 0, "2": 1, "3": 0, "4": 33}},
                           f"{LEG}.x_b": {"hash": "b" * 12, "exit": {"1": 0}}}
    listed = tmp_path / "MUTATION.md"
    listed.write_text(f"| `{LEG}.x_a__mutmut_3` | equivalent | `{'a' * 12}` | why |\n"
                      f"| `{LEG}.x_b__mutmut_1` | equivalent | `{'0' * 12}` | read against another source |\n")
    assert mutation.to_run_again(ledger, listed) == ([f"{LEG}.x_a__mutmut_1", f"{LEG}.x_a__mutmut_4",
                                                   f"{LEG}.x_b__mutmut_1"], 1)
    assert mutation.to_run_again(ledger, tmp_path / "none.md")[1] == 0


def test_test_files_appended_to_the_selection_keep_the_stages_results(tmp_path):
    """mutmut drops every result when [tool.mutmut]'s test selection changes; an addition at the end
    (which can only kill more) keeps them: the stats' fingerprint is set to the new selection's, so
    mutmut maps the new tests alone. Any other change, or none, is left to mutmut. (A stand-in for
    mutmut's fingerprint: the harness asks mutmut's own Config, which the dev extra does not hold.)"""
    stage = tmp_path / "stage"
    (stage / "mutants").mkdir(parents=True)

    def fingerprint(selection):
        return "|".join(selection)

    def stage_with(old, new):
        (stage / "pyproject.toml").write_text("[tool.mutmut]\npytest_add_cli_args_test_selection = " +
                                              json.dumps(new) + "\n")
        (stage / "mutants" / "mutmut-stats.json").write_text(json.dumps(
            {"config_fingerprint": {"test_selection": fingerprint(old), "timeout": "t"}, "duration_by_test": {"x": 1.0}}))

    def recorded():
        return json.loads((stage / "mutants" / "mutmut-stats.json").read_text())

    stage_with(["tests/a.py", "tests/b.py"], ["tests/a.py", "tests/b.py", "tests/c.py", "tests/d.py"])
    assert mutation.keep_results_for_added_tests(stage, fingerprint) == 2
    assert recorded() == {"config_fingerprint": {"test_selection": "tests/a.py|tests/b.py|tests/c.py|tests/d.py",
                                                 "timeout": "t"}, "duration_by_test": {"x": 1.0}}
    for old, new in ((["tests/a.py", "tests/b.py"], ["tests/a.py"]),  # a removal: mutmut starts over
                     (["tests/a.py", "tests/b.py"], ["tests/c.py", "tests/a.py", "tests/b.py"]),  # not at the end
                     (["tests/a.py"], ["tests/a.py"])):  # no change
        stage_with(old, new)
        assert mutation.keep_results_for_added_tests(stage, fingerprint) == 0
        assert recorded()["config_fingerprint"]["test_selection"] == fingerprint(old)
    (stage / "mutants" / "mutmut-stats.json").unlink()
    assert mutation.keep_results_for_added_tests(stage, fingerprint) == 0  # a new stage: nothing to keep


def test_stats_recorded_with_other_hooks_sources_or_tests_are_recorded_again(tmp_path, monkeypatch, capsys):
    """mutmut 3.8.1 records the stats of the tests added since alone, so an old test that reaches a
    function it did not reach then is never run against its mutants: where a hook, a source or a
    test changed since the stats were recorded, or nothing says what they were recorded with, the
    stats are removed (mutmut records them all again; the mutants' results are kept)."""
    stage, hooks = tmp_path / "stage", tmp_path / "hooks"
    monkeypatch.setattr(mutation, "HOOKS", hooks)
    files = {hooks / "plugin.py": "p = 1\n", stage / "src" / "zmpkit" / "leg.py": "x = 1\n",
             stage / "tests" / "test_leg.py": "t = 1\n"}
    for path, text in files.items():
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    stats = stage / "mutants" / "mutmut-stats.json"
    stats.parent.mkdir()

    def kept():
        stats.write_text("{}")
        capsys.readouterr()
        mutation._recollect_stats_if_stale(stage)
        return stats.exists()

    assert not kept()  # stats of unknown inputs
    assert capsys.readouterr().out == ("mutmut: the hooks, sources or tests changed since the stats were "
                                       "recorded: recording them again\n")
    assert kept() and kept()
    for path in files:
        path.write_text(path.read_text() + "y = 2\n")
        assert not kept() and kept()
    (stage / "src" / "zmpkit" / "leg.py").rename(stage / "src" / "zmpkit" / "foot.py")  # a name changed alone
    assert not kept() and kept()
    (stage / "src" / "zmpkit" / "notes.txt").write_text("not python\n")
    assert kept()
    stats.unlink()
    mutation._recollect_stats_if_stale(stage)  # a new stage: mutmut records them anyway
    assert not stats.exists() and (stage / "stats_inputs.sha256").read_text() == mutation._stats_inputs_digest(stage)
