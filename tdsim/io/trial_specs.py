"""A cell's trial as `tdsim run` plays it: the translation of a scenario's cell into the engine's `TrialSpec`.

Trial i of a run meets the random stream ``trial_rng(seed, i)`` (the i-th child of the run's seed),
plays ``cell_spec(cell, ...)`` with the cell's strategy (`cell_strategy`), and its ``trials`` row
gets the cell's columns (`trial_columns`). The runner, the learning environments and the studies
all build trials here, so trial i is the same game wherever it is played.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from tdsim.engine import Strategy, TrialSpec
from tdsim.io.scenario import Cell
from tdsim.strategies import make_strategy, strategy_weight

__all__ = ["cell_spec", "cell_strategy", "trial_columns", "trial_rng"]


def trial_rng(seed: int, trial: int) -> np.random.Generator:
    """Trial i's stream: the i-th child of SeedSequence(seed) (``spawn_key=(i,)``)."""
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(trial,)))


def cell_spec(cell: Cell, plan_name: str, trial: int, horizon: float, strategy: Strategy | None = None) -> TrialSpec:
    """Trial ``trial`` of a cell as `tdsim run` plays it (play it with ``trial_rng(seed, trial)``).

    ``strategy``: the decider (default: the cell's strategy); the labels name it.
    """
    if strategy is None:
        strategy = cell_strategy(cell)
    labels = {
        "scenario": plan_name,
        "cell": cell.key,
        "strategy": strategy.name,
        "weight": strategy_weight(strategy),
        "period": cell.period,
        "trial": trial,
    }
    return TrialSpec(cell.params, cell.arrivals, strategy, horizon, cell.options, labels, cell.team)


def cell_strategy(cell: Cell) -> Strategy:
    """A fresh instance of the cell's strategy (its name, weight and further options)."""
    return make_strategy(cell.strategy, cell.weight, **dict(cell.strategy_options))


def trial_columns(cell: Cell, seed: int) -> dict[str, list[Any]]:
    """The columns `tdsim run` adds to a trial's ``trials`` row: seed, planner, replan, arrivals, game,
    idle_radius and decline_threshold (NaN when the cell has none), warning_time and warned_idle."""
    r = cell.options.idle_radius
    return {
        "idle_radius": [math.nan if r is None else float(r)],
        "decline_threshold": [dict(cell.strategy_options).get("decline_threshold", math.nan)],
        "warning_time": [float(cell.options.warning_time)],
        "warned_idle": [cell.options.warned_idle],
        "seed": [seed],
        "planner": [cell.options.planner],
        "replan": [cell.options.replan],
        "arrivals": [cell.arrivals_label],
        **{name: [v] for name, v in cell.params.as_dict().items()},
    }
