"""Decision epochs: the team of one is the only spelling of the paper's game, and the built-in
ranking strategies decide on plain lists exactly as their ``choose`` over a context."""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tdsim.engine import Candidate, DecisionContext, EngineOptions, TeamSpec, TrialSpec, run_lockstep, run_trial
from tdsim.model.arrivals import PeriodicArrivals, PoissonArrivals
from tdsim.model.params import PAPER_PARAMS
from tdsim.strategies import make_strategy


class ContextOnly:
    """A strategy without the ranking hook: the engine must build a context for it."""

    pure = True

    def __init__(self, inner: Any) -> None:
        self.inner = inner
        self.name = inner.name

    def choose(self, ctx: DecisionContext) -> int | None:
        return self.inner.choose(ctx)  # type: ignore[no-any-return]


def test_team_none_is_refused_naming_the_field() -> None:
    with pytest.raises(ValueError, match=r"team=None: must be a TeamSpec \(TeamSpec\(\) is the one-defender game\)"):
        TrialSpec(PAPER_PARAMS, PeriodicArrivals(2.0), make_strategy("earliest_breach"), 10.0, team=None)  # type: ignore[arg-type]
    assert TrialSpec(PAPER_PARAMS, PeriodicArrivals(2.0), make_strategy("earliest_breach"), 10.0).team == TeamSpec()


@pytest.mark.parametrize(
    ("weight", "arrivals", "options"),
    [
        (0.0, PeriodicArrivals(2.0), EngineOptions()),
        (0.25, PoissonArrivals(0.7), EngineOptions(replan="arrival", record_events=True)),
        (1.0, PeriodicArrivals(1.0), EngineOptions(first_intruder="strategy", record_path=True)),
    ],
)
def test_the_ranking_hook_plays_the_game_the_context_plays(
    weight: float, arrivals: Any, options: EngineOptions
) -> None:
    strat = make_strategy("weighted_distance", weight)
    spec = TrialSpec(PAPER_PARAMS, arrivals, strat, 80.0, options)
    ranked = run_trial(spec, np.random.default_rng(3))
    plain = run_trial(TrialSpec(PAPER_PARAMS, arrivals, ContextOnly(strat), 80.0, options), np.random.default_rng(3))
    for name, table in ranked.tables.items():
        for col, values in table.items():
            if col not in ("wall_seconds", "strategy"):
                assert plain.tables[name][col] == values, f"{name}.{col}"
    assert ranked.summary["solves"] == plain.summary["solves"] and ranked.summary["epochs"] > 0


def test_lockstep_members_of_both_kinds_split_and_count_their_own_solves() -> None:
    arrivals = PeriodicArrivals(1.5)
    specs = [
        TrialSpec(PAPER_PARAMS, arrivals, s, 60.0)
        for s in (
            make_strategy("weighted_distance", 0.0),
            ContextOnly(make_strategy("weighted_distance", 0.0)),
            make_strategy("weighted_distance", 1.0),
        )
    ]
    together = run_lockstep(specs, lambda: np.random.default_rng(5))
    alone = [run_trial(s, np.random.default_rng(5)) for s in specs]
    for a, b in zip(together, alone, strict=True):
        assert {k: v for k, v in a.summary.items() if k != "wall_seconds"} == {
            k: v for k, v in b.summary.items() if k != "wall_seconds"
        }


@settings(max_examples=200, deadline=None)
@given(
    st.floats(0.0, 1.0),
    st.lists(st.tuples(st.floats(0.0, 10.0), st.floats(0.0, 10.0), st.booleans()), min_size=1, max_size=8),
)
def test_rank_orders_as_choose_chooses(weight: float, rows: list[tuple[float, float, bool]]) -> None:
    strat = make_strategy("weighted_distance", weight)
    cands = [Candidate(10 + k, (r, 0.0), r, dist, False) for k, (r, dist, _) in enumerate(rows)]
    ok = {10 + k for k, (_, _, c) in enumerate(rows) if c}
    ctx = DecisionContext(0.0, (0.0, 0.0), cands, lambda i: object() if i in ok else None)  # type: ignore[arg-type,return-value]
    order = strat.rank([c.id for c in cands], [c.radius for c in cands], [c.distance for c in cands])
    first = next((cands[k].id for k in order if cands[k].id in ok), None)
    assert strat.choose(ctx) == first
    scores = [strat.score(cands[k]) for k in order]
    assert scores == sorted(scores)


def test_a_subclass_that_overrides_choose_alone_is_asked_through_a_context() -> None:
    from tdsim.strategies import WeightedDistance

    class Never(WeightedDistance):
        def choose(self, ctx: DecisionContext) -> int | None:
            return None

    spec = TrialSpec(PAPER_PARAMS, PeriodicArrivals(2.0), Never(0.0), 60.0, EngineOptions(first_intruder="strategy"))
    assert run_trial(spec, np.random.default_rng(0)).summary["n_captured"] == 0
    chosen = run_trial(replace(spec, strategy=WeightedDistance(0.0)), np.random.default_rng(0))
    assert chosen.summary["n_captured"] > 0
