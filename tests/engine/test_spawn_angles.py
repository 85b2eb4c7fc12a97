"""Worst-case (adversarial) spawn angles: the rule, its pruning, its determinism and the one-defender guarantee."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tdsim.engine import EngineOptions, Game, TeamSpec, TrialSpec, run_trial
from tdsim.engine.spawn_angles import AdversarialAngleRule, ready_state
from tdsim.model import engagement as eng
from tdsim.model import ring
from tdsim.model.arrivals import (
    AdversarialAngles,
    Arrival,
    BatchArrivals,
    PeriodicArrivals,
    PoissonArrivals,
    SequentialArrivals,
    UniformAngles,
    candidate_angles,
)
from tdsim.model.bounds import first_capture_time
from tdsim.model.intruder_types import Choice, HeterogeneousArrivals
from tdsim.model.params import PAPER_PARAMS
from tdsim.strategies import make_strategy

P = PAPER_PARAMS


def _spec(arrivals, horizon: float, team: TeamSpec | None = None, **options) -> TrialSpec:  # type: ignore[no-untyped-def]
    return TrialSpec(
        P,
        arrivals,
        make_strategy("weighted_distance", 0.25),
        horizon,
        EngineOptions(**options),
        team=team or TeamSpec(),
    )


def test_candidate_angles_are_equally_spaced_from_minus_pi() -> None:
    th = candidate_angles(4)
    assert th == (-math.pi, -math.pi / 2, 0.0, math.pi / 2)
    with pytest.raises(ValueError, match="candidates=0: must be an integer >= 1"):
        candidate_angles(0)
    with pytest.raises(ValueError, match="candidates=True"):
        AdversarialAngles(True)  # type: ignore[arg-type]


def test_sample_consumes_the_uniform_stream_and_returns_placeholders() -> None:
    a, b = np.random.default_rng(5), np.random.default_rng(5)
    out = AdversarialAngles(12).sample(a, 7)
    UniformAngles().sample(b, 7)
    assert np.isnan(out).all() and out.shape == (7,)
    assert a.random() == b.random()  # the stream goes on as after uniform angles


def test_first_spawn_from_the_centre_is_the_smallest_angle_of_a_tie() -> None:
    # one defender at the centre: every angle is equally hard up to rounding (within TIME_TOL): -pi wins
    g = Game(_spec(PeriodicArrivals(20.0, AdversarialAngles(36)), 1.0), np.random.default_rng(0))
    res = g.run()
    assert res.tables["intruders"]["theta_arrival"] == [-math.pi]
    assert res.tables["trials"]["angles"] == ["adversarial"]


def _brute(rule: AdversarialAngleRule, game: Game, arr: Arrival, now: float) -> int:
    vals = rule.values(game, arr, now)
    top = max(vals)
    return next(k for k, v in enumerate(vals) if v >= top - 1e-9)


@pytest.mark.parametrize("size", [1, 2, 3])
def test_pruned_choice_is_the_brute_force_argmax(size: int) -> None:
    # play a few arrivals, then compare the pruned choice with every candidate's value at later instants
    spec = _spec(PeriodicArrivals(3.0, AdversarialAngles(48)), 40.0, TeamSpec(size=size))
    g = Game(spec, np.random.default_rng(1))
    checked = 0
    for t in (7.0, 13.0, 22.0, 31.0):
        g.env.run(until=t)
        arr = Arrival(t, math.nan)
        rule = AdversarialAngleRule(48)
        assert rule.choose_index(g, arr, t) == _brute(AdversarialAngleRule(48), g, arr, t)
        checked += 1
    assert checked == 4


def test_values_use_the_game_solver_from_each_ready_state() -> None:
    g = Game(_spec(PeriodicArrivals(3.0, AdversarialAngles(24)), 40.0, TeamSpec(size=2)), np.random.default_rng(2))
    g.env.run(until=4.0)
    now = 4.0
    vals = AdversarialAngleRule(24).values(g, Arrival(now, math.nan), now)
    for k, th in enumerate(candidate_angles(24)):
        best = math.inf
        for d in g.defenders:
            t_r, x_r = ready_state(g, d, now)
            r_a = P.spawn_radius - P.speed_ratio * (t_r - now)
            if r_a > P.target_radius:
                e = eng.earliest_engagement(P, x_r, (r_a * math.cos(th), r_a * math.sin(th)))
                if e is not None:
                    best = min(best, t_r + e.capture_time)
        assert vals[k] == pytest.approx(best, abs=1e-12) or vals[k] == best == math.inf


def test_a_busy_defender_is_ready_at_the_end_of_its_flight() -> None:
    g = Game(_spec(PeriodicArrivals(30.0, AdversarialAngles(8)), 40.0), np.random.default_rng(0))
    g.env.run(until=1.0)
    d = g.defenders[0]
    assert d.mode in ("engage", "chase")
    t_r, x_r = ready_state(g, d, 1.0)
    assert t_r == d.legs[-1].t1 > 1.0 and x_r == (d.legs[-1].x1, d.legs[-1].y1)
    g2 = Game(_spec(PeriodicArrivals(30.0, AdversarialAngles(8)), 40.0, replan="arrival"), np.random.default_rng(0))
    g2.env.run(until=1.0)
    if g2.defenders[0].mode == "engage":  # re-decides at arrivals: ready now, where it is
        assert ready_state(g2, g2.defenders[0], 1.0) == (1.0, g2.defenders[0].pos(1.0))


def test_one_defender_at_t15_captures_every_intruder_when_the_grid_misses_the_exact_opposite() -> None:
    # the one-defender argument: T >= 14.857 and every arrival is captured, whatever its angle
    assert ring.single_defender_cycle(P) < 15.0
    res = run_trial(_spec(PeriodicArrivals(15.0, AdversarialAngles(359)), 15.0 * 120), np.random.default_rng(3))
    intr = res.tables["intruders"]
    ended = [o for o, t in zip(intr["outcome"], intr["t_end"], strict=True) if o != "active"]
    assert len(ended) >= 119 and set(ended) == {"captured"}


def test_at_t15_the_exact_opposite_spawn_is_a_zero_slack_tie_and_captured() -> None:
    # with an even grid the spawn exactly opposite a defender holding at r_g is a candidate; the engagement
    # has zero slack in exact arithmetic (the frontal surface point), and the float r_g, rounded up, makes
    # the solver's margin -9e-16: a tie to rounding, which counts (`tolerances.tie_time`), so nobody breaches
    res = run_trial(
        _spec(PeriodicArrivals(15.0, AdversarialAngles(360)), 15.0 * 20, record_path=True), np.random.default_rng(3)
    )
    intr = res.tables["intruders"]
    assert set(intr["outcome"]) <= {"captured", "active"}
    assert res.summary["plan_deviations"] == 0
    r_g = P.guaranteed_radius
    xd = (-r_g, 0.0)  # holding on the guaranteed radius, the spawn exactly opposite
    xa = (P.spawn_radius, 0.0)
    inside = (xd[0] * (1 - 1e-12), xd[1])  # a hair inside the guaranteed disc
    assert eng.earliest_capture_delay(P, xd, xa) == pytest.approx(first_capture_time(P), abs=1e-6)
    assert eng.earliest_capture_delay(P, inside, xa) == pytest.approx(first_capture_time(P), abs=1e-6)
    beyond = (xd[0] * (1 + 1e-9), xd[1])  # beyond it by far more than a tie: not reachable
    assert eng.earliest_capture_delay(P, beyond, xa) == math.inf


@pytest.mark.parametrize(
    "arrivals",
    [
        PoissonArrivals(0.2, AdversarialAngles(36)),
        BatchArrivals(6.0, 2, AdversarialAngles(36)),
        SequentialArrivals(5, AdversarialAngles(36)),
        HeterogeneousArrivals(PeriodicArrivals(4.0, AdversarialAngles(36)), speed_ratio=Choice((0.6, 0.7), (0.5, 0.5))),
    ],
    ids=["poisson", "batch", "sequential", "heterogeneous"],
)
def test_every_arrival_process_takes_grid_angles_deterministically(arrivals) -> None:  # type: ignore[no-untyped-def]
    grid = set(candidate_angles(36))
    for team in (TeamSpec(), TeamSpec(size=3)):
        a = run_trial(_spec(arrivals, 60.0, team), np.random.default_rng(9))
        b = run_trial(_spec(arrivals, 60.0, team), np.random.default_rng(9))
        th = a.tables["intruders"]["theta_arrival"]
        assert th and set(th) <= grid
        assert a.tables == b.tables or a.tables["intruders"] == b.tables["intruders"]
        assert a.tables["trials"]["angles"] == ["adversarial"]


def test_adversarial_and_uniform_trials_share_times_and_capabilities() -> None:
    het = [
        HeterogeneousArrivals(PoissonArrivals(0.3, ang), speed_ratio=Choice((0.6, 0.7), (0.5, 0.5)))
        for ang in (UniformAngles(), AdversarialAngles(36))
    ]
    u, a = (run_trial(_spec(h, 50.0), np.random.default_rng(4)).tables["intruders"] for h in het)
    assert u["t_arrival"] == a["t_arrival"] and u["speed_ratio"] == a["speed_ratio"]
    assert u["theta_arrival"] != a["theta_arrival"]


def test_a_rule_can_be_plugged_in_before_play() -> None:
    class Fixed:
        def choose_angle(self, game: Game, arrival: Arrival, now: float) -> float:
            return 0.5

    g = Game(_spec(PeriodicArrivals(5.0, AdversarialAngles(8)), 12.0), np.random.default_rng(0))
    g.angle_rule = Fixed()
    assert g.run().tables["intruders"]["theta_arrival"] == [0.5, 0.5, 0.5]


def test_an_unset_angle_without_a_rule_is_refused() -> None:
    g = Game(_spec(PeriodicArrivals(5.0, AdversarialAngles(8)), 12.0), np.random.default_rng(0))
    g.angle_rule = None
    with pytest.raises(ValueError, match="arrival 0: its angle is chosen at the spawn, and the game has no angle rule"):
        g.run()


def test_uniform_trials_record_their_distribution() -> None:
    res = run_trial(_spec(PeriodicArrivals(5.0), 12.0), np.random.default_rng(0))
    assert res.tables["trials"]["angles"] == ["uniform"]
