"""A team's idle and engagement flights keep out of the intruders a teammate is about to engage
(`tdsim.engine.idle_paths`); the study's trials that breached before the rules no longer do."""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pytest

from tdsim.engine import EngineOptions, TeamSpec, TrialSpec, run_trial
from tdsim.io.scenario import load_scenario
from tdsim.io.trial_specs import cell_spec, trial_rng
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


def _sensed_by_another(
    ev: pd.DataFrame, path: pd.DataFrame
) -> Iterator[tuple[dict[str, Any], pd.DataFrame, pd.DataFrame]]:
    """Each contact in which an intruder that a teammate had planned to engage senses another defender: the
    contact, the intruder's plan events so far, and the sensed defender's legs at the contact."""
    for s in ev[ev["kind"] == "sensed"].to_dict("records"):
        plans = ev[(ev["kind"] == "plan") & (ev["intruder"] == s["intruder"]) & (ev["t"] <= s["t"])]
        if not len(plans) or int(plans["defender"].iloc[-1]) == int(s["defender"]):
            continue
        legs = path[(path["defender"] == s["defender"]) & (path["t_start"] < s["t"]) & (path["t_end"] >= s["t"])]
        yield s, plans, legs


def _idle_contacts_with_reserved(ev: pd.DataFrame, path: pd.DataFrame) -> int:
    """Contacts in which an intruder that a teammate had planned to engage senses a defender on a moving idle leg."""
    n = 0
    for _, _, legs in _sensed_by_another(ev, path):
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


def _engage_contacts_with_reserved(ev: pd.DataFrame, path: pd.DataFrame) -> int:
    """Contacts in which an intruder a teammate planned (at an earlier epoch) to engage senses a defender flying
    its own engagement plan toward another intruder."""
    n = 0
    for s, plans, legs in _sensed_by_another(ev, path):
        flying = legs[(legs["mode"] == "engage") & (legs["target"] != s["intruder"])]
        later = flying["t_start"].min() > plans["t"].iloc[-1] if len(flying) else False
        n += int(later)
    return n


STUDY = Path(__file__).resolve().parents[2] / "scenarios" / "team-periodic.yaml"


def _study_trial(
    period: float, size: int, assignment: str, trial: int, horizon: float, **over: Any
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Trial ``trial`` of the team study's cell, as `tdsim run` plays it, to ``horizon``: its events and
    defender paths (no breach, no escape: checked)."""
    overrides = {"arrivals.period": [period], "team.size": [size], "team.assignment": [assignment], **over}
    plan = load_scenario(STUDY, overrides)
    spec = cell_spec(plan.cells[0], plan.scenario.name, trial, horizon)
    spec = dataclasses.replace(spec, options=dataclasses.replace(spec.options, record_events=True, record_path=True))
    res = run_trial(spec, trial_rng(plan.scenario.run.seed, trial))
    assert int(res.tables["trials"]["n_breached"][0]) == 0
    assert int(res.tables["trials"]["n_escaped"][0]) == 0
    return pd.DataFrame(res.tables["events"]), pd.DataFrame(res.tables["defender_path"])


def test_a_plan_across_a_reserved_intruder_goes_to_another_defender() -> None:
    # trial 11 of the study's cell N = 3, T = 6, optimal: at t = 534 intruder 89 arrives while defender 1 is about
    # to engage intruder 88 (at 534.083); defender 2's plan for 89 crossed 88's sensing disc before then, 88 sensed
    # defender 2 first and breached. That plan is not flown now: defender 0 takes 89, and only defender 1 meets 88.
    ev, path = _study_trial(6.0, 3, "optimal", 11, 540.0)
    assert _engage_contacts_with_reserved(ev, path) == 0
    plans = ev[(ev["kind"] == "plan") & (ev["t"] == 534.0)]
    assert plans[["intruder", "defender"]].values.tolist() == [[89, 0]]
    assert set(ev[(ev["kind"] == "sensed") & (ev["intruder"] == 88)]["defender"]) == {1}
    assert ((ev["kind"] == "captured") & (ev["intruder"] == 88)).any()


def test_after_a_guarded_hold_the_return_enters_the_disc_in_time() -> None:
    # worst-case angles (360 candidates), N = 3, T = 6, independent: defender 0 captures intruder 25 right behind
    # intruder 26, which defender 1 is about to engage, and holds until then (no flight around is safe). Flying
    # straight to its station after the hold, it was still outside the guaranteed radius when intruder 28
    # spawned opposite at t = 168, and 28 breached; entering the disc radially first, it is back in time.
    worst = {"arrivals.angles": {"distribution": "adversarial", "candidates": 360}}
    ev, _ = _study_trial(6.0, 3, "independent", 0, 180.0, **worst)
    assert ((ev["kind"] == "captured") & (ev["intruder"] == 28)).any()
