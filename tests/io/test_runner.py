"""Tests of tdsim.io.runner.execute: Parquet datasets, metadata, resume, determinism across workers."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.dataset as ds
import pyarrow.parquet as pq
import pytest

from tdsim import __version__
from tdsim.engine import Diverged, Game, TrialSpec, run_trial
from tdsim.io.runner import RunError, batches, execute, tasks
from tdsim.io.scenario import Plan, parse_scenario
from tdsim.io.trial_specs import trial_rng
from tdsim.strategies import make_strategy

SCENARIO = """\
name: tiny
game: {target_radius: 4, sensing_radius: 1, tsr_width: 5, speed_ratio: 0.75}
arrivals: {process: periodic, period: 2}
defender: {strategy: [nearest_agent, earliest_breach]}
run: {horizon: 40, trials: 4, seed: 7, chunk: 2}
record: [trials, intruders]
"""

LABELS = ["scenario", "cell", "strategy", "weight", "period", "trial"]
TRIALS_COLUMNS = [
    *LABELS,
    "seed",
    "planner",
    "replan",
    "arrivals",
    "angles",
    "angle_candidates",
    "target_radius",
    "sensing_radius",
    "tsr_width",
    "speed_ratio",
    "team_size",
    "assignment",
    "contact",
    "capture_point",
    "idle_radius",
    "decline_threshold",
    "warning_time",
    "warned_idle",
    "horizon",
    "n_arrived",
    "n_captured",
    "n_breached",
    "n_escaped",
    "n_active",
    "capture_fraction",
    "plan_deviations",
    "events",
    "epochs",
    "solves",
    "wall_seconds",
]
INTRUDERS_COLUMNS = [
    *LABELS,
    "intruder",
    "t_arrival",
    "theta_arrival",
    "outcome",
    "t_end",
    "x_end",
    "y_end",
    "t_sensed",
    "t_engaged",
    "captured_by",
    "speed_ratio",
    "sensing_radius",
]
KEYS = {"trials": ["cell", "trial"], "intruders": ["cell", "trial", "intruder"]}


def plan() -> Plan:
    return parse_scenario(SCENARIO)


def read(out: Path, table: str, drop_wall: bool = True) -> pd.DataFrame:
    df = pd.read_parquet(out / table)
    if drop_wall and "wall_seconds" in df:
        df = df.drop(columns=["wall_seconds"])
    return df.sort_values(KEYS[table]).reset_index(drop=True)


def files(out: Path) -> dict[str, int]:
    """Every data file under out, with its modification time."""
    return {str(p.relative_to(out)): p.stat().st_mtime_ns for p in sorted(out.rglob("*.parquet"))}


@pytest.fixture(scope="module")
def base_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, object]]:
    out = tmp_path_factory.mktemp("run") / "out"
    stats = execute(plan(), out, workers=1, progress=False)
    return out, stats


def copy_of(base: Path, tmp_path: Path) -> Path:
    dst = tmp_path / "out"
    shutil.copytree(base, dst)
    return dst


# --------------------------------------------------------------------------------------
# layout, columns, metadata
# --------------------------------------------------------------------------------------


def test_datasets_and_columns(base_run: tuple[Path, dict[str, object]]) -> None:
    out, stats = base_run
    p = plan()
    assert stats["trials_run"] == 8 and stats["trials_skipped"] == 0 and stats["tasks"] == 4
    stems = sorted(t.stem for t in tasks(p))
    assert len(stems) == 4  # 2 cells x (4 trials / chunk 2)
    for table in ("trials", "intruders"):
        names = sorted(f.name for f in (out / table).iterdir())
        assert names == [f"{s}.parquet" for s in stems]  # no temporaries left behind
    assert not (out / "events").exists() and not (out / "defender_path").exists()
    trials = pd.read_parquet(out / "trials")
    intr = pd.read_parquet(out / "intruders")
    assert list(trials.columns) == TRIALS_COLUMNS
    assert list(intr.columns) == INTRUDERS_COLUMNS
    assert len(trials) == 8
    assert sorted(zip(trials.cell, trials.trial, strict=True)) == sorted((c.key, i) for c in p.cells for i in range(4))
    assert set(trials.scenario) == {"tiny"} and set(trials.seed) == {7}
    assert set(trials.strategy) == {"nearest_agent", "earliest_breach"}
    assert dict(zip(trials.strategy, trials.weight, strict=True)) == {
        "nearest_agent": 1.0,
        "earliest_breach": 0.0,
    }
    assert set(trials.period) == {2.0} and set(trials.planner) == {"safe"}
    assert set(trials.arrivals) == {"periodic(T=2)"} and set(trials.horizon) == {40.0}
    assert set(trials.angles) == {"uniform"}
    game = trials[["target_radius", "sensing_radius", "tsr_width", "speed_ratio"]].drop_duplicates()
    assert game.to_numpy().tolist() == [[4.0, 1.0, 5.0, 0.75]]
    assert (trials.n_arrived == 20).all()
    total = trials.n_captured + trials.n_breached + trials.n_escaped + trials.n_active
    assert (total == trials.n_arrived).all()
    assert np.allclose(trials.capture_fraction, trials.n_captured / trials.n_arrived)
    assert len(intr) == int(trials.n_arrived.sum())
    counts = intr.groupby(["cell", "trial"]).size()
    assert (counts == 20).all()
    assert set(intr.outcome) <= {"captured", "breached", "escaped", "active"}


def test_schema_metadata(base_run: tuple[Path, dict[str, object]]) -> None:
    out, _ = base_run
    p = plan()
    for table in ("trials", "intruders"):
        md = ds.dataset(out / table, format="parquet").schema.metadata
        assert md is not None
        assert md[b"tdsim.version"] == __version__.encode()
        assert md[b"tdsim.scenario"] == p.text.encode()
        assert parse_scenario(md[b"tdsim.scenario"].decode()).cells == p.cells
        for f in (out / table).iterdir():
            fmd = pq.read_schema(f).metadata
            assert fmd[b"tdsim.version"] == __version__.encode()
            assert fmd[b"tdsim.scenario"] == p.text.encode()


def test_results_match_direct_trials_and_common_random_numbers(
    base_run: tuple[Path, dict[str, object]],
) -> None:
    out, _ = base_run
    p = plan()
    trials = read(out, "trials")
    intr = read(out, "intruders")
    for cell in p.cells:
        for i in (0, 3):
            spec = TrialSpec(
                cell.params,
                cell.arrivals,
                make_strategy(cell.strategy, cell.weight),
                40.0,
                cell.options,
            )
            res = run_trial(spec, trial_rng(7, i))
            row = trials[(trials.cell == cell.key) & (trials.trial == i)].iloc[0]
            for k in (
                "n_arrived",
                "n_captured",
                "n_breached",
                "n_escaped",
                "n_active",
                "events",
                "epochs",
                "solves",
            ):
                assert row[k] == res.summary[k]
    # trial i's stream is the i-th child of SeedSequence(seed): the same arrivals in every cell
    assert trial_rng(7, 2).random() == np.random.default_rng(np.random.SeedSequence(7).spawn(4)[2]).random()
    a, b = (intr[intr.cell == c.key].reset_index(drop=True) for c in p.cells)
    assert a.t_arrival.equals(b.t_arrival) and a.theta_arrival.equals(b.theta_arrival)


# --------------------------------------------------------------------------------------
# resume
# --------------------------------------------------------------------------------------


def test_rerun_skips_everything(base_run: tuple[Path, dict[str, object]], tmp_path: Path) -> None:
    out = copy_of(base_run[0], tmp_path)
    before = files(out)
    stats = execute(plan(), out, workers=1, progress=False)
    assert (stats["trials_run"], stats["trials_skipped"], stats["tasks"]) == (0, 8, 0)
    assert files(out) == before


def test_deleting_a_trials_file_reruns_exactly_that_chunk(
    base_run: tuple[Path, dict[str, object]], tmp_path: Path
) -> None:
    base = base_run[0]
    out = copy_of(base, tmp_path)
    victim = sorted((out / "trials").iterdir())[1]
    stem = victim.stem
    before = files(out)
    victim.unlink()
    stats = execute(plan(), out, workers=1, progress=False)
    assert (stats["trials_run"], stats["trials_skipped"], stats["tasks"]) == (2, 6, 1)
    after = files(out)
    assert sorted(after) == sorted(before)
    changed = {k for k in after if after[k] != before[k]}
    assert changed == {f"trials/{stem}.parquet", f"intruders/{stem}.parquet"}
    for table in ("trials", "intruders"):
        pd.testing.assert_frame_equal(read(out, table), read(base, table))


def test_workers_one_and_two_agree(base_run: tuple[Path, dict[str, object]], tmp_path: Path) -> None:
    base = base_run[0]
    out2 = tmp_path / "w2"
    stats = execute(plan(), out2, workers=2, progress=False)
    assert stats["trials_run"] == 8
    assert sorted(p.name for p in (out2 / "trials").iterdir()) == sorted(p.name for p in (base / "trials").iterdir())
    for table in ("trials", "intruders"):
        pd.testing.assert_frame_equal(read(out2, table), read(base, table))


def test_different_scenario_into_the_same_folder(base_run: tuple[Path, dict[str, object]], tmp_path: Path) -> None:
    out = copy_of(base_run[0], tmp_path)
    before = files(out)
    other = parse_scenario(SCENARIO.replace("seed: 7", "seed: 8"))
    # the refusal names the settings that differ
    with pytest.raises(
        RunError, match=r"holds results of a different scenario or settings \('tiny': run\.seed: 7 -> 8\)"
    ):
        execute(other, out, workers=1, progress=False)
    renamed = parse_scenario(SCENARIO.replace("name: tiny", "name: tiny2"))
    with pytest.raises(RunError, match=r"different scenario.*name: 'tiny' -> 'tiny2'"):
        execute(renamed, out, workers=1, progress=False)
    assert files(out) == before
    # without a manifest, another scenario's results are not adopted: the files' own scenario says so
    (out / "_tdsim_run.json").unlink()
    with pytest.raises(RunError, match=r"the manifest is missing; its files were written with run\.seed: 7 -> 8"):
        execute(other, out, workers=1, progress=False)
    # ... and the same scenario's are: the manifest is rebuilt, nothing is re-run
    notes: list[str] = []
    stats = execute(plan(), out, workers=1, progress=False, report=notes.append)
    assert stats["trials_run"] == 0 and notes == [
        "the manifest is missing: rebuilt it from the scenario and 4 chunk record(s)"
    ]
    # --overwrite discards the old run
    stats = execute(other, out, workers=1, progress=False, overwrite=True)
    assert stats["trials_run"] == 8
    assert set(pd.read_parquet(out / "trials").seed) == {8}


# --------------------------------------------------------------------------------------
# lockstep batches
# --------------------------------------------------------------------------------------

LOCKSTEP = """\
name: lockstep
game: {target_radius: 4, sensing_radius: 1, tsr_width: 5, speed_ratio: 0.75}
arrivals: {process: periodic, period: [1, 3]}
defender: {strategy: weighted_distance, weight: [0, 0.5, 1]}
run: {horizon: 120, trials: 3, seed: 5, chunk: 2}
record: [trials, intruders, events, defender_path]
"""


def test_batches_group_the_weights_of_one_period_and_trial_range() -> None:
    p = parse_scenario(LOCKSTEP)
    b = batches(tasks(p))
    # 2 periods x 2 trial ranges, each batch holding the three weights
    assert len(b) == 4
    for batch in b:
        cells = [t.cell for t in batch.tasks]
        assert sorted(c.weight for c in cells) == [0.0, 0.5, 1.0]  # type: ignore[type-var]
        assert len({(c.period, t.start, t.stop) for c, t in zip(cells, batch.tasks, strict=True)}) == 1
    assert sum(x.n_trials for x in b) == p.n_trials
    assert [len(x.tasks) for x in batches(tasks(p), lockstep=False)] == [1] * 12


def test_impure_strategies_get_batches_of_their_own() -> None:
    # a user strategy that does not declare itself pure runs alone; the built-in weights still pair up
    text = LOCKSTEP.replace(
        "strategy: weighted_distance", "strategy: [weighted_distance, tests.support.strategy_plugin:Weighted]"
    )
    p = parse_scenario(text.replace("weight: [0, 0.5, 1]", "weight: [0, 1]"))
    sizes = sorted(len(b.tasks) for b in batches(tasks(p)))
    assert sizes == [1] * 8 + [2] * 4


def test_lockstep_sweep_equals_separate_sweep(tmp_path: Path) -> None:
    p = parse_scenario(LOCKSTEP)
    # the sweep holds both kinds of batch: trial 0 at T = 1 splits, T = 3 agrees throughout
    for period, splits in ((1.0, True), (3.0, False)):
        specs = [
            TrialSpec(c.params, c.arrivals, make_strategy(c.strategy, c.weight), 120.0, c.options)
            for c in p.cells
            if c.period == period
        ]
        game = Game(specs[0], trial_rng(5, 0), [s.strategy for s in specs])
        if splits:
            with pytest.raises(Diverged):
                game.play()
        else:
            game.play()
    a = execute(p, tmp_path / "a", workers=1, progress=False)
    b = execute(p, tmp_path / "b", workers=1, progress=False, lockstep=False)
    assert (a["batches"], b["batches"], a["trials_run"], b["trials_run"]) == (4, 12, 18, 18)
    keys = {**KEYS, "events": ["cell", "trial", "t", "kind", "intruder"], "defender_path": ["cell", "trial", "seg"]}
    for table in ("trials", "intruders", "events", "defender_path"):
        da, db = (
            pd.read_parquet(root / table).drop(columns=["wall_seconds"], errors="ignore").sort_values(keys[table])
            for root in (tmp_path / "a", tmp_path / "b")
        )
        pd.testing.assert_frame_equal(da.reset_index(drop=True), db.reset_index(drop=True))
    # a batch whose members are partly done resumes with the missing member only
    victim = sorted((tmp_path / "a" / "trials").glob("*.parquet"))[0]
    victim.unlink()
    again = execute(p, tmp_path / "a", workers=1, progress=False)
    assert (again["trials_run"], again["batches"]) == (2, 1)
    pd.testing.assert_frame_equal(read(tmp_path / "a", "trials"), read(tmp_path / "b", "trials"))
