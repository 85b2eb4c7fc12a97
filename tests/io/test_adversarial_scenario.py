"""Scenario files with worst-case angles: ``arrivals: {angles: {distribution: adversarial, candidates: K}}``."""

from __future__ import annotations

import math
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from tdsim.analysis.summaries import load
from tdsim.io.records import to_arrow
from tdsim.io.runner import execute
from tdsim.io.scenario import ScenarioError, parse_scenario
from tdsim.model.arrivals import AdversarialAngles, SequentialArrivals

BASE = "name: t\narrivals: {process: periodic, period: 2, angles: {distribution: adversarial"


def test_adversarial_angles_from_a_file() -> None:
    cell = parse_scenario(BASE + ", candidates: 90}}\n").cells[0]
    assert cell.arrivals.angles == AdversarialAngles(90)  # type: ignore[attr-defined]
    default = parse_scenario(BASE + "}}\n").cells[0]
    assert default.arrivals.angles == AdversarialAngles(360)  # type: ignore[attr-defined]
    assert default.key != cell.key  # the count enters the key
    seq = parse_scenario(
        "name: s\narrivals: {process: sequential, count: 3, angles: {distribution: adversarial}}\n"
    ).cells[0]
    assert isinstance(seq.arrivals, SequentialArrivals) and seq.arrivals.angles == AdversarialAngles()


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            "name: t\narrivals: {process: periodic, period: 2, angles: {candidates: 8}}\n",
            "'candidates' is an option of distribution 'adversarial', not of 'uniform'",
        ),
        (BASE + ", candidates: 0}}\n", r"arrivals\.angles\.candidates.*greater than or equal to 1"),
        (BASE + ", candidates: 2.5}}\n", r"arrivals\.angles\.candidates"),
        (
            "name: t\narrivals: {process: periodic, period: 2, angles: {distribution: worst}}\n",
            r"arrivals\.angles\.distribution.*'uniform', 'von_mises' or 'adversarial'",
        ),
    ],
)
def test_bad_angles_are_refused_naming_the_field(text: str, message: str) -> None:
    with pytest.raises(ScenarioError, match=message):
        parse_scenario(text)


def test_uniform_and_von_mises_cell_keys_do_not_move() -> None:
    # the keys hash the angles as before the adversarial distribution existed (values from then)
    assert parse_scenario("name: t\narrivals: {process: periodic, period: 2}\n").cells[0].key == "8e5f1fe36350"
    vm = "name: t\narrivals: {process: periodic, period: 2, angles: {distribution: von_mises, mu: 1, kappa: 2}}\n"
    assert parse_scenario(vm + "team: {size: 3}\n").cells[0].key == "fe7ddc231cf2"


def test_a_run_records_the_distribution(tmp_path: Path) -> None:
    text = (
        "name: t\narrivals: {process: periodic, period: 4, angles: {distribution: adversarial, candidates: 12}}\n"
        "team: {size: 2}\nrun: {trials: 2, horizon: 30, seed: 1}\nrecord: [trials, intruders]\n"
    )
    f = tmp_path / "s.yaml"
    f.write_text(text)
    from tdsim.io.scenario import load_scenario

    execute(load_scenario(f), tmp_path / "out", workers=1)
    tr = load(tmp_path / "out", "trials")
    assert list(tr["angles"]) == ["adversarial", "adversarial"]
    th = load(tmp_path / "out", "intruders")["theta_arrival"]
    assert th.notna().all() and len(th) == 2 * 8


SWEEP = (
    "name: s\narrivals: {process: periodic, period: 8, angles: [{distribution: uniform}, "
    "{distribution: adversarial, candidates: 36}]}\nrun: {trials: 2, horizon: 60, seed: 4}\n"
    "record: [trials, intruders]\n"
)


def test_angles_sweep_pairs_distributions_by_trial(tmp_path: Path) -> None:
    """A list of angle distributions is a sweep: one cell each, the same arrival times in trial i."""
    from tdsim.io.scenario import load_scenario

    plan = parse_scenario(SWEEP)
    assert [type(c.arrivals.angles).__name__ for c in plan.cells] == ["UniformAngles", "AdversarialAngles"]  # type: ignore[attr-defined]
    assert len({c.key for c in plan.cells}) == 2
    f = tmp_path / "s.yaml"
    f.write_text(SWEEP)
    execute(load_scenario(f), tmp_path / "out", workers=1)
    trials, intruders = load(tmp_path / "out", "trials"), load(tmp_path / "out", "intruders")
    assert sorted(trials["angles"]) == ["adversarial", "adversarial", "uniform", "uniform"]
    by_cell = {cell: g.sort_values(["trial", "intruder"]) for cell, g in intruders.groupby("cell")}
    uniform, adversarial = (by_cell[c.key] for c in plan.cells)
    assert uniform["t_arrival"].tolist() == adversarial["t_arrival"].tolist()
    assert uniform["theta_arrival"].tolist() != adversarial["theta_arrival"].tolist()


@pytest.mark.parametrize(
    ("angles", "message"),
    [
        ("[]", r"arrivals\.angles: empty list"),
        (
            "[{distribution: adversarial}, {distribution: adversarial, candidates: 360}]",
            r"arrivals\.angles: the list gives .* twice",
        ),
        ("[{distribution: uniform}, {distribution: adversarial, candidates: 0}]", r"arrivals\.angles\.1\.candidates"),
    ],
)
def test_bad_angle_sweeps_are_refused_naming_the_entry(angles: str, message: str) -> None:
    with pytest.raises(ScenarioError, match=message):
        parse_scenario(f"name: s\narrivals: {{process: periodic, period: 8, angles: {angles}}}\n")


def test_a_warning_time_is_refused_when_any_swept_distribution_is_adversarial() -> None:
    text = SWEEP + "defender: {warning_time: 4}\n"
    with pytest.raises(ScenarioError, match=r"defender\.warning_time=4\.0: adversarial angles"):
        parse_scenario(text)


CANDIDATE_SWEEP = (
    "name: k\narrivals: {process: periodic, period: 8, angles: [{distribution: adversarial, candidates: 360}, "
    "{distribution: adversarial, candidates: 359}, {distribution: uniform}]}\n"
    "run: {trials: 2, horizon: 40, seed: 3}\nrecord: [trials]\n"
)


def test_a_candidate_sweep_records_each_cells_count(tmp_path: Path) -> None:
    """Cells that differ only in the candidate count are told apart by trials.angle_candidates (an
    Arrow int64, null for angles that are not adversarial: NaN once read)."""
    plan = parse_scenario(CANDIDATE_SWEEP)
    execute(plan, tmp_path / "out", workers=1, progress=False)
    tr = load(tmp_path / "out", "trials")
    by_cell = {cell: g["angle_candidates"] for cell, g in tr.groupby("cell")}
    k360, k359, uniform = (by_cell[c.key] for c in plan.cells)
    assert k360.tolist() == [360.0, 360.0] and k359.tolist() == [359.0, 359.0]
    assert uniform.isna().all() and len(uniform) == 2
    files = sorted((tmp_path / "out" / "trials").glob("*.parquet"))
    arrow = pa.concat_tables([pq.read_table(f) for f in files])
    assert arrow.schema.field("angle_candidates").type == pa.int64()
    assert arrow.column("angle_candidates").null_count == 2  # the uniform cell's two trials
    alone = load(tmp_path / "out", "trials", columns=["cell", "angle_candidates"])
    adversarial = alone[alone["cell"] == plan.cells[0].key]["angle_candidates"]
    assert adversarial.tolist() == [360, 360]
    back = to_arrow("trials", {c: tr[c].tolist() for c in tr.columns})  # the NaN of a frame read back
    assert back.column("angle_candidates").to_pylist() == [_int_or_none(v) for v in tr["angle_candidates"]]
    assert back.column("angle_candidates").null_count == 2


def _int_or_none(value: float) -> int | None:
    return None if math.isnan(value) else int(value)


def test_trials_written_before_the_count_was_recorded_read_it_as_na(tmp_path: Path) -> None:
    execute(parse_scenario(CANDIDATE_SWEEP), tmp_path / "out", workers=1, progress=False)
    old = tmp_path / "old"
    (old / "trials").mkdir(parents=True)
    for f in sorted((tmp_path / "out" / "trials").glob("*.parquet")):
        pq.write_table(pq.read_table(f).drop(["angle_candidates"]), old / "trials" / f.name)
    tr = load(old, "trials")  # a folder without tdsim's records: its files are read as they are
    assert "angle_candidates" in tr.columns and tr["angle_candidates"].isna().all() and len(tr) == 6
    assert sorted(set(tr["angles"])) == ["adversarial", "uniform"]
    part = load(old, "trials", columns=["cell", "angle_candidates"])
    assert list(part.columns) == ["cell", "angle_candidates"] and part["angle_candidates"].isna().all()
