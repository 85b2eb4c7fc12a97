"""The clairvoyant yardstick: branch and bound against brute-force enumeration on tiny instances."""

from __future__ import annotations

import numpy as np
import pytest

from tdsim.model.arrivals import Arrival, PeriodicArrivals, PoissonArrivals
from tdsim.model.params import GameParams
from tdsim.studies.clairvoyant import brute_force, clairvoyant

P = GameParams(target_radius=4, sensing_radius=1, tsr_width=5, speed_ratio=0.75)

CASES = [
    (PeriodicArrivals(1.0), 9.0, 0),
    (PeriodicArrivals(1.0), 10.0, 4),
    (PeriodicArrivals(2.0), 16.0, 1),
    (PeriodicArrivals(2.0), 16.0, 2),
    (PeriodicArrivals(3.0), 24.0, 3),
    (PoissonArrivals(0.7), 14.0, 5),
]


@pytest.mark.parametrize(("process", "horizon", "seed"), CASES)
@pytest.mark.parametrize("waits", [("idle",), ("idle", "hold")])
def test_branch_and_bound_matches_brute_force(
    process: PeriodicArrivals | PoissonArrivals, horizon: float, seed: int, waits: tuple[str, ...]
) -> None:
    arrivals = process.schedule(horizon, np.random.default_rng(seed))
    res = clairvoyant(P, arrivals, horizon, waits=waits)
    assert res.proven and res.bound == res.captures
    assert res.captures == brute_force(P, arrivals, horizon, waits)
    assert sum(1 for _, d in res.plan if isinstance(d, int)) == res.captures


def test_more_waiting_options_never_lose() -> None:
    arrivals = PeriodicArrivals(2.0).schedule(20.0, np.random.default_rng(8))
    idle = clairvoyant(P, arrivals, 20.0, waits=("idle",)).captures
    both = clairvoyant(P, arrivals, 20.0, waits=("idle", "hold")).captures
    assert both >= idle >= 1


def test_hand_made_instance() -> None:
    # two intruders at the same angle 8 apart: the centre defender catches both; a third arriving
    # diametrically opposite 0.5 after the first cannot be caught too within 14 time units
    arrivals = [Arrival(0.0, 0.0), Arrival(0.5, np.pi), Arrival(8.0, 0.0)]
    res = clairvoyant(P, arrivals, 30.0)
    assert res.captures == brute_force(P, arrivals, 30.0) == 2


def test_time_limit_reports_an_unproven_bound() -> None:
    arrivals = PeriodicArrivals(1.0).schedule(40.0, np.random.default_rng(0))
    res = clairvoyant(P, arrivals, 40.0, time_limit=0.2)
    assert not res.proven
    assert res.bound >= res.captures


def test_errors() -> None:
    with pytest.raises(ValueError, match="waits"):
        clairvoyant(P, [], 10.0, waits=("fly",))
    with pytest.raises(ValueError, match="horizon"):
        clairvoyant(P, [], float("inf"))


# the search of the api class before free motion was added, on trials 0-2 of the study's T = 8
# instances: (captures, nodes, engagement solves, decisions); calls without ``motion`` keep them
API_BEFORE_FREE_MOTION = [
    (5, 49, 21, [0, "idle", 2, "idle", "idle", 4, "idle", 6, 7]),
    (6, 59, 23, [0, 1, "idle", 2, "idle", 4, "idle", 6, "idle", "idle", 8]),
    (6, 53, 22, [0, 1, "idle", 2, "idle", "idle", 4, "idle", "idle", 6, "idle", 7]),
]


@pytest.mark.parametrize("trial", range(3))
def test_calls_without_motion_search_the_api_class_as_before(trial: int) -> None:
    from tdsim.io.trial_specs import trial_rng
    from tdsim.model.params import PAPER_PARAMS

    arrivals = PeriodicArrivals(8.0).schedule(72.0, trial_rng(2023, trial))
    res = clairvoyant(PAPER_PARAMS, arrivals, 72.0)
    captures, nodes, solves, decisions = API_BEFORE_FREE_MOTION[trial]
    assert (res.captures, res.nodes, res.solves, [d for _, d in res.plan]) == (captures, nodes, solves, decisions)
    explicit = clairvoyant(PAPER_PARAMS, arrivals, 72.0, motion="api", contacts="ignore")
    assert (explicit.captures, explicit.nodes, explicit.plan, explicit.path) == (
        res.captures,
        res.nodes,
        res.plan,
        res.path,
    )
    assert res.proven and res.bound == captures
