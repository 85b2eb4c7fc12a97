"""Non-target contacts played by the game's rule: hand-made flights, and the clairvoyant's api plans
replayed in the engine (the game's own physics) capture exactly what the search says."""

from __future__ import annotations

import math
import random

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tdsim.engine import EngineOptions, TrialSpec, run_trial
from tdsim.engine.decisions import DecisionContext
from tdsim.io.trial_specs import trial_rng
from tdsim.model import geometry as geo
from tdsim.model.arrivals import PeriodicArrivals
from tdsim.model.engagement import Leg
from tdsim.model.params import PAPER_PARAMS as P
from tdsim.strategies import make_strategy
from tdsim.studies.clairvoyant import Decision, FirstIntruder, IdleTo, _Instance, clairvoyant
from tdsim.studies.clairvoyant_contacts import FlightContacts, RadialRun, first_entry, play_flight

# an intruder spawned at t = 0 on the ray theta = 0: at radius 9 - 0.75 t, breaching at 20/3
Plan = list[tuple[float, Decision]]
RUN = RadialRun(0.0, (1.0, 0.0), P.tsr_width / P.speed_ratio)


def _hold(x: float, y: float, t0: float, t1: float) -> tuple[Leg, ...]:
    return (Leg(t0, t1, x, y, x, y, 0.0, 0.0),)


def test_a_contact_whose_circle_leaves_the_tsr_resumes_the_run_until_the_defender_leaves_the_disc() -> None:
    # held at radius 6 on the ray: sensed when the intruder is at 7 (t = 8/3), left behind at 5 (t = 16/3)
    legs = _hold(6.0, 0.0, 0.0, 10.0)
    assert first_entry(P, legs, RUN, 0.0, 10.0) == pytest.approx(8.0 / 3.0, abs=1e-12)
    assert geo.classify_contact(P, (7.0, 0.0), (6.0, 0.0)).outcome == "escape"  # a non-target resumes
    assert play_flight(P, legs, {0: RUN}, frozenset()) == FlightContacts(frozenset(), frozenset())
    assert play_flight(P, _hold(6.0, 0.0, 0.0, 4.0), {0: RUN}, frozenset()) == FlightContacts(
        frozenset(), frozenset({0})
    )


def test_a_contact_whose_circle_meets_the_target_is_a_breach_run() -> None:
    legs = _hold(4.5, 0.9, 0.0, 10.0)
    t = first_entry(P, legs, RUN, 0.0, 10.0)
    assert math.hypot(9.0 - 0.75 * t - 4.5, 0.9) == pytest.approx(1.0, abs=1e-12)
    assert geo.classify_contact(P, (9.0 - 0.75 * t, 0.0), (4.5, 0.9)).outcome == "breach"
    assert play_flight(P, legs, {0: RUN}, frozenset()) == FlightContacts(frozenset({0}), frozenset())


def test_a_defender_already_in_contact_starts_no_new_contact_until_it_leaves() -> None:
    # at t = 5.5 the defender is inside the disc: sensed now if it was not in contact, else nothing
    legs = _hold(4.5, 0.9, 5.5, 10.0)
    assert play_flight(P, legs, {0: RUN}, frozenset()) == FlightContacts(frozenset({0}), frozenset())
    assert play_flight(P, legs, {0: RUN}, frozenset({0})) == FlightContacts(frozenset(), frozenset())


def test_a_flight_that_passes_by_is_no_contact() -> None:
    legs = (Leg(0.0, 6.0, 5.0, -3.0, 5.0, 3.0),)  # crosses the ray at t = 3, when the intruder is at 6.75
    assert first_entry(P, legs, RUN, 0.0, 6.0) == math.inf
    assert play_flight(P, legs, {0: RUN}, frozenset()) == FlightContacts(frozenset(), frozenset())


class _Script:
    """Plays a plan in the engine: at an epoch, the intruder the plan engages then (else none: the idle run)."""

    name = "script"
    pure = False

    def __init__(self, plan: list[tuple[float, Decision]]) -> None:
        self.at = plan

    def choose(self, ctx: DecisionContext) -> int | None:
        for t, d in self.at:
            if abs(t - ctx.time) < 1e-9 and isinstance(d, int):
                return d
        return None


def _engine(seed: int, period: float, horizon: float, trial: int, idle_radius: float | None, plan: Plan) -> int:
    options: dict[str, object] = {"first_intruder": "strategy"}
    if idle_radius is not None:
        options |= {"idle_stop": "radius", "idle_radius": idle_radius}
    spec = TrialSpec(P, PeriodicArrivals(period), _Script(plan), horizon, EngineOptions(**options))  # type: ignore[arg-type]
    return int(run_trial(spec, trial_rng(seed, trial)).summary["n_captured"])


# instances where the api plan's flights meet other intruders' discs (found by a sweep): (seed, T, trial), 6 arrivals
REPLAYS = [(99, 3.0, 4), (99, 2.0, 4), (2023, 2.0, 2), (2023, 3.0, 2), (2023, 3.0, 4)]


@pytest.mark.parametrize(("seed", "period", "trial"), REPLAYS)
@pytest.mark.parametrize("idle_radius", [None, 6.0])
def test_api_plans_replayed_in_the_engine_capture_what_the_search_says(
    seed: int, period: float, trial: int, idle_radius: float | None
) -> None:
    horizon = 6 * period
    schedule = PeriodicArrivals(period).schedule(horizon, trial_rng(seed, trial))
    radii = None if idle_radius is None else [idle_radius]
    res = clairvoyant(P, schedule, horizon, idle_radii=radii)
    assert res.proven
    captured = {c.intruder for c in res.captured}
    inst = _Instance(P, schedule, horizon)
    assert any(inst.first_contact(res.path, j) is not None for j in range(inst.n) if j not in captured)
    assert _engine(seed, period, horizon, trial, idle_radius, res.plan) == res.captures


@pytest.mark.parametrize(("seed", "period", "trial"), REPLAYS[:3])
def test_random_plans_of_the_api_class_replayed_in_the_engine_capture_what_the_class_says(
    seed: int, period: float, trial: int
) -> None:
    # random walks down the decision tree meet non-target contacts of every kind (breach runs included),
    # which the optimal plans avoid: each walk's captures are the engine's on the same decisions
    horizon = 6 * period
    schedule = PeriodicArrivals(period).schedule(horizon, trial_rng(seed, trial))
    inst = _Instance(P, schedule, horizon)
    inst.test_engagements = False
    rng = random.Random(seed + trial)
    lost = 0
    for _ in range(12):
        t, x, done, inside, got, plan = 0.0, (0.0, 0.0), frozenset[int](), frozenset[int](), 0, []
        while children := inst.children(t, x, done, inside):
            c = rng.choice(children)
            plan.append((t, c.decision))
            lost += len(c.done - done) - c.gain
            t, x, done, inside, got = c.t, c.x, c.done, c.inside, got + c.gain
        assert _engine(seed, period, horizon, trial, None, plan) == got, plan
    assert lost > 0


def test_the_first_intruder_rule_is_in_the_class_where_it_is_asked_for() -> None:
    # idling at radius 7, Earliest Breach captures 3: its first capture is the paper's rule (closest engagement
    # point, then wait), which the api class without it does not contain (2)
    horizon = 24.0
    schedule = PeriodicArrivals(4.0).schedule(horizon, trial_rng(2023, 7))
    options = EngineOptions(idle_stop="radius", idle_radius=7.0)
    spec = TrialSpec(P, PeriodicArrivals(4.0), make_strategy("earliest_breach"), horizon, options)
    online = int(run_trial(spec, trial_rng(2023, 7)).summary["n_captured"])
    without = clairvoyant(P, schedule, horizon, idle_radii=[7.0])
    with_rule = clairvoyant(P, schedule, horizon, idle_radii=[7.0], first_intruder=True)
    assert (online, without.captures, with_rule.captures) == (3, 2, 3)
    assert isinstance(with_rule.plan[0][1], FirstIntruder)
    assert any(isinstance(d, IdleTo) and d.stop == 7.0 for _, d in with_rule.plan)
    free = clairvoyant(P, schedule, horizon, motion="free")
    assert free.captures >= 3


def test_errors() -> None:
    schedule = PeriodicArrivals(4.0).schedule(8.0, trial_rng(2023, 0))
    with pytest.raises(ValueError, match=r"idle_radii=\[8.0\]: radii must be in \[0, capture_radius\]"):
        clairvoyant(P, schedule, 8.0, idle_radii=[8.0])
    with pytest.raises(ValueError, match=r"idle_radii=\[\]: radii must be in"):
        clairvoyant(P, schedule, 8.0, idle_radii=[])
    with pytest.raises(ValueError, match=r"idle_radii=3\.0: give a sequence of radii"):
        clairvoyant(P, schedule, 8.0, idle_radii=3.0)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"idle_radii=\['x'\]: every radius must be a number"):
        clairvoyant(P, schedule, 8.0, idle_radii=["x"])  # type: ignore[list-item]
    with pytest.raises(ValueError, match="first_intruder='paper': give True, False or None"):
        clairvoyant(P, schedule, 8.0, first_intruder="paper")  # type: ignore[arg-type]


def _sampled(legs: tuple[Leg, ...], run: RadialRun, inside: bool) -> tuple[bool, bool] | None:
    """(lost, in contact at the end) by a dense scan of the distance and bisection at each crossing, sharing
    no code with the module's roots; None where a touch comes within 1e-6 of the radius (a graze)."""
    a, t0, t1 = P.sensing_radius, legs[0].t0, min(legs[-1].t1, run.breach)

    def dist(t: float) -> float:
        leg = next(g for g in legs if g.t0 <= t <= g.t1)
        d, r = leg.position(t), P.spawn_radius - P.speed_ratio * (t - run.spawn)
        return math.hypot(d[0] - r * run.unit[0], d[1] - r * run.unit[1])

    times = np.linspace(t0, t1, 4001)
    values = np.array([dist(float(t)) for t in times])
    if np.any(np.abs(values - a) < 1e-6):
        return None
    within = inside
    crossings = [(float(times[0]), True)] if values[0] < a and not inside else []  # inside, not in contact: sensed now
    for k in np.flatnonzero((values[:-1] > a) != (values[1:] > a)):
        lo, hi, outside = float(times[k]), float(times[k + 1]), bool(values[k] > a)
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if (dist(mid) > a) == outside else (lo, mid)
        crossings.append((hi, outside))
    for hi, outside in crossings:
        if outside and not within:  # an entry: the game's rule for a non-target
            leg = next(g for g in legs if g.t0 <= hi <= g.t1)
            r = P.spawn_radius - P.speed_ratio * (hi - run.spawn)
            if geo.classify_contact(P, (r * run.unit[0], r * run.unit[1]), leg.position(hi)).outcome == "breach":
                return True, False
            within = True
        elif not outside:
            within = False
    return False, within and run.breach > legs[-1].t1


@settings(max_examples=80, deadline=None)
@given(  # starts near the intruder's path, so that most flights meet its disc
    st.floats(3.5, 8.5),
    st.floats(-2.5, 2.5),
    st.floats(-3.14, 3.14),
    st.floats(0.0, 1.0),
    st.floats(0.5, 4.0),
    st.booleans(),
)
def test_play_flight_agrees_with_a_sampled_replay(
    x: float, y: float, heading: float, speed: float, hold: float, inside: bool
) -> None:
    # a straight leg from (x, y) for 2 time units, then a hold, against an intruder spawned at t = 0 on theta = 0
    end = (x + 2.0 * speed * math.cos(heading), y + 2.0 * speed * math.sin(heading))
    legs = (Leg(1.0, 3.0, x, y, *end), Leg(3.0, 3.0 + hold, *end, *end, 0.0, 0.0))
    r0 = P.spawn_radius - P.speed_ratio * 1.0
    start_inside = math.hypot(x - r0, y) < P.sensing_radius
    inside = inside and start_inside  # in contact only where the defender is inside at the start
    expected = _sampled(legs, RUN, inside)
    if expected is None:
        return
    out = play_flight(P, legs, {0: RUN}, frozenset({0}) if inside else frozenset())
    assert out is not None
    assert (0 in out.lost, 0 in out.inside) == expected
