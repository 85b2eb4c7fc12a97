"""Warning time: arrivals announced w before they spawn, what deciders see, and the epochs they start."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from tdsim.engine import Announcement, DecisionContext, Driver, EngineOptions, TeamSpec, TrialSpec, run_trial
from tdsim.engine.announcements import Announcements
from tdsim.engine.game import Game
from tdsim.model.arrivals import Arrival, PeriodicArrivals, SequentialArrivals
from tdsim.model.params import PAPER_PARAMS
from tdsim.strategies import make_strategy

P = PAPER_PARAMS


class FixedArrivals:
    """Hand-chosen arrivals (an ArrivalProcess)."""

    def __init__(self, *arrivals: Arrival) -> None:
        self.arrivals = sorted(arrivals, key=lambda a: a.t)

    def schedule(self, horizon: float, rng: np.random.Generator) -> list[Arrival]:
        return [a for a in self.arrivals if a.t < horizon]


class Spy:
    """Earliest Breach that records what it sees at every epoch."""

    name = "spy"
    pure = False

    def __init__(self) -> None:
        self.seen: list[tuple[float, tuple[Announcement, ...]]] = []
        self.inner = make_strategy("earliest_breach")

    def choose(self, ctx: DecisionContext) -> int | None:
        self.seen.append((ctx.time, ctx.announced))
        return self.inner.choose(ctx)


def _spec(arrivals: Any, strategy: Any, horizon: float, **options: Any) -> TrialSpec:
    return TrialSpec(P, arrivals, strategy, horizon, EngineOptions(record_events=True, **options))


def _events(res: Any, until: float = math.inf) -> list[tuple[float, str, int]]:
    ev = res.tables["events"]
    return [(t, k, i) for t, k, i in zip(ev["t"], ev["kind"], ev["intruder"], strict=True) if t <= until]


def test_announcement_is_an_epoch_of_the_idle_defender_exact_log() -> None:
    arrivals = FixedArrivals(Arrival(10.0, 0.0), Arrival(11.0, math.pi))
    res = run_trial(_spec(arrivals, make_strategy("earliest_breach"), 30.0, warning_time=4.0), np.random.default_rng(0))
    assert _events(res, 10.0) == [
        (0.0, "epoch", -1),
        (6.0, "announced", 0),
        (6.0, "epoch", -1),  # the idle defender decides when it learns of arrival 0
        (7.0, "announced", 1),
        (7.0, "epoch", -1),
        (10.0, "arrival", 0),
        (10.0, "epoch", 0),
        (10.0, "plan", 0),
    ]
    ev = res.tables["events"]
    k = ev["kind"].index("announced")
    assert (ev["x"][k], ev["y"][k], ev["defender"][k]) == (P.spawn_radius, 0.0, -1)  # at the spawn point


def test_announcements_before_the_warning_time_are_known_at_time_zero() -> None:
    arrivals = FixedArrivals(Arrival(1.0, 0.5), Arrival(3.5, 1.0), Arrival(9.0, 2.0))
    res = run_trial(_spec(arrivals, make_strategy("earliest_breach"), 4.0, warning_time=3.0), np.random.default_rng(0))
    assert _events(res, 1.0)[:4] == [
        (0.0, "epoch", -1),
        (0.0, "announced", 0),
        (0.5, "announced", 1),
        (0.5, "epoch", -1),
    ]
    assert (6.0, "announced", 2) not in _events(res)  # after the horizon


def test_announced_content_and_timing_exact() -> None:
    """At every epoch: exactly the arrivals with max(0, t - w) <= now that have not spawned, by time."""
    w, period = 5.0, 2.0
    spy = Spy()
    spec = _spec(PeriodicArrivals(period), spy, 60.0, warning_time=w, first_intruder="strategy")
    res = run_trial(spec, np.random.default_rng(7))
    schedule = PeriodicArrivals(period).schedule(60.0, np.random.default_rng(7))
    assert spy.seen, "the strategy decided at no epoch"
    n_arrived = res.summary["n_arrived"]
    assert n_arrived == len(schedule)
    for now, announced in spy.seen:
        want = tuple(
            Announcement(a.t, a.theta, P.speed_ratio)
            for a in schedule
            if max(0.0, a.t - w) <= now and a.t > now  # spawned at now: already a candidate
        )
        assert announced == want, now
        assert all(isinstance(a, Announcement) for a in announced)
        assert list(announced) == sorted(announced, key=lambda a: a.time)


def test_no_warning_announces_nothing() -> None:
    spy = Spy()
    res = run_trial(_spec(PeriodicArrivals(2.0), spy, 40.0, first_intruder="strategy"), np.random.default_rng(3))
    assert spy.seen and all(a == () for _, a in spy.seen)
    assert "announced" not in res.tables["events"]["kind"]
    game = Game(_spec(PeriodicArrivals(2.0), spy, 40.0), np.random.default_rng(3))
    assert game.announcements is None and game.announced() == ()


def test_each_intruders_own_speed_ratio_is_announced() -> None:
    arrivals = FixedArrivals(Arrival(5.0, 0.0, speed_ratio=0.5), Arrival(6.0, 1.0))
    game = Game(_spec(arrivals, make_strategy("earliest_breach"), 20.0, warning_time=10.0), np.random.default_rng(0))
    assert game.announced() == (Announcement(5.0, 0.0, 0.5), Announcement(6.0, 1.0, P.speed_ratio))


def test_announcements_unit() -> None:
    sched = [Arrival(1.0, 0.1), Arrival(4.0, 0.2), Arrival(4.0, 0.3), Arrival(9.0, 0.4)]
    a = Announcements(sched, 2.5, 0.75, 9.0)
    assert a.times == [0.0, 1.5, 1.5, 6.5]
    assert a.released == 1
    assert a.announced(0) == (Announcement(1.0, 0.1, 0.75),)
    assert a.announced(1) == ()
    a.released = 3
    assert a.announced(1) == (Announcement(4.0, 0.2, 0.75), Announcement(4.0, 0.3, 0.75))
    assert a.spawn_point(0) == (9.0 * math.cos(0.1), 9.0 * math.sin(0.1))


def test_outside_decider_sees_the_announcements() -> None:
    spec = _spec(PeriodicArrivals(2.0), make_strategy("earliest_breach"), 30.0, warning_time=4.0)
    drv = Driver(spec, np.random.default_rng(5))
    seen = 0
    while (pending := drv.next_decision()) is not None:
        ctx = pending.context
        assert all(a.time > ctx.time and a.time - 4.0 <= ctx.time for a in ctx.announced)
        seen += bool(ctx.announced)
        ids = pending.capturable()
        pending.answer(ids[0] if ids else None)
    assert seen > 0


def test_team_context_sees_the_announcements() -> None:
    class Recording:
        name = "recording"

        def __init__(self) -> None:
            self.seen: list[tuple[float, tuple[Announcement, ...]]] = []

        def assign(self, ctx: Any) -> dict[int, int | None]:
            self.seen.append((ctx.time, ctx.announced))
            return {}

    rule = Recording()
    spec = TrialSpec(
        P,
        PeriodicArrivals(2.0),
        make_strategy("earliest_breach"),
        20.0,
        EngineOptions(warning_time=3.0),
        team=TeamSpec(size=2, assignment=rule),  # type: ignore[arg-type]
    )
    run_trial(spec, np.random.default_rng(1))
    assert rule.seen and any(a for _, a in rule.seen)
    for now, announced in rule.seen:
        assert all(now < a.time <= now + 3.0 for a in announced)


@pytest.mark.parametrize("bad", [-1.0, math.nan, math.inf, True, "2"])
def test_warning_time_errors(bad: Any) -> None:
    with pytest.raises(ValueError, match=r"warning_time=.*finite number >= 0"):
        EngineOptions(warning_time=bad)


def test_warning_time_refused_with_sequential_arrivals() -> None:
    with pytest.raises(ValueError, match=r"warning_time=2.0: sequential arrivals"):
        TrialSpec(P, SequentialArrivals(5), make_strategy("earliest_breach"), 10.0, EngineOptions(warning_time=2.0))


def test_lockstep_with_a_warning_is_each_trial_alone() -> None:
    from tdsim.engine import run_lockstep

    specs = [
        TrialSpec(P, PeriodicArrivals(3.0), make_strategy(name, w), 90.0, EngineOptions(warning_time=6.0))
        for name, w in (("weighted_distance", 0.0), ("weighted_distance", 1.0), ("earliest_breach", None))
    ]
    together = run_lockstep(specs, lambda: np.random.default_rng(4))
    for spec, got in zip(specs, together, strict=True):
        alone = run_trial(spec, np.random.default_rng(4))
        assert got.tables["intruders"] == alone.tables["intruders"]
        assert got.summary["epochs"] == alone.summary["epochs"]


def test_warning_time_refused_with_angles_chosen_at_the_spawn() -> None:
    from tdsim.model.arrivals import AdversarialAngles

    with pytest.raises(ValueError, match=r"warning_time=1.0: these spawn angles are chosen at the spawn"):
        TrialSpec(
            P,
            PeriodicArrivals(2.0, AdversarialAngles(12)),
            make_strategy("earliest_breach"),
            10.0,
            EngineOptions(warning_time=1.0),
        )
