"""Team epochs answered from outside (tdsim.engine.driver): with the engine's own rule as the
answer (`PendingTeamDecision.engine_answer`) every table equals `run_trial`'s to the last bit, for
independent and optimal teams; conflicting or impossible joint answers are refused."""

from __future__ import annotations

import numpy as np
import pytest

from tdsim.engine import Driver, EngineOptions, PendingTeamDecision, TeamSpec, TrialResult, TrialSpec, run_trial
from tdsim.model.arrivals import PeriodicArrivals
from tdsim.model.params import PAPER_PARAMS
from tdsim.strategies import make_strategy
from tests.engine.test_driver import _bits

ALL = EngineOptions(record_events=True, record_path=True, record_intruder_path=True)


def _spec(team: TeamSpec, period: float = 1.0, horizon: float = 60.0, replan: str = "arrival") -> TrialSpec:
    opts = EngineOptions(record_events=True, record_path=True, record_intruder_path=True, replan=replan)  # type: ignore[arg-type]
    return TrialSpec(PAPER_PARAMS, PeriodicArrivals(period), make_strategy("earliest_breach"), horizon, opts, team=team)


def _drive(spec: TrialSpec, seed: int, probe: bool = False) -> tuple[TrialResult, int, int]:
    """Answer every team epoch with the engine's rule; ``probe``: also count the epochs where two
    or more free defenders can capture (this solves every pair, so the solves counter grows)."""
    driver = Driver(spec, np.random.default_rng(seed))
    joint = several = 0
    while (decision := driver.next_decision()) is not None:
        assert isinstance(decision, PendingTeamDecision)
        assert decision.time == driver.now
        joint += 1
        if probe:
            several += len([d for d in decision.free if decision.capturable(d)]) > 1
        decision.answer(decision.engine_answer(spec.strategy))
    return driver.result(), joint, several


def _without_solves(res: TrialResult) -> str:
    res.tables["trials"].pop("solves")
    return _bits(res)


CASES = [  # (team, seed, replan); the arrival replan makes joint decisions with rivals common
    (TeamSpec(size=2, assignment="independent"), 1, "arrival"),
    (TeamSpec(size=3, assignment="independent", speeds=(1.0, 1.1, 1.2)), 2, "arrival"),
    (TeamSpec(size=2, assignment="optimal"), 3, "capture"),
    (TeamSpec(size=3, assignment="optimal"), 1, "arrival"),
    (TeamSpec(size=1, assignment="optimal"), 2, "capture"),  # team epochs for one: the first-intruder rule too
]


@pytest.mark.parametrize(("team", "seed", "replan"), CASES, ids=[f"{t.size}-{t.assignment}-{r}" for t, _, r in CASES])
def test_engine_answers_from_outside_equal_run_trial(team: TeamSpec, seed: int, replan: str) -> None:
    spec = _spec(team, replan=replan, horizon=40.0 if team.size < 3 else 25.0)
    alone = run_trial(spec, np.random.default_rng(seed))
    driven, joint, _ = _drive(spec, seed)
    assert _bits(driven) == _bits(alone)  # the solves counter included
    assert joint > 0
    if team.size == 2 and replan == "arrival":
        probed, _, several = _drive(spec, seed, probe=True)
        assert several > 0  # joint decisions where two defenders could capture did occur
        assert _without_solves(probed) == _without_solves(alone)  # solving more changes nothing else


def _first_joint(spec: TrialSpec, seed: int, want: int = 2) -> tuple[Driver, PendingTeamDecision]:
    """The first team decision with ``want`` free defenders that can capture a common intruder."""
    driver = Driver(spec, np.random.default_rng(seed))
    while (decision := driver.next_decision()) is not None:
        assert isinstance(decision, PendingTeamDecision)
        sets = [set(decision.capturable(d)) for d in decision.free]
        if len(decision.free) >= want and set.intersection(*sets):
            return driver, decision
        decision.answer(decision.engine_answer(spec.strategy))
    raise AssertionError("no joint decision with a shared capturable intruder")


def test_conflicting_or_impossible_joint_answers_are_refused_before_anything_is_applied() -> None:
    spec = _spec(TeamSpec(size=2, assignment="optimal", start="center"), horizon=100.0)
    driver, decision = _first_joint(spec, 3)
    d0, d1 = decision.free[:2]
    shared = sorted(set(decision.capturable(d0)) & set(decision.capturable(d1)))[0]
    events = driver.game.rec.n_events
    with pytest.raises(ValueError, match=rf"intruder {shared} given to defenders {d0} and {d1}: one defender each"):
        decision.answer({d0: shared, d1: shared})
    with pytest.raises(ValueError, match=r"defender 7 is not free"):
        decision.answer({7: None})
    with pytest.raises(ValueError, match=r"intruder 99999 is not a candidate"):
        decision.answer({d0: 99999})
    with pytest.raises(ValueError, match=r"must be an integer"):
        decision.answer({d0: 1.5})  # type: ignore[dict-item]
    assert driver.game.pending is decision and driver.game.rec.n_events == events  # nothing applied
    decision.answer({d0: shared, d1: None})
    assert driver.game.defenders[d0].target == shared
    with pytest.raises(RuntimeError, match=r"already answered"):
        decision.answer({})


def test_an_intruder_a_busy_defender_engages_is_refused_with_its_name() -> None:
    spec = _spec(TeamSpec(size=2, assignment="optimal"), replan="capture", horizon=100.0)
    driver = Driver(spec, np.random.default_rng(4))
    while (decision := driver.next_decision()) is not None:
        assert isinstance(decision, PendingTeamDecision)
        game = driver.game
        busy = [
            o for o in game.defenders if o.id not in decision.free and o.mode == "engage" and o.target in game.alive
        ]
        if busy and decision.free:
            d, target = decision.free[0], busy[0].target
            with pytest.raises(ValueError, match=rf"which defender {busy[0].id} engages .* never engages an intruder"):
                decision.answer({d: target})
            return
        decision.answer(decision.engine_answer(spec.strategy))
    raise AssertionError("no team decision while another defender was engaged")


def test_result_plays_the_rest_with_the_team_rule() -> None:
    spec = _spec(TeamSpec(size=3, assignment="optimal"), horizon=15.0)
    driver = Driver(spec, np.random.default_rng(9))
    first = driver.next_decision()
    assert isinstance(first, PendingTeamDecision)
    first.answer(first.engine_answer(spec.strategy))
    assert _bits(driver.result()) == _bits(run_trial(spec, np.random.default_rng(9)))
