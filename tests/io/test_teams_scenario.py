"""The team: and intruders: scenario schema: validated before anything runs (field, value, rule),
heterogeneous draws after the arrivals (times and angles unchanged), team columns in the tables."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from tdsim.engine import TeamSpec
from tdsim.io.runner import execute
from tdsim.io.scenario import ScenarioError, parse_scenario
from tdsim.io.trial_specs import trial_rng

BASE = "name: t\narrivals: {process: periodic, period: 2}\nrun: {horizon: 40, trials: 2, seed: 5}\n"


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        ("team: {size: 0}", r"team.size: Input should be greater than or equal to 1 \(got 0\)"),
        ("team: {size: 2, speeds: [1.0, 0]}", r"team.speeds.1: Input should be greater than 0 \(got 0\)"),
        ("team: {size: 2, speeds: [1.0, -1]}", r"team.speeds.1: Input should be greater than 0 \(got -1\)"),
        ("team: {size: 3, start: [[0, 0], [1, 0]]}", r"team.start: 2 points for team.size=3"),
        ("team: {size: 2, assignment: best}", r"team.assignment: value 'best': must be one of independent, optimal"),
        (
            "team: {size: 2, speeds: [1.0, 0.8]}",
            r"defender 1 \(speed 0.8\) against intruders with speed_ratio=0.75.*Assumption \(2a\)",
        ),
        (
            "team: {size: 2}\nintruders: {speed_ratio: {distribution: choice, values: [0.6, 0.8], p: [0.5, 0.5]}}",
            r"defender 0 \(speed 1.0\) against intruders with speed_ratio=0.8.*Assumption \(2a\)",
        ),
        (
            "intruders: {speed_ratio: {distribution: choice, values: [0.6, 0.75], p: [0.5, 0.6]}}",
            r"p=\[0.5, 0.6\]: probabilities must sum to 1",
        ),
        ("intruders: {sensing_radius: {distribution: uniform, low: 1.0, high: 0.5}}", r"low=1.0 > high=0.5"),
    ],
)
def test_bad_team_and_intruder_input_is_refused_before_anything_runs(extra: str, message: str) -> None:
    with pytest.raises(ScenarioError, match=message):
        parse_scenario(BASE + extra)


def test_size_and_assignment_are_sweep_keys() -> None:
    plan = parse_scenario(BASE + "team: {size: [1, 2], assignment: [independent, optimal]}")
    got = [(c.team.size, c.team.assignment) for c in plan.cells]
    assert got == [(1, "independent"), (1, "optimal"), (2, "independent"), (2, "optimal")]
    assert len({c.key for c in plan.cells}) == 4
    assert parse_scenario(BASE).cells[0].team == TeamSpec()  # no team section: the one-defender game


def test_contact_is_a_sweep_key_and_a_single_value_keeps_its_cell_key() -> None:
    plan = parse_scenario(BASE + "team: {size: 2, contact: [pair, intersect]}")
    assert [c.team.contact for c in plan.cells] == ["pair", "intersect"]
    alone = {
        contact: parse_scenario(BASE + f"team: {{size: 2, contact: {contact}}}").cells[0].key
        for contact in ("pair", "intersect")
    }
    assert [c.key for c in plan.cells] == [alone["pair"], alone["intersect"]]
    with pytest.raises(ScenarioError, match=r"team.contact"):
        parse_scenario(BASE + "team: {size: 2, contact: [pair, union]}")


def test_heterogeneous_draws_come_after_the_arrivals() -> None:
    plain = parse_scenario(BASE).cells[0].arrivals.schedule(40.0, trial_rng(5, 0))
    het = parse_scenario(
        BASE + "intruders: {speed_ratio: {distribution: choice, values: [0.6, 0.75], p: [0.5, 0.5]}, "
        "sensing_radius: {distribution: uniform, low: 0.8, high: 1.0}}"
    ).cells[0]
    mixed = het.arrivals.schedule(40.0, trial_rng(5, 0))
    assert [(a.t, a.theta) for a in mixed] == [(a.t, a.theta) for a in plain]
    assert {a.speed_ratio for a in mixed} == {0.6, 0.75}
    assert all(a.sensing_radius is not None and 0.8 <= a.sensing_radius <= 1.0 for a in mixed)


def test_a_team_scenario_runs_and_records_the_team_and_the_intruder_capabilities(tmp_path: Path) -> None:
    text = BASE + (
        "team: {size: [1, 3], assignment: optimal, start: ring, idle: station}\n"
        "intruders: {speed_ratio: {distribution: choice, values: [0.6, 0.75], p: [0.3, 0.7]}}\n"
        "record: [trials, intruders, defender_path]\n"
    )
    plan = parse_scenario(text)
    execute(plan, tmp_path / "out", workers=1, progress=False)
    trials = pd.read_parquet(tmp_path / "out" / "trials")
    intr = pd.read_parquet(tmp_path / "out" / "intruders")
    assert sorted(set(trials.team_size)) == [1, 3] and set(trials.assignment) == {"optimal"}
    assert set(trials.contact) == {"pair"}
    assert set(intr.speed_ratio) == {0.6, 0.75} and set(intr.sensing_radius) == {1.0}
    path = pd.read_parquet(tmp_path / "out" / "defender_path")
    assert set(path.defender) == {0, 1, 2}
    assert np.isin(intr.captured_by, [-1, 0, 1, 2]).all()
