"""Exact-time validation of the event-driven engine (tdsim.engine) on the paper's parameters.

Every expected value is a closed form of the paper (sections III-IV) or is derived by hand
from positions known at a decision epoch; the engine's recorded times and points must match
them to 1e-9. Paths are replayed independently (dense samples plus the closed-form minimum
distance of each constant-velocity leg) against the intruders' radial motion, which is
rebuilt from the intruders table alone: (r_T + rho_T) u(theta) at t_arrival, speed nu inward.
"""

from __future__ import annotations

import itertools
import math
from functools import cache
from typing import Any

import numpy as np
import pandas as pd
import pytest
import simpy
from hypothesis import given, settings
from hypothesis import strategies as st

from tdsim.engine import OUTCOMES, EngineOptions, TrialResult, TrialSpec, run_trial
from tdsim.engine.bodies import Defender, Intruder, bounding_box, segments
from tdsim.engine.contacts import first_entry
from tdsim.engine.game import Game
from tdsim.engine.scheduling import Wakeup
from tdsim.model import engagement as eng
from tdsim.model.arrivals import Arrival, BatchArrivals, PeriodicArrivals, PoissonArrivals
from tdsim.model.engagement import Leg
from tdsim.model.params import PAPER_PARAMS
from tdsim.strategies import make_strategy

P = PAPER_PARAMS
TOL = 1e-9
R_T, RHO_A, RHO_T, NU = 4.0, 1.0, 5.0, 0.75
ALPHA = 1.0 / (1.0 - NU * NU)
GAMMA = NU * ALPHA
BETA = NU * GAMMA
SPAWN = R_T + RHO_T
CAPTURE_RADIUS = R_T + 2.0 * GAMMA * RHO_A  # 52/7
GUARANTEED_RADIUS = RHO_T / NU - R_T  # 8/3
BREACH_TIME = RHO_T / NU  # 20/3
FIRST_CAPTURE = RHO_T / NU + 2.0 * GAMMA * RHO_A  # section IV
FIRST_ENGAGEMENT = RHO_T / NU - RHO_A / (1.0 + NU)  # frontal (phi = pi) surface point
FIRST_WAIT_POINT = R_T - RHO_A / (1.0 + NU)  # where the defender waits for the first intruder
SURFACE_OUTER = R_T + (GAMMA + BETA) * RHO_A  # 7: intruder radius of the phi = 0 surface point

Point = tuple[float, float]


# --------------------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------------------


class FixedArrivals:
    """Hand-chosen arrivals (an ArrivalProcess)."""

    def __init__(self, *arrivals: Arrival) -> None:
        self.arrivals = sorted(arrivals, key=lambda a: a.t)

    def schedule(self, horizon: float, rng: np.random.Generator) -> list[Arrival]:
        return [a for a in self.arrivals if a.t < horizon]


def play(
    arrivals: Any,
    strategy: str = "weighted_distance",
    weight: float | None = 0.5,
    horizon: float = 40.0,
    seed: int = 0,
    **options: Any,
) -> TrialResult:
    spec = TrialSpec(
        P,
        arrivals,
        make_strategy(strategy, weight),
        horizon,
        EngineOptions(record_path=True, record_events=True, **options),
        labels={"strategy": strategy, "trial": seed},
    )
    return run_trial(spec, np.random.default_rng(seed))


@cache
def random_run(
    period: float,
    seed: int,
    planner: str = "safe",
    strategy: str = "weighted_distance",
    weight: float | None = 0.5,
    horizon: float = 120.0,
) -> TrialResult:
    return play(PeriodicArrivals(period), strategy, weight, horizon, seed, planner=planner)


SAFE_RUNS = [(T, s) for T in (1.0, 2.0, 4.0) for s in (0, 1)]


def table(res: TrialResult, name: str) -> pd.DataFrame:
    return pd.DataFrame(res.tables[name])


def intruders(res: TrialResult) -> pd.DataFrame:
    return table(res, "intruders").set_index("intruder", drop=False)


def path(res: TrialResult) -> pd.DataFrame:
    return table(res, "defender_path").sort_values("seg").reset_index(drop=True)


def radial(t: float | np.ndarray, t_arrival: float, theta: float) -> tuple[Any, Any]:
    """The radial part of an intruder's motion (valid until it first senses the defender)."""
    r = SPAWN - NU * (np.asarray(t) - t_arrival)
    return r * math.cos(theta), r * math.sin(theta)


def defender_at(pth: pd.DataFrame, t: float) -> Point:
    """Defender position at time t, from the flown legs."""
    for leg in pth.itertuples():
        if leg.t_start - 1e-12 <= t <= leg.t_end + 1e-12:
            dt = leg.t_end - leg.t_start
            s = 0.0 if dt <= 0 else min(1.0, max(0.0, (t - leg.t_start) / dt))
            return (
                leg.x_start + s * (leg.x_end - leg.x_start),
                leg.y_start + s * (leg.y_end - leg.y_start),
            )
    raise AssertionError(f"no leg covers t={t}")


def min_distance(p0: Point, v: Point, duration: float) -> float:
    """Closed-form minimum of |p0 + v s| over s in [0, duration]."""
    vv = v[0] * v[0] + v[1] * v[1]
    s = 0.0 if vv == 0.0 else min(duration, max(0.0, -(p0[0] * v[0] + p0[1] * v[1]) / vv))
    return math.hypot(p0[0] + v[0] * s, p0[1] + v[1] * s)


def surface_engaged(res: TrialResult, k: int) -> bool:
    """Was intruder k's engagement planned as a surface engagement (a 'plan' at its epoch)?"""
    ev = table(res, "events")
    it = intruders(res).loc[k]
    t_eng = it.t_engaged
    if not math.isfinite(t_eng):
        return False
    epochs = ev[(ev.kind == "epoch") & (ev.intruder == k) & (ev.t <= t_eng + TOL)]
    if epochs.empty:
        return False
    t_epoch = epochs.t.iloc[-1]
    plans = ev[(ev.kind == "plan") & (ev.intruder == k) & (ev.t == t_epoch)]
    return not plans.empty


def deviated(res: TrialResult) -> set[int]:
    ev = table(res, "events")
    return set(ev[ev.kind == "deviation"].intruder.tolist())


# --------------------------------------------------------------------------------------
# the first intruder (paper section IV: closest engagement point, then wait)
# --------------------------------------------------------------------------------------


def test_paper_constants() -> None:
    assert P.capture_radius == pytest.approx(CAPTURE_RADIUS, abs=1e-14)
    assert P.guaranteed_radius == pytest.approx(GUARANTEED_RADIUS, abs=1e-14)
    assert P.spawn_radius == SPAWN
    assert pytest.approx(20.0 / 3.0 + 24.0 / 7.0, abs=1e-14) == FIRST_CAPTURE
    assert pytest.approx(7.0, abs=1e-14) == SURFACE_OUTER


@pytest.mark.parametrize(("period", "seed"), [*SAFE_RUNS, (2.0, 7), (2.0, 8)])
def test_first_capture_exact(period: float, seed: int) -> None:
    res = random_run(period, seed)
    it0 = intruders(res).loc[0]
    assert it0.t_arrival == 0.0
    assert it0.outcome == "captured"
    assert abs(it0.t_end - FIRST_CAPTURE) <= TOL
    assert abs(it0.t_engaged - FIRST_ENGAGEMENT) <= TOL
    assert abs(it0.t_sensed - FIRST_ENGAGEMENT) <= TOL
    assert abs(math.hypot(it0.x_end, it0.y_end) - CAPTURE_RADIUS) <= TOL
    # frontal engagement: the capture lies on the intruder's own ray
    ux, uy = math.cos(it0.theta_arrival), math.sin(it0.theta_arrival)
    assert abs(it0.x_end - CAPTURE_RADIUS * ux) <= TOL
    assert abs(it0.y_end - CAPTURE_RADIUS * uy) <= TOL


@pytest.mark.parametrize(("t0", "theta"), [(0.0, 0.3), (5.0, -2.0)])
def test_first_intruder_legs_go_then_wait_then_chase(t0: float, theta: float) -> None:
    """The first intruder (arriving at t0, the defender at the centre) is met at the frontal
    surface point: straight run to radius r_T - rho_A/(1+nu), wait, chase to the capture circle."""
    res = play(FixedArrivals(Arrival(t0, theta)), horizon=t0 + 12.0)
    it0 = intruders(res).loc[0]
    assert abs(it0.t_end - (t0 + FIRST_CAPTURE)) <= TOL
    assert abs(it0.t_engaged - (t0 + FIRST_ENGAGEMENT)) <= TOL
    pth = path(res)
    before = pth[pth.t_end <= t0 + TOL]
    assert set(before["mode"]) <= {"hold"}  # the defender waits at the centre until t0
    assert np.allclose(before[["x_start", "y_start", "x_end", "y_end"]].to_numpy(), 0.0)
    legs = pth[pth.t_start >= t0 - TOL].reset_index(drop=True)
    u = (math.cos(theta), math.sin(theta))
    first = legs.iloc[0]
    # straight run from the centre at speed 1 to the frontal engagement point
    assert (first.x_start, first.y_start) == (0.0, 0.0)
    assert abs(first.t_start - t0) <= TOL
    assert first["mode"] == "engage" and first.target == 0
    assert abs(first.t_end - (t0 + FIRST_WAIT_POINT)) <= TOL
    assert abs(first.x_end - FIRST_WAIT_POINT * u[0]) <= TOL
    assert abs(first.y_end - FIRST_WAIT_POINT * u[1]) <= TOL
    # then hold still until the intruder senses it
    wait = legs.iloc[1]
    assert wait["mode"] == "engage" and wait.target == 0
    assert abs(wait.t_end - (t0 + FIRST_ENGAGEMENT)) <= TOL
    assert math.hypot(wait.x_end - wait.x_start, wait.y_end - wait.y_start) <= TOL
    # then chase to the capture point
    chase = legs.iloc[2]
    assert chase["mode"] == "chase" and chase.target == 0
    assert abs(chase.t_start - (t0 + FIRST_ENGAGEMENT)) <= TOL
    assert abs(chase.t_end - (t0 + FIRST_CAPTURE)) <= TOL
    assert abs(chase.x_end - CAPTURE_RADIUS * u[0]) <= TOL
    assert abs(chase.y_end - CAPTURE_RADIUS * u[1]) <= TOL
    check_path_kinematics(res, t0 + 12.0)
    assert check_path_sensing_safe(res) == 2


# --------------------------------------------------------------------------------------
# never-engaged intruders and captures on the capture circle
# --------------------------------------------------------------------------------------


def test_never_engaged_intruders_breach_on_time() -> None:
    seen = 0
    for period, seed in SAFE_RUNS:
        it = intruders(random_run(period, seed))
        quiet = it[it.t_sensed.isna() & it.t_engaged.isna() & (it.outcome == "breached")]
        for row in quiet.itertuples():
            assert abs(row.t_end - (row.t_arrival + BREACH_TIME)) <= TOL
            assert abs(math.hypot(row.x_end, row.y_end) - R_T) <= TOL
            assert abs(row.x_end - R_T * math.cos(row.theta_arrival)) <= TOL
            assert abs(row.y_end - R_T * math.sin(row.theta_arrival)) <= TOL
        seen += len(quiet)
        # an unsensed intruder cannot be captured or escape: it is breached or still active
        unsensed = it[it.t_sensed.isna()]
        assert set(unsensed.outcome) <= {"breached", "active"}
    assert seen > 50


@pytest.mark.parametrize(("period", "seed"), SAFE_RUNS)
def test_surface_engagements_capture_on_the_capture_circle(period: float, seed: int) -> None:
    res = random_run(period, seed)
    it = intruders(res)
    pth = path(res)
    captured = it[it.outcome == "captured"]
    n_surface = 0
    for row in captured.itertuples():
        if not surface_engaged(res, row.intruder):
            continue
        n_surface += 1
        assert abs(math.hypot(row.x_end, row.y_end) - CAPTURE_RADIUS) <= TOL, row
        # the engagement is the intruder's first sensing, on its sensing boundary
        assert row.t_sensed == row.t_engaged
        xd = defender_at(pth, row.t_engaged)
        xa = radial(row.t_engaged, row.t_arrival, row.theta_arrival)
        assert abs(math.hypot(xd[0] - xa[0], xd[1] - xa[1]) - RHO_A) <= TOL
    assert n_surface >= 5


@pytest.mark.parametrize(("period", "seed"), SAFE_RUNS)
def test_off_circle_captures_are_contact_engagements(period: float, seed: int) -> None:
    """With the safe planner the only captures off the capture circle are 'contact' ones.

    They are intruders that sensed the defender earlier while it pursued someone else,
    resumed their radial run (paper, end of section III-B) and were then chosen while
    still within rho_A: the full-information phase starts from that configuration, not
    from a surface point, so its capture point x_p need not lie on the capture circle.
    """
    res = random_run(period, seed)
    it = intruders(res)
    pth = path(res)
    for row in it[it.outcome == "captured"].itertuples():
        if abs(math.hypot(row.x_end, row.y_end) - CAPTURE_RADIUS) <= TOL:
            continue
        assert not surface_engaged(res, row.intruder)
        assert row.t_sensed < row.t_engaged
        xd = defender_at(pth, row.t_engaged)
        xa = radial(row.t_engaged, row.t_arrival, row.theta_arrival)
        assert math.hypot(xd[0] - xa[0], xd[1] - xa[1]) <= RHO_A + TOL


# --------------------------------------------------------------------------------------
# the defender's path
# --------------------------------------------------------------------------------------


def check_path_kinematics(res: TrialResult, horizon: float) -> None:
    pth = path(res)
    assert list(pth.seg) == list(range(len(pth)))
    assert (pth.t_start.iloc[0], pth.x_start.iloc[0], pth.y_start.iloc[0]) == (0.0, 0.0, 0.0)
    assert abs(pth.t_end.iloc[-1] - horizon) <= TOL
    # consecutive legs join in time and space
    for a, b in zip(pth.iloc[:-1].itertuples(), pth.iloc[1:].itertuples(), strict=True):
        assert abs(a.t_end - b.t_start) <= TOL, (a, b)
        assert math.hypot(a.x_end - b.x_start, a.y_end - b.y_start) <= TOL, (a, b)
    dt = (pth.t_end - pth.t_start).to_numpy()
    length = np.hypot(pth.x_end - pth.x_start, pth.y_end - pth.y_start).to_numpy()
    assert np.all(dt >= 0.0)
    assert np.all(length <= (1.0 + 1e-9) * dt + 1e-12), pth[length > (1.0 + 1e-9) * dt + 1e-12]
    assert set(pth["mode"]) <= {"engage", "chase", "idle", "hold"}
    assert np.all(pth.target[pth["mode"].isin(["engage", "chase"])] >= 0)
    assert np.all(pth.target[pth["mode"].isin(["idle", "hold"])] == -1)


def check_path_sensing_safe(res: TrialResult, samples: int = 50) -> int:
    """Each 'engage' leg stays outside its target's sensing disc until the target's t_engaged."""
    it = intruders(res)
    pth = path(res)
    checked = 0
    for leg in pth[pth["mode"] == "engage"].itertuples():
        tgt = it.loc[leg.target]
        # the radial part holds until the engagement (a non-target that sensed the defender
        # earlier and resumed its run stays on it); if never engaged, until the first sensing
        if math.isfinite(tgt.t_engaged):
            t_lim = tgt.t_engaged
        elif math.isfinite(tgt.t_sensed):
            t_lim = tgt.t_sensed
        else:
            t_lim = tgt.t_end
        a, b = max(leg.t_start, tgt.t_arrival), min(leg.t_end, t_lim)
        if b <= a:
            continue
        dt = leg.t_end - leg.t_start
        vd = (0.0, 0.0) if dt <= 0 else ((leg.x_end - leg.x_start) / dt, (leg.y_end - leg.y_start) / dt)
        # dense replay
        ts = np.linspace(a, b, samples)
        dx = leg.x_start + vd[0] * (ts - leg.t_start)
        dy = leg.y_start + vd[1] * (ts - leg.t_start)
        ax, ay = radial(ts, tgt.t_arrival, tgt.theta_arrival)
        dense = float(np.min(np.hypot(dx - ax, dy - ay)))
        assert dense >= RHO_A - TOL, (leg, dense)
        # exact minimum of the relative motion on [a, b]
        ax0, ay0 = radial(a, tgt.t_arrival, tgt.theta_arrival)
        p0 = (
            leg.x_start + vd[0] * (a - leg.t_start) - ax0,
            leg.y_start + vd[1] * (a - leg.t_start) - ay0,
        )
        va = (-NU * math.cos(tgt.theta_arrival), -NU * math.sin(tgt.theta_arrival))
        exact = min_distance(p0, (vd[0] - va[0], vd[1] - va[1]), b - a)
        assert exact >= RHO_A - TOL, (leg, exact)
        assert exact <= dense + 1e-12
        checked += 1
    return checked


@pytest.mark.parametrize(("period", "seed"), SAFE_RUNS)
def test_defender_path_kinematics(period: float, seed: int) -> None:
    check_path_kinematics(random_run(period, seed), 120.0)


@pytest.mark.parametrize(("period", "seed"), SAFE_RUNS)
def test_defender_path_stays_outside_target_sensing_disc(period: float, seed: int) -> None:
    assert check_path_sensing_safe(random_run(period, seed)) >= 10


def test_eq8_path_kinematics_and_contact_detection() -> None:
    """With Eq. 8 plans the path is still continuous at speed <= 1 and the engine finds each
    early contact at the exact entry instant (the defender is never seen inside before)."""
    res = random_run(2.0, 0, planner="eq8", horizon=200.0)
    check_path_kinematics(res, 200.0)
    it = intruders(res)
    pth = path(res)
    for k in deviated(res):
        row = it.loc[k]
        if not math.isfinite(row.t_engaged):
            continue
        xd = defender_at(pth, row.t_engaged)
        xa = radial(row.t_engaged, row.t_arrival, row.theta_arrival)
        assert math.hypot(xd[0] - xa[0], xd[1] - xa[1]) == pytest.approx(RHO_A, abs=1e-8)


@pytest.mark.parametrize(("period", "seed"), SAFE_RUNS)
def test_idle_legs_run_radially_inward_at_unit_speed(period: float, seed: int) -> None:
    pth = path(random_run(period, seed))
    idle = pth[pth["mode"] == "idle"]
    assert len(idle) > 0
    for leg in idle.itertuples():
        dt = leg.t_end - leg.t_start
        r0, r1 = math.hypot(leg.x_start, leg.y_start), math.hypot(leg.x_end, leg.y_end)
        assert abs((r0 - r1) - dt) <= TOL  # straight at the centre, speed 1
        assert abs(leg.x_start * leg.y_end - leg.y_start * leg.x_end) <= TOL * max(1.0, r0)
        assert r1 >= GUARANTEED_RADIUS - TOL


# --------------------------------------------------------------------------------------
# planners
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize(("period", "seed"), SAFE_RUNS)
def test_safe_planner_never_deviates(period: float, seed: int) -> None:
    res = random_run(period, seed)
    assert res.summary["plan_deviations"] == 0
    assert "deviation" not in set(table(res, "events").kind)


def test_eq8_planner_deviates_and_it_matters() -> None:
    res = random_run(2.0, 0, planner="eq8", horizon=200.0)
    assert res.summary["plan_deviations"] > 0
    dev = deviated(res)
    assert len(dev) > 0
    it = intruders(res)
    off_circle = [
        k
        for k in dev
        if it.loc[k].outcome == "captured" and abs(math.hypot(it.loc[k].x_end, it.loc[k].y_end) - CAPTURE_RADIUS) > TOL
    ]
    lost = [k for k in dev if it.loc[k].outcome in ("escaped", "breached")]
    assert off_circle or lost
    # and the same arrivals with the safe planner have no deviation at all
    assert random_run(2.0, 0, planner="safe", horizon=200.0).summary["plan_deviations"] == 0


# --------------------------------------------------------------------------------------
# determinism, long periods, bookkeeping
# --------------------------------------------------------------------------------------


def test_event_log_is_reproducible() -> None:
    a = play(PeriodicArrivals(2.0), horizon=60.0, seed=11).tables["events"]
    b = play(PeriodicArrivals(2.0), horizon=60.0, seed=11).tables["events"]
    c = play(PeriodicArrivals(2.0), horizon=60.0, seed=12).tables["events"]
    assert a == b
    assert a != c
    assert len(a["t"]) > 20
    assert list(a["t"]) == sorted(a["t"])


def test_each_intruder_is_one_process_never_interrupted(monkeypatch: pytest.MonkeyPatch) -> None:
    """An intruder's lifecycle is one SimPy process from arrival to fate; a moved next event moves
    its wait onto the new timer instead of interrupting it. Defenders are woken by a `Wakeup` (the
    cause as the value of their wait): no process is ever interrupted."""
    interrupted: list[Any] = []
    woken: list[Any] = []
    real_interrupt = simpy.Process.interrupt
    real_wakeup = Wakeup.__init__

    def spy_interrupt(proc: simpy.Process, cause: Any = None) -> None:
        interrupted.append(proc)
        real_interrupt(proc, cause)

    def spy_wakeup(self: Wakeup, proc: simpy.Process, cause: Any) -> None:
        assert cause is not None
        woken.append(proc)
        real_wakeup(self, proc, cause)

    moved = 0
    real_reschedule = Game.reschedule

    def spy_reschedule(game: Game, it: Intruder) -> None:
        nonlocal moved
        before = it.wake_timer
        real_reschedule(game, it)
        if it.wake_timer is not before:
            moved += 1
            assert it.proc._target is it.wake_timer  # the process now waits on its new timer

    monkeypatch.setattr(simpy.Process, "interrupt", spy_interrupt)
    monkeypatch.setattr(Wakeup, "__init__", spy_wakeup)
    monkeypatch.setattr(Game, "reschedule", spy_reschedule)
    spec = TrialSpec(P, PeriodicArrivals(2.0), make_strategy("weighted_distance", 0.5), 80.0)
    game = Game(spec, np.random.default_rng(3))
    game.run()
    assert moved > 0 and woken  # both paths ran
    assert not interrupted
    intruder_procs = {id(it.proc) for it in game.intruders}
    assert len(intruder_procs) == len(game.intruders)
    assert all(proc in {d.proc for d in game.defenders} for proc in woken)
    for it in game.intruders:
        assert isinstance(it.proc, simpy.Process)
        assert it.proc.is_alive == (it.outcome == "active"), it.id


def test_long_period_captures_everyone() -> None:
    for seed in (0, 1):
        res = play(PeriodicArrivals(40.0), horizon=400.0, seed=seed)
        s = res.summary
        assert s["n_arrived"] == 10
        assert s["n_captured"] == s["n_arrived"]
        assert s["capture_fraction"] == 1.0
        assert s["plan_deviations"] == 0
        it = intruders(res)
        assert set(it.outcome) == {"captured"}
        assert np.allclose(np.hypot(it.x_end, it.y_end), CAPTURE_RADIUS, rtol=0, atol=TOL)


@pytest.mark.parametrize(
    ("period", "seed", "planner", "strategy", "weight"),
    [
        (1.0, 0, "safe", "weighted_distance", 0.5),
        (2.0, 1, "safe", "nearest_agent", None),
        (2.0, 1, "safe", "earliest_breach", None),
        (4.0, 0, "safe", "earliest_engagement", None),
        (2.0, 0, "eq8", "weighted_distance", 0.5),
        (1.0, 1, "eq8", "earliest_breach", None),
    ],
)
def test_outcome_bookkeeping(period: float, seed: int, planner: str, strategy: str, weight: float | None) -> None:
    res = random_run(period, seed, planner, strategy, weight)
    s = res.summary
    it = intruders(res)
    assert set(it.outcome) <= set(OUTCOMES)
    assert s["n_captured"] + s["n_breached"] + s["n_escaped"] + s["n_active"] == s["n_arrived"]
    assert s["n_arrived"] == len(it) == math.ceil(120.0 / period)
    for outcome in ("captured", "breached", "escaped", "active"):
        assert s[f"n_{outcome}"] == int((it.outcome == outcome).sum())
    assert s["capture_fraction"] == s["n_captured"] / s["n_arrived"]
    # the trials table carries the same summary
    trials = res.tables["trials"]
    for k, v in s.items():
        assert trials[k] == [v]
    # no intruder ends before it arrives or after the horizon; active ones end at the horizon
    assert np.all(it.t_end >= it.t_arrival)
    assert np.all(it.t_end <= 120.0)
    assert np.all(it.t_end[it.outcome == "active"] == 120.0)
    # an intruder still in its untouched radial run at the horizon is active, not breached
    quiet = it[it.t_sensed.isna()]
    late = quiet.t_arrival + BREACH_TIME >= 120.0
    assert set(quiet[late].outcome) <= {"active"}
    assert set(quiet[~late].outcome) <= {"breached"}


@pytest.mark.parametrize(
    ("arrivals", "strategy", "options"),
    [
        (BatchArrivals(3.0, 3), "weighted_distance", {}),
        (PoissonArrivals(0.7), "weighted_distance", {}),
        (PeriodicArrivals(2.0), "weighted_distance", {"first_intruder": "strategy"}),
        (PeriodicArrivals(1.0), "weighted_distance", {"non_target_escape": "escape"}),
        (PeriodicArrivals(3.0), "earliest_engagement", {"idle_stop": "center"}),
    ],
    ids=["batch", "poisson", "first-by-strategy", "non-target-escape", "earliest-engagement"],
)
def test_invariants_under_other_arrivals_and_options(arrivals: Any, strategy: str, options: dict[str, Any]) -> None:
    horizon = 100.0
    res = play(
        arrivals,
        strategy,
        None if strategy == "earliest_engagement" else 0.3,
        horizon,
        3,
        **options,
    )
    s = res.summary
    assert s["plan_deviations"] == 0
    assert s["n_captured"] + s["n_breached"] + s["n_escaped"] + s["n_active"] == s["n_arrived"]
    check_path_kinematics(res, horizon)
    assert check_path_sensing_safe(res) > 0
    it = intruders(res)
    for row in it[it.outcome == "captured"].itertuples():
        if surface_engaged(res, row.intruder):
            assert abs(math.hypot(row.x_end, row.y_end) - CAPTURE_RADIUS) <= TOL


# --------------------------------------------------------------------------------------
# hand-built scenarios
# --------------------------------------------------------------------------------------


def _after_first_capture(res: TrialResult) -> tuple[float, Point]:
    it0 = intruders(res).loc[0]
    assert abs(it0.t_end - FIRST_CAPTURE) <= TOL
    assert abs(it0.x_end - CAPTURE_RADIUS) <= TOL and abs(it0.y_end) <= TOL
    return float(it0.t_end), (float(it0.x_end), float(it0.y_end))


def test_second_engagement_derived_by_hand() -> None:
    """Intruder 0 at (t=0, theta=0) is captured at (capture_radius, 0) at FIRST_CAPTURE.
    Intruder 1 arrives at t=9.4, theta=0.15, while the defender is busy; at the epoch it is
    at radius 9 - 0.75 (FIRST_CAPTURE - 9.4) ~ 8.48 > 7, so the earliest surface point is the
    one directly behind it (phi = 0), reached when it passes radius r_T + (gamma+beta) rho_A = 7,
    and the capture follows rho_A/(1+nu) later on the capture circle on its own ray."""
    t_a, th = 9.4, 0.15
    res = play(FixedArrivals(Arrival(0.0, 0.0), Arrival(t_a, th)), horizon=20.0)
    t1, xd = _after_first_capture(res)
    xa = radial(t1, t_a, th)
    e = eng.earliest_engagement(P, xd, (float(xa[0]), float(xa[1])))
    assert e is not None and e.method != "contact"
    it1 = intruders(res).loc[1]
    assert it1.outcome == "captured"
    # the engine reproduces the hand-called solver
    assert abs(it1.t_engaged - (t1 + e.tau)) <= TOL
    assert abs(it1.t_end - (t1 + e.capture_time)) <= TOL
    assert abs(it1.x_end - e.capture_point[0]) <= TOL
    assert abs(it1.y_end - e.capture_point[1]) <= TOL
    # ... and the paper's closed forms
    assert abs(it1.t_engaged - (t_a + (SPAWN - SURFACE_OUTER) / NU)) <= TOL
    assert abs(it1.t_end - (it1.t_engaged + RHO_A / (1.0 + NU))) <= TOL
    assert abs(it1.x_end - CAPTURE_RADIUS * math.cos(th)) <= TOL
    assert abs(it1.y_end - CAPTURE_RADIUS * math.sin(th)) <= TOL
    # the defender meets it directly behind it, on its sensing boundary
    pth = path(res)
    d_eng = defender_at(pth, it1.t_engaged)
    r_behind = SURFACE_OUTER + RHO_A
    assert abs(d_eng[0] - r_behind * math.cos(th)) <= TOL
    assert abs(d_eng[1] - r_behind * math.sin(th)) <= TOL
    # the epoch right after the first capture chose intruder 1 and planned it
    ev = table(res, "events")
    at_t1 = ev[np.isclose(ev.t, t1, rtol=0, atol=TOL)]
    assert ((at_t1.kind == "epoch") & (at_t1.intruder == 1)).any()
    assert ((at_t1.kind == "plan") & (at_t1.intruder == 1)).any()
    assert check_path_sensing_safe(res) >= 1


# intruder 1 (A): closer to the target, farther from the defender at the epoch;
# intruder 2 (B): farther from the target, nearer to the defender.
ARR_A = Arrival(8.1, 0.4)
ARR_B = Arrival(9.4, 0.15)


def _epoch_view() -> dict[str, Any]:
    t1, xd = FIRST_CAPTURE, (CAPTURE_RADIUS, 0.0)
    out: dict[str, Any] = {"t1": t1, "xd": xd}
    for key, a in (("A", ARR_A), ("B", ARR_B)):
        xa = tuple(float(v) for v in radial(t1, a.t, a.theta))
        out[key] = {
            "radius": math.hypot(*xa),
            "distance": math.hypot(xa[0] - xd[0], xa[1] - xd[1]),
            "engagement": eng.earliest_engagement(P, xd, xa),
        }
    return out


def test_two_intruder_epoch_design() -> None:
    v = _epoch_view()
    # A is closer to the target, B closer to the defender: the strategies disagree
    assert v["A"]["radius"] < v["B"]["radius"]
    assert v["A"]["distance"] > v["B"]["distance"]
    assert abs(v["A"]["radius"] - (SPAWN - NU * (FIRST_CAPTURE - ARR_A.t))) <= 1e-12
    # both are capturable by a surface engagement, and neither is in contact
    for key in ("A", "B"):
        e = v[key]["engagement"]
        assert e is not None and e.method != "contact"
        assert v[key]["distance"] > RHO_A


@pytest.mark.parametrize(
    ("strategy", "weight", "chosen"),
    [
        ("earliest_breach", None, 1),
        ("weighted_distance", 0.0, 1),
        ("nearest_agent", None, 2),
        ("weighted_distance", 1.0, 2),
    ],
)
def test_earliest_breach_and_nearest_agent_pick_differently(strategy: str, weight: float | None, chosen: int) -> None:
    v = _epoch_view()
    res = play(FixedArrivals(Arrival(0.0, 0.0), ARR_A, ARR_B), strategy, weight, horizon=20.0)
    t1, _ = _after_first_capture(res)
    it = intruders(res)
    key = "A" if chosen == 1 else "B"
    e = v[key]["engagement"]
    row = it.loc[chosen]
    assert row.outcome == "captured"
    assert abs(row.t_engaged - (t1 + e.tau)) <= TOL
    assert abs(row.t_end - (t1 + e.capture_time)) <= TOL
    assert abs(row.x_end - e.capture_point[0]) <= TOL
    assert abs(row.y_end - e.capture_point[1]) <= TOL
    other = it.loc[3 - chosen]
    assert not (other.t_engaged <= row.t_engaged)  # engaged later, or never (NaN)
    ev = table(res, "events")
    first_epoch = ev[(ev.kind == "epoch") & np.isclose(ev.t, t1, rtol=0, atol=TOL)]
    assert list(first_epoch.intruder) == [chosen]


def test_idle_run_to_guaranteed_radius_and_unengaged_breach() -> None:
    """Intruder 1 arrives opposite the defender (theta = pi) while it chases intruder 0: at the
    epoch after the first capture it is not capturable, so the defender runs straight at the
    centre at speed 1 and stops at rho_T/nu - r_T; intruder 1 breaches untouched."""
    horizon = 30.0
    res = play(FixedArrivals(Arrival(0.0, 0.0), Arrival(9.0, math.pi)), horizon=horizon)
    t1, xd = _after_first_capture(res)
    xa = radial(t1, 9.0, math.pi)
    assert eng.earliest_engagement(P, xd, (float(xa[0]), float(xa[1]))) is None
    it1 = intruders(res).loc[1]
    assert it1.outcome == "breached"
    assert math.isnan(it1.t_sensed) and math.isnan(it1.t_engaged)
    assert abs(it1.t_end - (9.0 + BREACH_TIME)) <= TOL
    assert abs(it1.x_end + R_T) <= TOL and abs(it1.y_end) <= 1e-12
    pth = path(res)
    after = pth[pth.t_start >= t1 - TOL]
    idle = after[after["mode"] == "idle"]
    assert len(idle) == 1
    leg = idle.iloc[0]
    assert abs(leg.t_start - t1) <= TOL
    assert abs(leg.t_end - (t1 + CAPTURE_RADIUS - GUARANTEED_RADIUS)) <= TOL
    assert abs(leg.x_end - GUARANTEED_RADIUS) <= TOL and abs(leg.y_end) <= TOL
    rest = after[after.t_start >= leg.t_end - TOL]
    assert set(rest["mode"]) == {"hold"}
    assert abs(rest.t_end.iloc[-1] - horizon) <= TOL
    assert defender_at(pth, horizon) == pytest.approx((GUARANTEED_RADIUS, 0.0), abs=TOL)
    ev = table(res, "events")
    assert list(ev[(ev.kind == "epoch") & np.isclose(ev.t, t1, rtol=0, atol=TOL)].intruder) == [-1]
    check_path_kinematics(res, horizon)


def test_idle_run_to_centre() -> None:
    horizon = 30.0
    res = play(FixedArrivals(Arrival(0.0, 0.0), Arrival(9.0, math.pi)), horizon=horizon, idle_stop="center")
    t1, _ = _after_first_capture(res)
    pth = path(res)
    idle = pth[pth["mode"] == "idle"]
    assert len(idle) == 1
    leg = idle.iloc[0]
    assert abs(leg.t_start - t1) <= TOL
    assert abs(leg.t_end - (t1 + CAPTURE_RADIUS)) <= TOL
    assert math.hypot(leg.x_end, leg.y_end) <= TOL
    assert defender_at(pth, horizon) == pytest.approx((0.0, 0.0), abs=TOL)
    check_path_kinematics(res, horizon)


def test_idle_defender_inside_guaranteed_radius_stays_put() -> None:
    """Nothing arrives: the defender starts at the centre (inside the guaranteed radius), holds."""
    res = play(FixedArrivals(), horizon=5.0)
    pth = path(res)
    assert set(pth["mode"]) == {"hold"}
    assert np.allclose(pth[["x_start", "y_start", "x_end", "y_end"]].to_numpy(), 0.0)
    assert res.summary["n_arrived"] == 0
    assert math.isnan(res.summary["capture_fraction"])


def test_options_and_spec_validation() -> None:
    for name, bad in (
        ("planner", "eq9"),
        ("first_intruder", "last"),
        ("idle_stop", "edge"),
        ("non_target_escape", "hide"),
    ):
        with pytest.raises(ValueError, match=rf"{name}='{bad}': must be one of "):
            EngineOptions(**{name: bad})
    strat = make_strategy("earliest_breach")
    for h in (0.0, -1.0, math.inf, math.nan):
        with pytest.raises(ValueError, match=r"horizon=.*: must be a finite number > 0"):
            TrialSpec(P, PeriodicArrivals(2.0), strat, h)


def test_grazing_contact_regression_does_not_loop() -> None:
    """A non-target graze at 6.6e-13 outside the sensing circle once made entry and exit
    alternate forever at one instant (T=2, w=0, seed 2023, trial 0, t = 4859.716)."""
    from tdsim.io.trial_specs import trial_rng

    spec = TrialSpec(PAPER_PARAMS, PeriodicArrivals(2.0), make_strategy("weighted_distance", 0.0), 4900.0)
    res = run_trial(spec, trial_rng(2023, 0))
    s = res.summary
    assert s["n_captured"] + s["n_breached"] + s["n_escaped"] + s["n_active"] == s["n_arrived"] == 2450
    assert s["plan_deviations"] == 0


# --------------------------------------------------------------------------------------
# contact scheduling: the box prune never hides a contact
# --------------------------------------------------------------------------------------


@settings(max_examples=300, deadline=None)
@given(
    theta=st.floats(0.0, 2 * math.pi),
    t_now=st.floats(0.0, 5.0),
    # leg corners around the intruder's radial line: (radius along it, offset across it)
    pts=st.lists(st.tuples(st.floats(2.0, 9.5), st.floats(-2.5, 2.5)), min_size=2, max_size=5),
    speeds=st.lists(st.floats(0.05, 1.0), min_size=4, max_size=4),
)
def test_contact_prune_agrees_with_the_full_leg_scan(
    theta: float, t_now: float, pts: list[tuple[float, float]], speeds: list[float]
) -> None:
    """first_entry with the box prune gives exactly the first contact of the unpruned scan."""
    it = Intruder(0, Arrival(0.0, theta), P)
    c, s = math.cos(theta), math.sin(theta)
    pts = [(r * c - o * s, r * s + o * c) for r, o in pts]
    legs, t = [], 0.0
    for k, (p0, p1) in enumerate(itertools.pairwise(pts)):
        dur = math.hypot(p1[0] - p0[0], p1[1] - p0[1]) / speeds[k % 4]
        legs.append(Leg(t, t + dur, p0[0], p0[1], p1[0], p1[1]))
        t += dur
    d = Defender(0)
    d.segs = segments(legs)
    d.box = bounding_box(legs)
    pruned = first_entry(it, d, t_now, P.sensing_radius, it.t_breach)
    d.box = (-math.inf, math.inf, -math.inf, math.inf)  # the prune never fires
    assert pruned == first_entry(it, d, t_now, P.sensing_radius, it.t_breach)
