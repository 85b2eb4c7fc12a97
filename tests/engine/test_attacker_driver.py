"""The intruders' side from outside (`Driver(..., attacker=True)`): answering every spawn and every
inevitable capture with the scenario's own choice plays `run_trial`'s trial to the last bit; other
answers move the game as asked; bad answers are refused."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from tdsim.engine import Driver, EngineOptions, PendingTeamDecision, TeamSpec, TrialResult, TrialSpec, run_trial
from tdsim.engine.attacker import PendingCapture, PendingSpawn
from tdsim.model.arrivals import AdversarialAngles, BatchArrivals, PeriodicArrivals, SequentialArrivals
from tdsim.model.params import GameParams
from tdsim.strategies import make_strategy

P = GameParams(target_radius=4, sensing_radius=1, tsr_width=5, speed_ratio=0.75)
RECORD = {"record_events": True, "record_path": True, "record_intruder_path": True}


def _bits(res: TrialResult) -> str:
    tables = {name: {c: v for c, v in cols.items() if c != "wall_seconds"} for name, cols in res.tables.items()}
    return repr(tables)


def _drive(spec: TrialSpec, seed: int, spawn: Any = None, capture: Any = None) -> tuple[TrialResult, dict[str, int]]:
    driver = Driver(spec, np.random.default_rng(seed), attacker=True)
    asked = {"spawn": 0, "capture": 0, "defender": 0}
    while (decision := driver.next_decision()) is not None:
        if isinstance(decision, PendingSpawn):
            asked["spawn"] += 1
            decision.answer(decision.engine_theta if spawn is None else spawn(decision))
        elif isinstance(decision, PendingCapture):
            asked["capture"] += 1
            decision.answer(decision.engine_point if capture is None else capture(decision))
        elif isinstance(decision, PendingTeamDecision):
            asked["defender"] += 1
            decision.answer(decision.engine_answer(spec.strategy))
        else:
            asked["defender"] += 1
            decision.answer(spec.strategy.choose(decision.context))
    return driver.result(), asked


SPECS = {
    "periodic-farthest": TrialSpec(P, PeriodicArrivals(2.0), make_strategy("weighted_distance", 0.25), 60.0,
                                   EngineOptions(**RECORD)),
    "periodic-lure": TrialSpec(P, PeriodicArrivals(8.0), make_strategy("earliest_breach"), 150.0,
                               EngineOptions(capture_point="lure", capture_candidates=24, **RECORD)),
    "batch-lure": TrialSpec(P, BatchArrivals(6.0, 2), make_strategy("earliest_breach"), 90.0,
                            EngineOptions(capture_point="lure", capture_candidates=16, **RECORD)),
    "sequential-lure": TrialSpec(P, SequentialArrivals(12), make_strategy("earliest_breach"), 500.0,
                                 EngineOptions(capture_point="lure", capture_candidates=16, idle_stop="center",
                                               **RECORD)),
    "team-lure": TrialSpec(P, PeriodicArrivals(3.0), make_strategy("earliest_breach"), 60.0,
                           EngineOptions(capture_point="lure", capture_candidates=16, **RECORD),
                           team=TeamSpec(size=2, start="ring")),
    "adversarial-lure": TrialSpec(P, PeriodicArrivals(8.0, AdversarialAngles(24)), make_strategy("earliest_breach"),
                                  100.0, EngineOptions(capture_point="lure", capture_candidates=8, **RECORD)),
    "adversarial-batch-team": TrialSpec(P, BatchArrivals(5.0, 2, AdversarialAngles(12)),
                                        make_strategy("earliest_breach"), 40.0, EngineOptions(**RECORD),
                                        team=TeamSpec(size=2, start="ring")),
    "adversarial-sequential": TrialSpec(P, SequentialArrivals(6, AdversarialAngles(16)),
                                        make_strategy("earliest_breach"), 500.0,
                                        EngineOptions(capture_point="lure", capture_candidates=8, **RECORD)),
    "team-intersect": TrialSpec(P, PeriodicArrivals(1.5), make_strategy("earliest_breach"), 40.0,
                                EngineOptions(**RECORD), team=TeamSpec(size=3, start="ring", contact="intersect")),
}  # fmt: skip


@pytest.mark.parametrize("name", sorted(SPECS))
def test_the_scenarios_own_answers_reproduce_run_trial(name: str) -> None:
    spec = SPECS[name]
    for seed in (1, 2):
        alone = run_trial(spec, np.random.default_rng(seed))
        driven, asked = _drive(spec, seed)
        assert _bits(driven) == _bits(alone)
        assert asked["spawn"] == alone.summary["n_arrived"]
        assert asked["capture"] > 0


def test_answers_move_the_game() -> None:
    spec = SPECS["periodic-lure"]
    base, _ = _drive(spec, 1)
    fixed, _ = _drive(spec, 1, spawn=lambda d: 0.5)
    assert set(fixed.tables["intruders"]["theta_arrival"]) == {0.5}
    centre, _ = _drive(spec, 1, capture=lambda d: d.disc()[:2])
    intr = centre.tables["intruders"]
    caps = [i for i, o in enumerate(intr["outcome"]) if o == "captured"]
    assert caps and intr["x_end"] != base.tables["intruders"]["x_end"]
    # the outside point is the plug-in path's: a rule returning the disc's centre plays the same trial
    plug = run_trial(
        TrialSpec(P, PeriodicArrivals(8.0), spec.strategy, 150.0,
                  EngineOptions(capture_point="tests.engine.test_capture_points:Centre", **RECORD)),
        np.random.default_rng(1),
    )  # fmt: skip
    assert repr(plug.tables["intruders"]) == repr(intr)


def test_bad_answers_are_refused() -> None:
    driver = Driver(SPECS["periodic-lure"], np.random.default_rng(1), attacker=True)
    decision = driver.next_decision()
    assert isinstance(decision, PendingSpawn) and decision.index == 0
    with pytest.raises(ValueError, match=r"theta=nan: a spawn angle must be a finite number"):
        decision.answer(math.nan)
    decision.answer(1.0)
    with pytest.raises(RuntimeError, match=r"arrival 0: its spawn angle was already given"):
        decision.answer(1.0)
    while not isinstance(decision := driver.next_decision(), PendingCapture):
        assert decision is not None
        if isinstance(decision, PendingSpawn):
            decision.answer(decision.engine_theta)
        else:
            decision.answer(SPECS["periodic-lure"].strategy.choose(decision.context))
    cx, cy, rc = decision.disc()
    with pytest.raises(ValueError, match=r"point=\(.+\): outside intruder \d+'s reachable capture set at t="):
        decision.answer((cx + 2 * rc, cy))
    with pytest.raises(ValueError, match=r"a capture point is a pair \(x, y\) of numbers"):
        decision.answer("here")  # type: ignore[arg-type]
    assert decision.circle_points(8)[0] == decision.farthest
    decision.answer(decision.circle_points(8)[3])
    assert driver.next_decision() is not decision
