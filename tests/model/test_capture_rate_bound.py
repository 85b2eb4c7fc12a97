"""The policy-independent chain bound: above every simulated policy and the clairvoyant search."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tdsim.engine import EngineOptions, TrialSpec, run_trial
from tdsim.model.arrivals import Arrival, PeriodicArrivals, PoissonArrivals
from tdsim.model.capture_rate_bound import (
    capture_chain_bound,
    contact_slack,
    contact_window,
    earliest_contact,
    team_bound,
    windowed_chain_bound,
)
from tdsim.model.params import PAPER_PARAMS as P
from tdsim.strategies import Declining, Rollout, make_strategy
from tdsim.studies.clairvoyant import clairvoyant


def _policies(period: float) -> list[tuple[object, EngineOptions]]:
    return [
        (make_strategy("earliest_breach"), EngineOptions()),
        (make_strategy("nearest_agent"), EngineOptions()),
        (make_strategy("earliest_breach"), EngineOptions(idle_stop="radius", idle_radius=0.0)),
        (make_strategy("earliest_breach"), EngineOptions(idle_stop="radius", idle_radius=7.0)),
        (Declining(8.0), EngineOptions(first_intruder="strategy")),
        (make_strategy("earliest_breach"), EngineOptions(replan="arrival")),
        (Rollout(P, period, samples=1, lookahead=8.0), EngineOptions()),
    ]


@pytest.mark.parametrize("period", [1.0, 2.0, 4.0])
def test_chain_bound_is_above_every_simulated_policy(period: float) -> None:
    horizon = 40.0
    for seed in (0, 1):
        arrivals = PeriodicArrivals(period).schedule(horizon, np.random.default_rng(seed))
        bound = capture_chain_bound(P, arrivals, horizon)
        assert bound.arrivals == len(arrivals)
        caught = []
        for strategy, options in _policies(period):
            spec = TrialSpec(P, PeriodicArrivals(period), strategy, horizon, options)  # type: ignore[arg-type]
            caught.append(int(run_trial(spec, np.random.default_rng(seed)).summary["n_captured"]))
        assert max(caught) <= bound.captures, (period, seed, caught, bound.captures)
        for window in (5.0, 13.0):  # the windowed bound bounds every policy too
            windowed = windowed_chain_bound(P, arrivals, horizon, window)
            assert max(caught) <= windowed.captures <= windowed.arrivals, (period, seed, window, caught)
        # the bound bites at these periods: strictly fewer captures than arrivals
        assert bound.captures < bound.arrivals


@pytest.mark.parametrize(
    ("process", "horizon", "seed"),
    [(PeriodicArrivals(1.0), 12.0, 0), (PeriodicArrivals(2.0), 20.0, 3), (PoissonArrivals(0.5), 24.0, 5)],
)
def test_chain_bound_is_above_the_clairvoyant_search(
    process: PeriodicArrivals | PoissonArrivals, horizon: float, seed: int
) -> None:
    arrivals = process.schedule(horizon, np.random.default_rng(seed))
    best = clairvoyant(P, arrivals, horizon, waits=("idle", "hold"))
    assert best.proven
    assert capture_chain_bound(P, arrivals, horizon).captures >= best.captures


def _slack_array(x: np.ndarray) -> np.ndarray:
    """e(x) written again from the derivation: the escape, the sensing and the breach limits."""
    nu = P.speed_ratio
    return np.minimum.reduce([np.full_like(x, P.sensing_radius), (1 + nu) * x, (1 + nu) * (P.tsr_width / nu - x)])


def test_slack_pieces_and_earliest_contact_against_a_fine_scan() -> None:
    w = contact_window(P)
    xs = np.linspace(0.0, w.breach, 101)
    np.testing.assert_allclose([contact_slack(P, float(x)) for x in xs], _slack_array(xs), atol=1e-12)
    rng = np.random.default_rng(4)
    feasible = 0
    for _ in range(150):
        tau = float(rng.uniform(0, 6))
        q = (float(rng.uniform(-9, 9)), float(rng.uniform(-9, 9)))
        t_k, theta = float(rng.uniform(0, 6)), float(rng.uniform(-math.pi, math.pi))
        got = earliest_contact(P, tau, q, t_k, theta)
        # independent construction: the first feasible time on a fine grid of the window
        u = (math.cos(theta), math.sin(theta))
        grid = np.linspace(max(t_k, tau), t_k + w.breach, 4001)[:-1]
        r = P.spawn_radius - P.speed_ratio * (grid - t_k)
        dist = np.hypot(q[0] - r * u[0], q[1] - r * u[1])
        ok = dist <= (grid - tau) + _slack_array(grid - t_k)
        if not ok.any():
            continue  # the exact answer may be a sliver between grid points, or none
        feasible += 1
        first = float(grid[np.argmax(ok)])
        assert got is not None
        assert first - (grid[1] - grid[0]) - 1e-9 <= got <= first + 1e-9
    assert feasible > 50


def test_hand_made_chain() -> None:
    # two intruders at the same angle one period apart: both can be caught; opposite ones 0.5 apart cannot
    same = [Arrival(0.0, 0.0), Arrival(1.0, 0.0)]
    assert capture_chain_bound(P, same, 30.0).captures == 2
    opposite = [Arrival(0.0, 0.0), Arrival(0.5, math.pi)]
    assert capture_chain_bound(P, opposite, 30.0, start=None).captures == 1
    assert team_bound(capture_chain_bound(P, opposite, 30.0, start=None), 2) == 2


def _longest_chain_by_search(arrivals: list[Arrival], horizon: float, start: tuple[float, float] | None) -> int:
    """Every chain of distinct intruders tried in turn (earliest contacts, step 5): the independent
    construction of the label-setting search's answer."""
    best = 0

    def extend(length: int, members: set[int], e: float, q: tuple[float, float]) -> None:
        nonlocal best
        best = max(best, length)
        for j, a in enumerate(arrivals):
            if j in members:
                continue
            s = earliest_contact(P, e, q, a.t, a.theta)
            if s is not None and s <= horizon:
                r = P.spawn_radius - P.speed_ratio * (s - a.t)
                extend(length + 1, members | {j}, s, (r * math.cos(a.theta), r * math.sin(a.theta)))

    for k, a in enumerate(arrivals):
        s = a.t if start is None else earliest_contact(P, 0.0, start, a.t, a.theta)
        if s is not None and s <= horizon:
            r = P.spawn_radius - P.speed_ratio * (s - a.t)
            extend(1, {k}, s, (r * math.cos(a.theta), r * math.sin(a.theta)))
    return best


@pytest.mark.parametrize(
    ("process", "horizon", "seed"),
    [(PeriodicArrivals(1.0), 9.0, 0), (PoissonArrivals(1.2), 9.0, 1), (PeriodicArrivals(2.5), 20.0, 2)],
)
def test_chains_against_a_search_over_every_chain(
    process: PeriodicArrivals | PoissonArrivals, horizon: float, seed: int
) -> None:
    arrivals = process.schedule(horizon, np.random.default_rng(seed))
    for start in ((0.0, 0.0), None):
        one = capture_chain_bound(P, arrivals, horizon, start=start)
        assert one.captures == _longest_chain_by_search(arrivals, horizon, start)
        for window in (2.0, 4.5):
            pieces = windowed_chain_bound(P, arrivals, horizon, window, start=start)
            # the windows' chains found one by one with the search, anchored like the function's
            expected, rest = 0, list(arrivals)
            while rest:
                part = [a for a in rest if a.t < rest[0].t + window]
                expected += _longest_chain_by_search(part, horizon, start if len(rest) == len(arrivals) else None)
                rest = rest[len(part) :]
            assert pieces.captures == expected
            assert pieces.captures <= pieces.arrivals == one.arrivals


@pytest.mark.parametrize(
    ("process", "horizon", "seed"),
    [(PeriodicArrivals(1.0), 60.0, 0), (PeriodicArrivals(8.0), 400.0, 1), (PoissonArrivals(1.0), 60.0, 2)],
)
def test_windowed_bound_counts_each_intruder_once_and_never_above_the_arrivals(
    process: PeriodicArrivals | PoissonArrivals, horizon: float, seed: int
) -> None:
    arrivals = process.schedule(horizon, np.random.default_rng(seed))
    for start in ((0.0, 0.0), None):
        one = capture_chain_bound(P, arrivals, horizon, start=start)
        for window in (3.0, 7.5, 20.0):
            pieces = windowed_chain_bound(P, arrivals, horizon, window, start=start)
            assert pieces.captures <= pieces.arrivals == one.arrivals, window
            # each window's chain is a chain of its own intruders: distinct, in contact order
            assert len({k for k, _ in pieces.chain}) == pieces.captures
            for k, contact in pieces.chain:
                assert arrivals[k].t <= contact <= horizon


def test_windowed_bound_can_be_below_one_chain() -> None:
    # found by review: the longest chain takes intruder 6 (arrived at 6.045, second window) before
    # intruder 5 (arrived at 4.958, first window), so no split into windows keeps it. Windows bound
    # a defender's captures (any subset of those is a chain), not every chain of the recursion.
    arrivals = PoissonArrivals(1.5).schedule(12.0, np.random.default_rng(329))
    one = capture_chain_bound(P, arrivals, 12.0, start=None)
    windowed = windowed_chain_bound(P, arrivals, 12.0, 6.0, start=None)
    assert (one.captures, windowed.captures) == (6, 5)
    assert one.captures == _longest_chain_by_search(arrivals, 12.0, None)


def test_errors() -> None:
    with pytest.raises(ValueError, match="horizon"):
        capture_chain_bound(P, [], math.inf)
    with pytest.raises(ValueError, match="homogeneous"):
        capture_chain_bound(P, [Arrival(0.0, 0.0, speed_ratio=0.5)], 10.0)
    with pytest.raises(ValueError, match="defenders"):
        team_bound(capture_chain_bound(P, [], 10.0), 0)
    with pytest.raises(ValueError, match="contact='intersect'"):
        team_bound(capture_chain_bound(P, [], 10.0), 2, contact="intersect")
    with pytest.raises(ValueError, match=r"window=0\.0"):
        windowed_chain_bound(P, [], 10.0, 0.0)
    with pytest.raises(ValueError, match=r"max_speed=1\.2"):
        team_bound(capture_chain_bound(P, [], 10.0), 2, max_speed=1.2)


def test_team_bound_is_above_a_team_of_two() -> None:
    from tdsim.engine import TeamSpec

    horizon = 40.0
    for seed in (0, 1):
        arrivals = PeriodicArrivals(1.0).schedule(horizon, np.random.default_rng(seed))
        bound = team_bound(capture_chain_bound(P, arrivals, horizon, start=None), 2)
        spec = TrialSpec(
            P, PeriodicArrivals(1.0), make_strategy("earliest_breach"), horizon, EngineOptions(), team=TeamSpec(size=2)
        )
        caught = int(run_trial(spec, np.random.default_rng(seed)).summary["n_captured"])
        assert caught <= bound < len(arrivals)
