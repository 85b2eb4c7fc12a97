"""Idle flights of a team keep out of the intruders a teammate is about to engage (`tdsim.engine.idle_paths`)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from tdsim.engine import EngineOptions, TeamSpec, TrialSpec, run_trial
from tdsim.model.arrivals import PeriodicArrivals
from tdsim.model.params import PAPER_PARAMS
from tdsim.strategies import make_strategy


def _trial(size: int, period: float, seed: int, horizon: float = 600.0) -> tuple[pd.DataFrame, pd.DataFrame, dict]:
    spec = TrialSpec(
        PAPER_PARAMS,
        PeriodicArrivals(period),
        make_strategy("weighted_distance", 0.25),
        horizon,
        EngineOptions(record_events=True, record_path=True),
        team=TeamSpec(size=size, assignment="optimal"),
    )
    res = run_trial(spec, np.random.default_rng(seed))
    return pd.DataFrame(res.tables["events"]), pd.DataFrame(res.tables["defender_path"]), res.summary


def _idle_contacts_with_reserved(ev: pd.DataFrame, path: pd.DataFrame) -> int:
    """Contacts in which an intruder that a teammate had planned to engage senses a defender on a moving idle leg."""
    n = 0
    for s in ev[ev["kind"] == "sensed"].to_dict("records"):
        plans = ev[(ev["kind"] == "plan") & (ev["intruder"] == s["intruder"]) & (ev["t"] <= s["t"])]
        if not len(plans) or int(plans["defender"].iloc[-1]) == int(s["defender"]):
            continue
        legs = path[(path["defender"] == s["defender"]) & (path["t_start"] < s["t"]) & (path["t_end"] >= s["t"])]
        moving = legs[(legs["mode"] == "idle") & ((legs["vx"] != 0) | (legs["vy"] != 0))]
        n += len(moving)
    return n


@pytest.mark.parametrize(("size", "period", "seed"), [(3, 6.0, 1), (4, 6.0, 2), (3, 7.0, 3)])
def test_no_moving_idle_leg_is_sensed_by_a_reserved_intruder(size: int, period: float, seed: int) -> None:
    ev, path, summary = _trial(size, period, seed)
    assert summary["n_arrived"] > 80
    assert _idle_contacts_with_reserved(ev, path) == 0
    assert summary["plan_deviations"] == 0


def test_a_guarded_hold_is_followed_by_a_new_decision() -> None:
    # somewhere in these trials an idle flight is cut short: the defender holds, then decides again
    holds = 0
    for seed in range(4):
        ev, path, _ = _trial(3, 6.0, seed, 400.0)
        idle = path[path["mode"] == "idle"]
        for d, legs in idle.groupby("defender"):
            for leg in legs.to_dict("records"):
                at = path[(path["defender"] == d) & (path["t_start"] == leg["t_end"])]
                if len(at) and leg["t_end"] > leg["t_start"]:
                    holds += int(((ev["kind"] == "epoch") & (ev["defender"] == d) & (ev["t"] > leg["t_end"])).any())
    assert holds > 0
