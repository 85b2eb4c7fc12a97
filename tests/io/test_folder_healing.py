"""Loads that verify and folders that heal: `analysis.load` checks every file against the chunk
records with or without the manifest and says when a table is partial; a missing or damaged
manifest is rebuilt from the scenario and the records (on resume, and by `tdsim verify --repair`)
with nothing intact re-run; a wrong-typed record is reported and its task re-run; `verify`
checks what `run` checks; the lock survives the deletion of its file."""

from __future__ import annotations

import hashlib
import json
import os
import re
import shutil
import warnings
from pathlib import Path

import pandas as pd
import pytest
from typer.testing import CliRunner

from tdsim.analysis.summaries import load
from tdsim.cli import app
from tdsim.io import integrity
from tdsim.io.integrity import (
    CHUNKS,
    LOCK,
    MANIFEST,
    FolderBusy,
    FolderLock,
    IntegrityError,
    PartialTable,
    TableWarning,
    verify_folder,
)
from tdsim.io.runner import RunError, execute
from tdsim.io.scenario import Plan, parse_scenario

SCENARIO = """\
name: healing
arrivals: {process: periodic, period: 2}
defender: {strategy: [nearest_agent, earliest_breach]}
run: {horizon: 40, trials: 4, seed: 7, chunk: 2}
record: [trials, intruders]
"""


def plan(text: str = SCENARIO) -> Plan:
    return parse_scenario(text)


def sorted_table(df: pd.DataFrame) -> pd.DataFrame:
    df = df.drop(columns=["wall_seconds"])
    return df.sort_values(["cell", "trial"], kind="stable").reset_index(drop=True)


@pytest.fixture(scope="module")
def base(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("healing") / "out"
    execute(plan(), out, workers=1, progress=False)
    return out


@pytest.fixture
def out(base: Path, tmp_path: Path) -> Path:
    dst = tmp_path / "out"
    shutil.copytree(base, dst)
    return dst


def records(out: Path) -> list[Path]:
    return sorted((out / CHUNKS).glob("*.json"))


def run_quietly(out: Path, text: str = SCENARIO) -> tuple[dict[str, object], list[str]]:
    said: list[str] = []
    stats = execute(plan(text), out, workers=1, progress=False, report=said.append)
    return stats, said


def edit_json(path: Path, edit: object) -> None:
    data = json.loads(path.read_text())
    edit(data)  # type: ignore[operator]
    path.write_text(json.dumps(data))


# ----------------------------------------------------------------------------------------------
# loads that verify
# ----------------------------------------------------------------------------------------------


def test_load_without_manifest_verifies_against_the_records_and_says_so(base: Path, out: Path) -> None:
    (out / MANIFEST).unlink()
    with pytest.warns(TableWarning, match=r"the folder has no manifest .*: the 4 trials file\(s\) agree with their"):
        df = load(out, "trials")
    pd.testing.assert_frame_equal(sorted_table(df), sorted_table(load(base, "trials")))


def test_load_without_manifest_refuses_a_chunk_copied_over_another(out: Path) -> None:
    (out / MANIFEST).unlink()
    a, b = sorted((out / "trials").glob("*.parquet"))[:2]
    shutil.copyfile(a, b)  # one trial range twice, another missing
    with pytest.raises(
        IntegrityError, match=rf"(?s)has no manifest .*{b.name}: (content does not match|\d+ bytes, recorded)"
    ):
        load(out, "trials")


def test_load_refuses_a_copy_even_when_its_record_was_rewritten_to_match(out: Path) -> None:
    (out / MANIFEST).unlink()
    a, b = sorted((out / "trials").glob("*.parquet"))[:2]
    shutil.copyfile(a, b)

    def forge(rec: dict[str, dict[str, dict[str, object]]]) -> None:
        rec["files"]["trials"]["sha256"] = hashlib.sha256(b.read_bytes()).hexdigest()
        rec["files"]["trials"]["bytes"] = b.stat().st_size

    edit_json(out / CHUNKS / f"{b.stem}.json", forge)
    with pytest.raises(IntegrityError, match=r"holds trial 0\.\.1, its name says cell \w+ trials 2\.\.3"):
        load(out, "trials")


def test_a_partial_table_says_which_tasks_are_complete(base: Path, out: Path) -> None:
    missing = records(out)[1]
    missing.unlink()  # the task is not complete (as while a run writes it, or after a kill)
    with pytest.raises(PartialTable, match=r"the trials table is partial: 3 of 4 task\(s\) complete, not yet \w+-t"):
        load(out, "trials")
    with pytest.raises(PartialTable, match=r"the run was interrupted: rerun the same `tdsim run` to finish it"):
        load(out, "trials")
    with pytest.warns(TableWarning, match=r"partial trials table: 3 of 4 task\(s\) complete \(the run was inter"):
        df = load(out, "trials", partial=True)
    assert len(df) == 6 and df.attrs["partial"] == {"tasks": 4, "complete": 3, "incomplete": [missing.stem]}


def test_a_table_a_live_run_is_writing_says_so_and_never_advises_repair(out: Path) -> None:
    stem = records(out)[2].stem
    records(out)[2].unlink()  # its files are written, its record not yet: a run is between the two
    with FolderLock(out):
        with pytest.raises(PartialTable, match=rf"a tdsim run \(pid {os.getpid()}\) is writing this folder now") as e:
            load(out, "trials")
        assert "repair" not in str(e.value)
        res = verify_folder(out)
        assert res.ok and res.incomplete == [stem]
        assert any("1 task(s) to go, 2 file(s) of them written so far" in n for n in res.notes)
    # with nobody writing, the unlisted files are a problem of an interrupted task
    assert any("an interrupted task" in p for p in verify_folder(out).problems)


def test_a_complete_table_loads_without_a_warning(base: Path) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        df = load(base, "trials")
    assert len(df) == 8 and "partial" not in df.attrs


# ----------------------------------------------------------------------------------------------
# folders that heal
# ----------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("damage", "said"),
    [
        (lambda out: (out / MANIFEST).unlink(), "the manifest is missing: rebuilt it from the scenario and 4 chunk"),
        (
            lambda out: (out / MANIFEST).write_text((out / MANIFEST).read_text()[:80]),
            "the manifest does not parse (",
        ),
        (lambda out: (out / MANIFEST).write_text("[1, 2]"), "the manifest is a JSON list, not an object: rebuilt"),
        (
            lambda out: edit_json(out / MANIFEST, lambda m: m["tasks"].__setitem__(0, m["tasks"][0][:-1] + "9")),
            "the manifest's tasks disagreed with its scenario: rebuilt them from it",
        ),
        (
            lambda out: edit_json(out / MANIFEST, lambda m: m.__setitem__("tables", "trials")),
            "the manifest's tables disagreed with its scenario",
        ),
        (
            lambda out: edit_json(out / MANIFEST, lambda m: m.__setitem__("digest", "0" * 40)),
            "the manifest's digest disagreed with the scenario its files record: rebuilt it",
        ),
    ],
)
def test_a_damaged_manifest_is_rebuilt_on_resume_and_nothing_is_re_run(
    base: Path, out: Path, damage: object, said: str
) -> None:
    damage(out)  # type: ignore[operator]
    stats, notes = run_quietly(out)
    assert stats["trials_run"] == 0, notes
    assert any(said in n for n in notes), notes
    assert verify_folder(out).ok and verify_folder(out).complete == 4
    pd.testing.assert_frame_equal(sorted_table(load(out, "trials")), sorted_table(load(base, "trials")))
    # the rebuilt manifest is the one a clean run writes, but for the code it records
    have, want = json.loads((out / MANIFEST).read_text()), json.loads((base / MANIFEST).read_text())
    assert {k: v for k, v in have.items() if k not in ("code", "code_history")} == {
        k: v for k, v in want.items() if k not in ("code", "code_history")
    }


def test_verify_repair_rebuilds_the_manifest_from_the_recorded_scenario(base: Path, out: Path) -> None:
    (out / MANIFEST).unlink()
    runner = CliRunner()
    res = runner.invoke(app, ["verify", str(out)])
    assert res.exit_code == 1
    assert f"`tdsim verify --repair {out}` rebuilds it from the scenario and the chunk records" in res.stderr
    res = runner.invoke(app, ["verify", str(out), "--repair"])
    assert res.exit_code == 0, res.output
    assert "repaired: the manifest is missing: rebuilt it from the scenario and 4 chunk record(s)" in res.stdout
    assert "4 of 4 task(s) complete and intact" in res.stdout
    # the next run finds nothing to do, and the code check still applies (the version was recorded)
    stats, notes = run_quietly(out)
    assert stats["trials_run"] == 0 and notes == []
    res = runner.invoke(app, ["verify", str(out), "--repair"])
    assert "nothing to repair" in res.stdout


def test_verify_repair_without_an_intact_file_says_what_to_do(out: Path) -> None:
    (out / MANIFEST).unlink()
    for p in (out / "trials").glob("*.parquet"):
        p.write_bytes(b"x")
    for p in (out / "intruders").glob("*.parquet"):
        p.write_bytes(b"x")
    res = CliRunner().invoke(app, ["verify", str(out), "--repair"])
    assert res.exit_code == 1
    assert "no intact chunk file records the scenario" in res.stderr
    assert f"rerun `tdsim run SCENARIO --out {out}`" in res.stderr


def test_a_failed_rebuild_leaves_the_folder_as_it_was(out: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    (out / MANIFEST).unlink()
    real = integrity.write_text_atomic

    def full_disk(path: Path, text: str) -> None:
        if path.name == MANIFEST:
            raise OSError(28, "No space left on device")
        real(path, text)

    monkeypatch.setattr(integrity, "write_text_atomic", full_disk)
    with pytest.raises(RunError, match="No space left on device"):
        run_quietly(out)
    assert not (out / MANIFEST).exists() and len(records(out)) == 4
    monkeypatch.setattr(integrity, "write_text_atomic", real)
    stats, notes = run_quietly(out)
    assert stats["trials_run"] == 0 and "rebuilt" in notes[0]


def test_a_missing_manifest_and_records_of_other_tasks_are_refused(out: Path) -> None:
    (out / MANIFEST).unlink()
    more = SCENARIO.replace("trials: 4", "trials: 6")
    with pytest.raises(RunError, match=r"the manifest is missing; its files were written with run\.trials: 4 -> 6"):
        run_quietly(out, more)


@pytest.mark.parametrize(
    ("edit", "problem"),
    [
        (lambda r: r["files"].__setitem__("trials", []), r"malformed \(files\.trials is list, not an object\)"),
        (
            lambda r: r["files"]["trials"].__setitem__("rows", "2"),
            r"malformed \(files\.trials\.rows is '2', not an int",
        ),
        (lambda r: r["files"]["trials"].__setitem__("bytes", None), r"files\.trials\.bytes is None"),
        (lambda r: r.__setitem__("files", []), r"malformed \('files' is list, not an object\)"),
        (lambda r: r.__setitem__("task", 3), r"malformed \(names task 3"),
    ],
)
def test_a_wrong_typed_record_is_reported_and_its_task_re_run(
    base: Path, out: Path, edit: object, problem: str
) -> None:
    rec = records(out)[0]
    edit_json(rec, edit)
    res = verify_folder(out)
    assert any(rec.name in p and re.search(problem, p) for p in res.problems), res.problems
    stats, notes = run_quietly(out)
    assert stats["trials_run"] == 2  # that task's two trials, nothing else
    assert any("malformed" in n for n in notes)
    assert verify_folder(out).ok
    pd.testing.assert_frame_equal(sorted_table(load(out, "trials")), sorted_table(load(base, "trials")))


def test_verify_checks_the_rows_a_run_checks(out: Path) -> None:
    rec = records(out)[1]
    edit_json(rec, lambda r: r["files"]["trials"].__setitem__("rows", 9))
    problems = verify_folder(out).problems
    assert any("2 rows, its chunk record says 9" in p for p in problems), problems
    assert any("9 trials rows recorded, the task has 2" in p for p in problems), problems
    stats, _ = run_quietly(out)
    assert stats["trials_run"] == 2 and verify_folder(out).ok


def test_the_lock_survives_the_deletion_of_its_file(tmp_path: Path) -> None:
    with FolderLock(tmp_path):
        (tmp_path / LOCK).unlink()
        with pytest.raises(FolderBusy, match=r"in use by another tdsim run \(pid unknown, its lock file was deleted\)"):
            FolderLock(tmp_path).acquire()
        assert integrity.lock_holder(tmp_path) is not None
    with FolderLock(tmp_path):  # released: the next run takes it
        assert (tmp_path / LOCK).read_text().strip() == str(os.getpid())
    assert integrity.lock_holder(tmp_path) is None


def test_a_refused_folder_names_the_settings_that_differ(out: Path) -> None:
    other = SCENARIO.replace("period: 2", "period: 3").replace("horizon: 40", "horizon: 50")
    with pytest.raises(RunError, match=r"\('healing': arrivals\.period: 2\.0 -> 3\.0; run\.horizon: 40\.0 -> 50\.0\)"):
        run_quietly(out, other)


def test_commands_that_read_tables_say_a_table_is_partial(out: Path) -> None:
    records(out)[0].unlink()
    res = CliRunner().invoke(app, ["plot", str(out)])
    assert res.exit_code == 1 and not isinstance(res.exception, IntegrityError)
    assert re.search(r"^error: .*the trials table is partial: 3 of 4 task\(s\) complete", res.stderr), res.stderr
