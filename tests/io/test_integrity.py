"""In-process: chunk records and their checks (resume, verify, analysis.load), one writer
per folder, --overwrite removing only what tdsim wrote, code fingerprints, absolute paths,
and the columns older tables lack."""

from __future__ import annotations

import json
import os
import shutil
import sys
from pathlib import Path

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from tdsim.analysis.summaries import load
from tdsim.io import integrity
from tdsim.io.integrity import CHUNKS, LOCK, MANIFEST, FolderLock, IntegrityError, verify_folder
from tdsim.io.runner import RunError, execute
from tdsim.io.scenario import Plan, parse_scenario

SCENARIO = """\
name: integrity
arrivals: {process: periodic, period: 2}
defender: {strategy: [nearest_agent, earliest_breach]}
run: {horizon: 40, trials: 4, seed: 7, chunk: 2}
record: [trials, intruders, events]
"""
TABLES = ("trials", "intruders", "events")
KEYS = {
    "trials": ["cell", "trial"],
    "intruders": ["cell", "trial", "intruder"],
    "events": ["cell", "trial", "t", "kind"],
}


def plan() -> Plan:
    return parse_scenario(SCENARIO)


def read(out: Path, table: str) -> pd.DataFrame:
    df = pd.read_parquet(out / table)
    df = df.drop(columns=[c for c in ("wall_seconds",) if c in df])
    return df.sort_values(KEYS[table], kind="stable").reset_index(drop=True)


@pytest.fixture(scope="module")
def base(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("integrity") / "out"
    execute(plan(), out, workers=1, progress=False)
    return out


def copy_of(base: Path, tmp_path: Path) -> Path:
    dst = tmp_path / "out"
    shutil.copytree(base, dst)
    return dst


def _truncate(p: Path) -> None:
    p.write_bytes(p.read_bytes()[: p.stat().st_size // 2])


def _flip(p: Path) -> None:
    b = bytearray(p.read_bytes())
    b[len(b) // 3] ^= 0x01  # inside the first column chunk's data, not the footer
    p.write_bytes(bytes(b))


FAULTS = {"truncate": _truncate, "delete": Path.unlink, "flip": _flip}


@pytest.mark.parametrize("table", TABLES)
@pytest.mark.parametrize("fault", sorted(FAULTS))
def test_a_damaged_chunk_is_found_refused_and_repaired(base: Path, tmp_path: Path, table: str, fault: str) -> None:
    out = copy_of(base, tmp_path)
    victim = sorted((out / table).glob("*.parquet"))[1]
    FAULTS[fault](victim)
    name = f"{table}/{victim.name}"
    res = verify_folder(out)
    assert not res.ok and any(name in p for p in res.problems), res.problems
    with pytest.raises(IntegrityError, match=name.replace(".", r"\.")):
        load(out, table)
    messages: list[str] = []
    stats = execute(plan(), out, workers=1, progress=False, report=messages.append)
    assert (stats["trials_run"], stats["tasks"]) == (2, 1)
    assert messages and name in messages[0] and "re-running" in messages[0]
    assert verify_folder(out).ok
    for t in TABLES:
        pd.testing.assert_frame_equal(read(out, t), read(base, t))
        load(out, t)


def test_a_missing_or_unreadable_record_reruns_its_task(base: Path, tmp_path: Path) -> None:
    out = copy_of(base, tmp_path)
    records = sorted((out / CHUNKS).glob("*.json"))
    records[0].unlink()
    records[1].write_text("{not json")
    res = verify_folder(out)
    assert len(res.incomplete) == 1 and any("does not parse" in p for p in res.problems)
    stats = execute(plan(), out, workers=1, progress=False)
    assert stats["tasks"] == 2
    assert verify_folder(out).ok


def test_a_foreign_file_is_refused_by_run_and_load(base: Path, tmp_path: Path) -> None:
    out = copy_of(base, tmp_path)
    shutil.copy(sorted((out / "trials").glob("*.parquet"))[0], out / "trials" / "extra.parquet")
    with pytest.raises(RunError, match=r"files this run did not write: trials/extra\.parquet"):
        execute(plan(), out, workers=1, progress=False)
    with pytest.raises(IntegrityError, match=r"trials/extra\.parquet: not listed"):
        load(out, "trials")


def test_a_second_writer_is_refused_naming_the_holder(base: Path, tmp_path: Path) -> None:
    out = copy_of(base, tmp_path)
    before = sorted(p.name for p in (out / "trials").iterdir())
    with FolderLock(out), pytest.raises(RunError, match=rf"in use by another tdsim run \(pid {os.getpid()}\)"):
        execute(plan(), out, workers=1, progress=False, overwrite=True)
    assert sorted(p.name for p in (out / "trials").iterdir()) == before
    assert (out / MANIFEST).exists()


def test_a_stale_lock_of_a_dead_process_is_taken_over(base: Path, tmp_path: Path) -> None:
    out = copy_of(base, tmp_path)
    (out / LOCK).write_text("999999999\n")  # a pid that holds no lock: its process is gone
    assert integrity.lock_holder(out) is None
    execute(plan(), out, workers=1, progress=False)
    assert (out / LOCK).read_text().strip() == str(os.getpid())


def test_overwrite_removes_only_what_tdsim_recorded(base: Path, tmp_path: Path) -> None:
    out = copy_of(base, tmp_path)
    (out / "notes.txt").write_text("mine")
    (out / "figures").mkdir()
    (out / "figures" / "a.png").write_text("x")
    other = parse_scenario(SCENARIO.replace("seed: 7", "seed: 8"))
    execute(other, out, workers=1, progress=False, overwrite=True)
    assert (out / "notes.txt").read_text() == "mine" and (out / "figures" / "a.png").exists()
    assert set(pd.read_parquet(out / "trials").seed) == {8}
    assert verify_folder(out).ok
    # a folder tdsim did not create: nothing is removed
    alien = tmp_path / "alien"
    (alien / "trials").mkdir(parents=True)
    (alien / "trials" / "data.parquet").write_text("someone else's")
    with pytest.raises(RunError, match=r"without a manifest.*nothing was removed"):
        execute(plan(), alien, workers=1, progress=False, overwrite=True)
    assert (alien / "trials" / "data.parquet").read_text() == "someone else's"


PLUGIN = """
from tdsim.strategies import DecisionContext


class FirstCapturable:
    name = "first_capturable"

    def choose(self, ctx: DecisionContext) -> int | None:
        for c in ctx.candidates:
            if ctx.capturable(c.id):
                return c.id
        return None
"""


def test_resume_refuses_a_folder_written_by_other_code(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    mod = tmp_path / "plug_issue15.py"
    mod.write_text(PLUGIN)
    monkeypatch.syspath_prepend(str(tmp_path))
    text = SCENARIO.replace("[nearest_agent, earliest_breach]", "'plug_issue15:FirstCapturable'")
    out = tmp_path / "out"
    execute(parse_scenario(text), out, workers=1, progress=False)
    man = json.loads((out / MANIFEST).read_text())
    assert set(man["code"]["plugins"]) == {"plug_issue15:FirstCapturable"} and man["code"]["tdsim_source"]
    (out / CHUNKS / sorted(os.listdir(out / CHUNKS))[0]).unlink()  # a task left to resume
    mod.write_text(PLUGIN + "\n# edited\n")
    with pytest.raises(RunError, match=r"plug-in strategy plug_issue15:FirstCapturable changed.*--allow-code-change"):
        execute(parse_scenario(text), out, workers=1, progress=False)
    stats = execute(parse_scenario(text), out, workers=1, progress=False, allow_code_change=True)
    assert stats["tasks"] == 1
    assert len(json.loads((out / MANIFEST).read_text())["code_history"]) == 1
    # tdsim's own source counts too
    monkeypatch.setattr(integrity, "tdsim_source_fingerprint", lambda: "other")
    with pytest.raises(RunError, match="tdsim source files changed"):
        execute(parse_scenario(text), out, workers=1, progress=False)


def test_relative_out_is_made_absolute_and_workers_are_capped(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    stats = execute(plan(), Path("rel"), workers=8, progress=False)
    assert stats["out"] == str(tmp_path / "rel")
    assert (stats["batches"], stats["workers"]) == (2, 2)  # no more workers than batches of work
    rec = json.loads(sorted((tmp_path / "rel" / CHUNKS).glob("*.json"))[0].read_text())
    assert set(rec["files"]) == set(TABLES) and all(not Path(e["path"]).is_absolute() for e in rec["files"].values())


def test_load_fills_columns_that_older_tables_lack(tmp_path: Path) -> None:
    labels = {"scenario": ["old"] * 2, "cell": ["c"] * 2, "strategy": ["s"] * 2, "weight": [0.5] * 2}
    labels |= {"period": [2.0] * 2, "trial": [0, 1]}
    old = {
        "intruders": {**labels, "intruder": [0, 1], "outcome": ["captured", "breached"]},
        "defender_path": {**labels, "seg": [0, 1], "t_start": [0.0, 1.0]},
        "events": {**labels, "t": [0.0, 1.0], "kind": ["arrival", "capture"], "intruder": [0, 0]},
    }
    for table, cols in old.items():
        (tmp_path / table).mkdir()
        pq.write_table(pa.table(cols), tmp_path / table / "old.parquet")
    assert list(load(tmp_path, "intruders").captured_by) == [-1, -1]
    assert list(load(tmp_path, "defender_path").defender) == [0, 0]
    assert list(load(tmp_path, "events").defender) == [-1, -1]
    assert load(tmp_path, "events").defender.dtype == "int64"
    assert list(load(tmp_path, "intruders", columns=["intruder", "captured_by"]).columns) == ["intruder", "captured_by"]
    with pytest.raises(ValueError, match="not in the intruders table"):
        load(tmp_path, "intruders", columns=["nope"])


def test_load_fills_nulls_written_before_the_engine_filled_a_column(base: Path) -> None:
    df = load(base, "intruders")
    assert df.captured_by.notna().all() and df.captured_by.dtype == "int64"


@pytest.mark.skipif(sys.platform != "linux", reason="flock semantics checked on Linux")
def test_lock_holder_reports_a_live_holder(tmp_path: Path) -> None:
    with FolderLock(tmp_path):
        assert integrity.lock_holder(tmp_path) == str(os.getpid())
    assert integrity.lock_holder(tmp_path) is None


def test_a_failed_text_write_keeps_the_old_file_and_leaves_no_temporary(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    path = tmp_path / "rows.csv"
    integrity.write_text_atomic(path, "old\n")

    def fail(src: object, dst: object) -> None:
        raise OSError("disk full (injected)")

    monkeypatch.setattr(integrity.os, "replace", fail)
    with pytest.raises(OSError, match="injected"):
        integrity.write_text_atomic(path, "new\n")
    assert path.read_text() == "old\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["rows.csv"]
