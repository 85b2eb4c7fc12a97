"""The cell-to-`TrialSpec` translation (tdsim.io.trial_specs): the runner plays what it builds, and
the names the runner exposed still name the same functions."""

from __future__ import annotations

import math

import tdsim.io.runner as runner
from tdsim.io import trial_specs
from tdsim.io.scenario import parse_scenario

SCENARIO = """
name: specs
game: {target_radius: 4, sensing_radius: 1, tsr_width: 5, speed_ratio: 0.75}
arrivals: {process: periodic, period: 2}
defender: {strategy: weighted_distance, weight: [0.25, 0.5]}
run: {horizon: 30, trials: 2, seed: 5}
"""


def test_the_runner_uses_these_functions() -> None:
    for name in trial_specs.__all__:
        assert getattr(runner, name) is getattr(trial_specs, name)


def test_a_cell_s_spec_labels_and_columns() -> None:
    plan = parse_scenario(SCENARIO)
    cell = plan.cells[1]
    spec = trial_specs.cell_spec(cell, plan.scenario.name, 1, 30.0)
    assert spec.labels == {
        "scenario": "specs",
        "cell": cell.key,
        "strategy": "weighted_distance",
        "weight": 0.5,
        "period": 2.0,
        "trial": 1,
    }
    assert (spec.params, spec.arrivals, spec.horizon) == (cell.params, cell.arrivals, 30.0)
    columns = trial_specs.trial_columns(cell, 5)
    assert columns["seed"] == [5] and math.isnan(columns["idle_radius"][0])
    assert trial_specs.trial_rng(5, 1).random() == trial_specs.trial_rng(5, 1).random()
    assert trial_specs.trial_rng(5, 1).random() != trial_specs.trial_rng(5, 0).random()
