"""Tests of tdsim.strategies: scores, ranking, tie-breaks, the registry and make_strategy.

Weight convention (module docstring of tdsim.strategies): the score is
(1 - w)|x_A| + w|x_A - x_D|, so w = 0 is Earliest Breach and w = 1 Nearest Agent, as in
the paper's figures and section VI; line 6 of Algorithm 2 prints the opposite
(w|x_A| + (1-w)|x_A - x_D|).
"""

from __future__ import annotations

import math
import sys
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from tdsim.engine import EngineOptions, TrialSpec, run_trial
from tdsim.model.arrivals import PeriodicArrivals
from tdsim.model.engagement import Engagement
from tdsim.model.params import PAPER_PARAMS
from tdsim.strategies import (
    Candidate,
    DecisionContext,
    EarliestEngagement,
    Strategy,
    WeightedDistance,
    make_strategy,
    register,
    registered,
    strategy_weight,
)
from tdsim.strategies import registry as registry_mod

REPO = Path(__file__).resolve().parents[2]
REGISTERED = ["earliest_breach", "earliest_engagement", "nearest_agent", "weighted_distance"]


# --------------------------------------------------------------------------------------
# a fake decision context
# --------------------------------------------------------------------------------------


def fake_engagement(tau: float) -> Engagement:
    return Engagement(
        tau=tau,
        point=(0.0, 0.0),
        intruder_point=(1.0, 0.0),
        capture_point=(2.0, 0.0),
        capture_duration=1.0,
        legs=(),
        phi=0.0,
        method="straight",
        rule="earliest",
        sensing_safe=True,
        tau_infimum=math.nan,
        outcome="capture",
    )


def cand(i: int, radius: float, distance: float) -> Candidate:
    return Candidate(i, (radius, 0.0), radius, distance, distance <= 1.0)


class Ctx:
    """Builds a DecisionContext whose oracle says which ids are capturable (and their tau)."""

    def __init__(self, cands: list[Candidate], taus: dict[int, float]) -> None:
        self.calls: list[int] = []
        self.taus = taus
        self.ctx = DecisionContext(3.0, (0.0, 0.0), cands, self._solve)

    def _solve(self, i: int) -> Engagement | None:
        self.calls.append(i)
        return fake_engagement(self.taus[i]) if i in self.taus else None


# three candidates: 0 is closest to the target, 1 closest to the defender,
# 2 is the best compromise at w = 0.5 (scores at w=0.5: 0 -> 5.5, 1 -> 5.5, 2 -> 4.5)
C3 = [cand(0, 1.0, 10.0), cand(1, 10.0, 1.0), cand(2, 4.5, 4.5)]
ALL = {0: 1.0, 1: 2.0, 2: 3.0}


def choose(strategy: Strategy, cands: list[Candidate], taus: dict[int, float]) -> tuple[int | None, list[int]]:
    c = Ctx(cands, taus)
    return strategy.choose(c.ctx), c.calls


# --------------------------------------------------------------------------------------
# WeightedDistance
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize("w", [0.0, 0.1, 0.25, 0.5, 0.9, 1.0])
def test_score_formula(w: float) -> None:
    s = WeightedDistance(w)
    for c in C3:
        assert s.score(c) == pytest.approx((1.0 - w) * c.radius + w * c.distance, abs=1e-15)


def test_weight_zero_is_earliest_breach_one_is_nearest_agent() -> None:
    assert choose(WeightedDistance(0.0), C3, ALL)[0] == 0  # closest to the target
    assert choose(WeightedDistance(1.0), C3, ALL)[0] == 1  # closest to the defender
    assert choose(WeightedDistance(0.5), C3, ALL)[0] == 2
    assert choose(make_strategy("earliest_breach"), C3, ALL)[0] == 0
    assert choose(make_strategy("nearest_agent"), C3, ALL)[0] == 1


def test_algorithm2_line6_reading_is_not_used() -> None:
    """Line 6 of Algorithm 2 would score w|x_A| + (1-w)|x_A - x_D|: w = 1 would pick the
    intruder closest to the target. tdsim follows the figures: w = 1 is Nearest Agent."""
    line6 = min(C3, key=lambda c: (1.0 * c.radius + 0.0 * c.distance, c.id)).id
    assert line6 == 0
    assert choose(WeightedDistance(1.0), C3, ALL)[0] == 1 != line6


def test_ranking_skips_uncapturable_and_solves_lazily() -> None:
    # w = 0 ranks 0 < 2 < 1; 0 is not capturable: the next one is taken
    chosen, calls = choose(WeightedDistance(0.0), C3, {1: 1.0, 2: 1.0})
    assert chosen == 2
    assert calls == [0, 2]  # stops at the first capturable one
    chosen, calls = choose(WeightedDistance(0.0), C3, ALL)
    assert (chosen, calls) == (0, [0])
    # none capturable, or no candidates at all
    assert choose(WeightedDistance(0.5), C3, {}) == (None, [2, 0, 1])  # tie 0/1 -> id order
    assert choose(WeightedDistance(0.5), [], ALL) == (None, [])


def test_tie_break_by_lowest_id_regardless_of_order() -> None:
    tied = [cand(7, 3.0, 3.0), cand(2, 3.0, 3.0), cand(5, 3.0, 3.0)]
    for w in (0.0, 0.5, 1.0):
        assert choose(WeightedDistance(w), tied, {2: 1.0, 5: 1.0, 7: 1.0})[0] == 2
        assert choose(WeightedDistance(w), list(reversed(tied)), {5: 1.0, 7: 1.0})[0] == 5
    # ties that appear only for one weight
    c = [cand(3, 2.0, 8.0), cand(1, 8.0, 2.0)]
    assert choose(WeightedDistance(0.5), c, {1: 1.0, 3: 1.0})[0] == 1
    assert choose(WeightedDistance(0.0), c, {1: 1.0, 3: 1.0})[0] == 3


def test_decision_context_caches_solves() -> None:
    c = Ctx(C3, ALL)
    assert c.ctx.capturable(1)
    assert c.ctx.engagement(1) is c.ctx.engagement(1)
    assert not Ctx(C3, {}).ctx.capturable(0)
    assert c.calls == [1]
    assert c.ctx.solves == 1
    assert c.ctx.time == 3.0 and c.ctx.defender == (0.0, 0.0)


def test_earliest_engagement_strategy() -> None:
    chosen, calls = choose(EarliestEngagement(), C3, {0: 3.0, 1: 0.5, 2: 2.0})
    assert chosen == 1
    assert sorted(calls) == [0, 1, 2]  # solves everyone
    assert choose(EarliestEngagement(), C3, {0: 1.0, 2: 1.0})[0] == 0  # tie -> lower id
    assert choose(EarliestEngagement(), C3, {})[0] is None
    assert choose(EarliestEngagement(), [], {})[0] is None


# --------------------------------------------------------------------------------------
# the registry and make_strategy
# --------------------------------------------------------------------------------------


def test_registry_names() -> None:
    assert set(REGISTERED) <= set(registered())
    assert registered() == sorted(registered())


@pytest.mark.parametrize(
    ("name", "weight", "expect_weight", "expect_name"),
    [
        ("weighted_distance", None, 0.5, "weighted_distance"),
        ("weighted_distance", 0.25, 0.25, "weighted_distance"),
        ("weighted_distance", 0, 0.0, "weighted_distance"),
        ("nearest_agent", None, 1.0, "nearest_agent"),
        ("nearest_agent", 1.0, 1.0, "nearest_agent"),
        ("earliest_breach", None, 0.0, "earliest_breach"),
        ("earliest_breach", 0, 0.0, "earliest_breach"),
        ("earliest_engagement", None, math.nan, "earliest_engagement"),
    ],
)
def test_make_registered(name: str, weight: float | None, expect_weight: float, expect_name: str) -> None:
    s = make_strategy(name, weight)
    assert isinstance(s, Strategy)
    assert s.name == expect_name
    w = strategy_weight(s)
    assert (math.isnan(w) and math.isnan(expect_weight)) or w == expect_weight


@pytest.mark.parametrize("w", [1.5, -0.1, math.nan, math.inf])
def test_bad_weights(w: float) -> None:
    with pytest.raises(ValueError, match=r"weight=.*must be a number in \[0, 1\]"):
        make_strategy("weighted_distance", w)
    with pytest.raises(ValueError, match=r"must be a number in \[0, 1\]"):
        WeightedDistance(w)


def test_named_strategies_reject_other_weights() -> None:
    with pytest.raises(ValueError, match=r"weight=0\.5: nearest_agent is weighted_distance with weight 1"):
        make_strategy("nearest_agent", 0.5)
    with pytest.raises(ValueError, match=r"weight=1\.0: earliest_breach is weighted_distance with weight 0"):
        make_strategy("earliest_breach", 1.0)


def test_unknown_name() -> None:
    with pytest.raises(
        ValueError,
        match=r"strategy='nope': unknown; registered: .*earliest_breach.*weighted_distance",
    ) as ei:
        make_strategy("nope")
    assert "package.module:Class" in str(ei.value)


def test_register_rejects_duplicates_and_adds_names() -> None:
    with pytest.raises(ValueError, match="'weighted_distance' is already registered"):
        register("weighted_distance")(WeightedDistance)
    name = "_test_only_lowest_id"
    try:
        register(name)(lambda: EarliestEngagement(name=name))
        assert name in registered()
        assert make_strategy(name).name == name
    finally:
        registry_mod._REGISTRY.pop(name, None)
    assert name not in registered()


# --------------------------------------------------------------------------------------
# dotted paths
# --------------------------------------------------------------------------------------


@pytest.fixture
def repo_on_path(monkeypatch: pytest.MonkeyPatch) -> Iterator[None]:
    """Make ``tests.support.strategy_plugin`` importable from the repository root, and forget it afterwards."""
    monkeypatch.syspath_prepend(str(REPO))
    yield
    sys.modules.pop("tests.support.strategy_plugin", None)


def test_dotted_path_class(repo_on_path: None) -> None:
    s = make_strategy("tests.support.strategy_plugin:LowestId")
    assert s.name == "lowest_id"
    assert choose(s, C3, {1: 1.0, 2: 1.0})[0] == 1
    assert math.isnan(strategy_weight(s))
    # a weight for a strategy that takes none is an error, not silently dropped
    with pytest.raises(ValueError, match="takes no weight"):
        make_strategy("tests.support.strategy_plugin:LowestId", 0.3)


def test_dotted_path_with_weight(repo_on_path: None) -> None:
    s = make_strategy("tests.support.strategy_plugin:Weighted", 0.0)
    assert (s.name, strategy_weight(s)) == ("plugin_weighted", 0.0)
    assert choose(s, C3, ALL)[0] == 0
    assert strategy_weight(make_strategy("tests.support.strategy_plugin:Weighted")) == 0.25  # its default
    assert make_strategy("tests.support.strategy_plugin:lowest_id_factory").name == "lowest_id"


def test_dotted_path_module_on_sys_path(monkeypatch: pytest.MonkeyPatch) -> None:
    # a top-level module found on sys.path, not inside a package
    monkeypatch.syspath_prepend(str(REPO / "tests" / "support"))
    assert make_strategy("strategy_plugin:LowestId").name == "lowest_id"


@pytest.mark.parametrize(
    ("path", "match"),
    [
        (
            "tests.no_such_module:X",
            r"strategy='tests\.no_such_module:X': cannot import 'X' from 'tests\.no_such_module'",
        ),
        (
            "no_such_package.mod:X",
            r"cannot import 'X' from 'no_such_package\.mod' \(No module named 'no_such_package'\)",
        ),
        (
            "tests.support.strategy_plugin:Missing",
            r"cannot import 'Missing' from 'tests\.support\.strategy_plugin'.*has no attribute 'Missing'",
        ),
        (
            "tests.support.strategy_plugin:NoChoose",
            r"strategy='tests\.support\.strategy_plugin:NoChoose': object has no choose\(ctx\) method",
        ),
        (
            "tests.support.strategy_plugin:NoName",
            r"strategy='tests\.support\.strategy_plugin:NoName': object has no name attribute",
        ),
    ],
)
def test_dotted_path_errors(repo_on_path: None, path: str, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        make_strategy(path)


def test_dotted_path_to_non_callable_is_a_clear_error(repo_on_path: None) -> None:
    with pytest.raises(ValueError, match=r"strategy='tests\.support\.strategy_plugin:NOT_A_STRATEGY'"):
        make_strategy("tests.support.strategy_plugin:NOT_A_STRATEGY")


def test_dotted_path_strategy_drives_the_engine(repo_on_path: None) -> None:
    spec = TrialSpec(
        PAPER_PARAMS,
        PeriodicArrivals(2.0),
        make_strategy("tests.support.strategy_plugin:LowestId"),
        30.0,
        EngineOptions(record_events=True),
    )
    res = run_trial(spec, np.random.default_rng(0))
    s = res.summary
    assert s["n_arrived"] == 15
    assert s["n_captured"] >= 1
    assert s["n_captured"] + s["n_breached"] + s["n_escaped"] + s["n_active"] == s["n_arrived"]
