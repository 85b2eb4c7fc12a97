"""Lockstep trials (tdsim.engine.run_lockstep): one shared game for strategies that agree.

The contract is exactness: every table of every member, wall time aside, is what the member
alone gives (`run_trial`), whether the members agree throughout, split once or split again.
"""

from __future__ import annotations

import pytest

from tdsim.engine import Diverged, EngineOptions, Game, TrialResult, TrialSpec, run_lockstep, run_trial
from tdsim.io.trial_specs import trial_rng
from tdsim.model.arrivals import PeriodicArrivals
from tdsim.model.params import PAPER_PARAMS
from tdsim.strategies import Candidate, DecisionContext, make_strategy

WEIGHTS = (0.0, 0.25, 0.5, 0.75, 1.0)
RECORD = EngineOptions(record_path=True, record_events=True)


def specs(
    period: float, horizon: float, options: EngineOptions = RECORD, names: tuple[str, ...] = ()
) -> list[TrialSpec]:
    strats = [make_strategy("weighted_distance", w) for w in WEIGHTS] + [make_strategy(n) for n in names]
    return [
        TrialSpec(PAPER_PARAMS, PeriodicArrivals(period), s, horizon, options, {"member": k})
        for k, s in enumerate(strats)
    ]


def without_wall(res: TrialResult) -> str:
    tables = {name: {c: v for c, v in cols.items() if c != "wall_seconds"} for name, cols in res.tables.items()}
    summary = {k: v for k, v in res.summary.items() if k != "wall_seconds"}
    return repr((tables, summary))  # repr: NaN compares equal to NaN, floats to the last bit


def diverges(sp: list[TrialSpec], seed: int) -> bool:
    try:
        Game(sp[0], trial_rng(seed, 0), [s.strategy for s in sp]).play()
    except Diverged:
        return True
    return False


@pytest.mark.parametrize(
    ("period", "horizon", "options", "seed"),
    [
        (4.0, 400.0, RECORD, 1),  # the weights agree throughout
        (1.0, 150.0, RECORD, 1),  # they split
        (1.0, 150.0, EngineOptions(replan="arrival", record_events=True), 3),  # split under the other replan rule
        (2.0, 300.0, EngineOptions(planner="eq8"), 4),
    ],
)
def test_lockstep_equals_separate_runs(period: float, horizon: float, options: EngineOptions, seed: int) -> None:
    sp = specs(period, horizon, options, names=("earliest_engagement",))
    alone = [run_trial(s, trial_rng(seed, 0)) for s in sp]
    together = run_lockstep(sp, lambda: trial_rng(seed, 0))
    assert [without_wall(r) for r in together] == [without_wall(r) for r in alone]
    assert all(r.summary["wall_seconds"] > 0 for r in together)
    assert [r.tables["trials"]["member"][0] for r in together] == list(range(len(sp)))


def test_the_cases_above_cover_agreement_and_splits(monkeypatch: pytest.MonkeyPatch) -> None:
    assert not diverges(specs(4.0, 400.0), 1)
    assert diverges(specs(1.0, 150.0), 1)
    games: list[int] = []
    play = Game.play

    def counting(self: Game) -> float:
        games.append(len(self.epochs.members))
        return play(self)

    monkeypatch.setattr(Game, "play", counting)
    run_lockstep(specs(1.0, 150.0, EngineOptions(replan="arrival")), lambda: trial_rng(3, 0))
    # a group that split and then split again: more than one shared game before the singles
    assert sum(1 for m in games if m > 1) >= 2, games


def test_diverged_partitions_the_members_by_choice() -> None:
    sp = specs(1.0, 150.0)
    with pytest.raises(Diverged, match=r"diverged at t=") as info:
        Game(sp[0], trial_rng(1, 0), [s.strategy for s in sp]).play()
    parts = info.value.parts
    assert sorted(k for part in parts for k in part) == list(range(len(sp)))
    assert len(parts) >= 2 and all(part == sorted(part) for part in parts)


class _Stateful:
    """Not pure: its choice depends on how often it was asked."""

    name = "stateful"

    def __init__(self) -> None:
        self.calls = 0

    def choose(self, ctx: DecisionContext) -> int | None:
        self.calls += 1
        cands: list[Candidate] = sorted(ctx.candidates, key=lambda c: (c.radius, c.id))
        for c in cands if self.calls % 2 else reversed(cands):
            if ctx.capturable(c.id):
                return c.id
        return None


def test_impure_strategies_are_played_alone() -> None:
    sp = specs(2.0, 200.0)[:2]
    mixed = [sp[0], TrialSpec(sp[1].params, sp[1].arrivals, _Stateful(), sp[1].horizon, sp[1].options)]
    alone = [
        run_trial(sp[0], trial_rng(5, 0)),
        run_trial(TrialSpec(mixed[1].params, mixed[1].arrivals, _Stateful(), 200.0, sp[1].options), trial_rng(5, 0)),
    ]
    together = run_lockstep(mixed, lambda: trial_rng(5, 0))
    assert [without_wall(r) for r in together] == [without_wall(r) for r in alone]


def test_different_games_are_played_alone() -> None:
    a = specs(2.0, 200.0)[0]
    b = specs(3.0, 200.0)[1]
    together = run_lockstep([a, b], lambda: trial_rng(6, 0))
    assert [without_wall(r) for r in together] == [without_wall(run_trial(s, trial_rng(6, 0))) for s in (a, b)]
