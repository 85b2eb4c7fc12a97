"""Decisions answered from outside (tdsim.engine.driver): with a built-in strategy as the agent,
every table of every golden trial equals `run_trial`'s to the last bit; bad answers are refused."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tdsim.engine import Driver, EngineOptions, PendingDecision, TrialResult, TrialSpec, run_trial
from tdsim.engine.decisions import DecisionContext
from tdsim.model.arrivals import PeriodicArrivals
from tdsim.model.params import PAPER_PARAMS
from tdsim.strategies import make_strategy
from tests.golden.cases import CASES, Case


def _bits(res: TrialResult) -> str:
    tables = {name: {c: v for c, v in cols.items() if c != "wall_seconds"} for name, cols in res.tables.items()}
    return repr(tables)  # repr: floats to the last bit, NaN equal to NaN


def _drive(spec: TrialSpec, rng: np.random.Generator) -> tuple[TrialResult, int]:
    driver = Driver(spec, rng)
    asked = 0
    while (decision := driver.next_decision()) is not None:
        asked += 1
        assert decision.time == driver.now
        decision.answer(spec.strategy.choose(decision.context))
    return driver.result(), asked


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_outside_driver_equals_run_trial_on_the_golden_set(case: Case) -> None:
    specs = case.specs()
    for spec in (specs[0], specs[-1]):  # the extremes of each case's strategies (time: the suite's budget)
        alone = run_trial(spec, case.rng()())
        driven, asked = _drive(spec, case.rng()())
        assert _bits(driven) == _bits(alone)
        assert driven.summary["solves"] == alone.summary["solves"]
        assert asked > 0


def _spec(horizon: float = 60.0) -> TrialSpec:
    opts = EngineOptions(record_events=True, record_path=True)
    return TrialSpec(PAPER_PARAMS, PeriodicArrivals(2.0), make_strategy("earliest_breach"), horizon, opts)


def test_answers_that_are_not_capturable_candidates_are_refused() -> None:
    driver = Driver(_spec(), np.random.default_rng(3))
    decision = driver.next_decision()
    assert decision is not None
    with pytest.raises(ValueError, match=r"choice=9999: not a candidate"):
        decision.answer(9999)
    not_capturable = [c.id for c in decision.candidates if not decision.context.capturable(c.id)]
    if not_capturable:
        with pytest.raises(ValueError, match=r"is not capturable"):
            decision.answer(not_capturable[0])
    decision.answer(None)  # idle is always allowed
    assert driver.game.pending is None


def test_declining_every_decision_captures_only_by_the_first_intruder_rule() -> None:
    spec = _spec(200.0)
    driver = Driver(spec, np.random.default_rng(5))
    while (decision := driver.next_decision()) is not None:
        decision.answer(None)
    res = driver.result()
    captured = [o for o in res.tables["intruders"]["outcome"] if o == "captured"]
    assert len(captured) <= 1  # only the paper's first-intruder rule engages without asking
    assert res.summary["n_arrived"] == 100
    assert driver.next_decision() is None and driver.done


def test_result_plays_the_rest_with_the_strategy() -> None:
    spec = _spec(100.0)
    driver = Driver(spec, np.random.default_rng(7))
    first = driver.next_decision()
    assert first is not None
    first.answer(spec.strategy.choose(first.context))
    assert _bits(driver.result()) == _bits(run_trial(spec, np.random.default_rng(7)))
    assert not math.isnan(driver.now)


def _farthest_capturable(defender: int, ctx: DecisionContext) -> bool:
    """A screen: show the decision only if the candidate farthest from the centre is capturable."""
    farthest = max(ctx.candidates, key=lambda c: (c.radius, c.id))
    return ctx.capturable(farthest.id)


@pytest.mark.parametrize("replan", ["capture", "arrival"])
def test_a_screened_out_decision_is_answered_idle_inside_the_game(replan: str) -> None:
    opts = EngineOptions(record_events=True, record_path=True, replan=replan)  # type: ignore[arg-type]
    spec = TrialSpec(PAPER_PARAMS, PeriodicArrivals(1.0), make_strategy("earliest_breach"), 120.0, opts)
    # the reference: every decision returned, the screen's rule applied here, declined ones answered None
    driver = Driver(spec, np.random.default_rng(4))
    declined = 0
    while (decision := driver.next_decision()) is not None:
        assert isinstance(decision, PendingDecision)  # one defender
        if _farthest_capturable(decision.defender, decision.context):
            decision.answer(spec.strategy.choose(decision.context))
        else:
            decision.answer(None)
            declined += 1
    reference = driver.result()
    screened = Driver(spec, np.random.default_rng(4), screen=_farthest_capturable)
    shown = 0
    while (decision := screened.next_decision()) is not None:
        assert isinstance(decision, PendingDecision) and _farthest_capturable(decision.defender, decision.context)
        decision.answer(spec.strategy.choose(decision.context))
        shown += 1
    assert declined > 0 and shown > 0
    assert _bits(screened.result()) == _bits(reference)  # events, paths and solves to the last bit
