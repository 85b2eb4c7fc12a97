"""The free-motion clairvoyant: exact within its class, never below the api class, never above
the chain bound, and every plan it returns valid in the game's physics (replayed here)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from tdsim.model import geometry as geo
from tdsim.model.arrivals import Arrival, PeriodicArrivals, PoissonArrivals
from tdsim.model.capture_rate_bound import capture_chain_bound
from tdsim.model.params import GameParams
from tdsim.studies.clairvoyant import SearchResult, WaitAt, brute_force, clairvoyant

P = GameParams(target_radius=4, sensing_radius=1, tsr_width=5, speed_ratio=0.75)

TINY = [
    (PeriodicArrivals(2.0), 8.0, 0),
    (PeriodicArrivals(3.0), 10.0, 1),
    (PeriodicArrivals(4.0), 14.0, 2),
    (PoissonArrivals(0.3), 12.0, 3),
    (PeriodicArrivals(2.5), 12.0, 4),
]

SMALL = [(PeriodicArrivals(period), period * 5.0, seed) for period in (2.0, 4.0, 8.0) for seed in range(3)]


def _schedule(process: PeriodicArrivals | PoissonArrivals, horizon: float, seed: int) -> list[Arrival]:
    return process.schedule(horizon, np.random.default_rng(seed))


@pytest.mark.parametrize(("process", "horizon", "seed"), TINY)
@pytest.mark.parametrize(("contacts", "ahead"), [("play", 1), ("reject", 1), ("ignore", None)])
def test_branch_and_bound_matches_brute_force(
    process: PeriodicArrivals | PoissonArrivals, horizon: float, seed: int, contacts: str, ahead: int | None
) -> None:
    arrivals = _schedule(process, horizon, seed)
    assert 3 <= len(arrivals) <= 5
    kw = {"motion": "free", "contacts": contacts, "waiting_points": 3, "ahead": ahead}
    res = clairvoyant(P, arrivals, horizon, **kw)  # type: ignore[arg-type]
    assert res.proven and res.bound == res.captures
    assert res.captures == brute_force(P, arrivals, horizon, **kw)  # type: ignore[arg-type]
    assert len(res.captured) == res.captures


@pytest.mark.parametrize(("process", "horizon", "seed"), SMALL)
def test_free_is_never_below_api_nor_above_the_chain_bound(
    process: PeriodicArrivals, horizon: float, seed: int
) -> None:
    arrivals = _schedule(process, horizon, seed)
    chain = capture_chain_bound(P, arrivals, horizon).captures
    free = {}
    for contacts in ("play", "reject", "ignore"):
        api = clairvoyant(P, arrivals, horizon, contacts=contacts)
        free[contacts] = clairvoyant(P, arrivals, horizon, motion="free", contacts=contacts).captures
        assert api.proven
        assert api.captures <= free[contacts] <= chain
    # rejecting contacts only removes moves: of those that play them, and of those that ignore them
    assert free["reject"] <= min(free["play"], free["ignore"])
    finer = clairvoyant(P, arrivals, horizon, motion="free", waiting_points=5, ahead=2)
    assert free["play"] <= finer.captures <= chain  # the grids nest: refining never loses


def _replay(arrivals: list[Arrival], horizon: float, res: SearchResult) -> int:
    """Check a returned plan against the game's physics, independently of the search: a continuous path
    at speed <= 1; every entry into a non-target's sensing disc (the relative motion's quadratic, solved
    here) classified by the game's rule, and no intruder the plan captures put on a breach run before its
    capture; each capture a capture of the game's rule at its contact. Returns the non-target contacts."""
    nu, a = P.speed_ratio, P.sensing_radius
    path = res.path
    assert path[0].t0 == 0.0 and (path[0].x0, path[0].y0) == (0.0, 0.0)
    for prev, leg in itertools.pairwise(path):
        assert leg.t0 == pytest.approx(prev.t1, abs=1e-12)
        assert math.hypot(leg.x0 - prev.x1, leg.y0 - prev.y1) < 1e-9
    for leg in path:
        dt = leg.t1 - leg.t0
        assert dt >= 0.0
        assert math.hypot(leg.x1 - leg.x0, leg.y1 - leg.y0) <= dt * (1.0 + 1e-9) + 1e-12
    contact = {c.intruder: c.contact for c in res.captured}
    assert len(contact) == res.captures

    def intruder(j: int, t: float) -> tuple[float, float]:
        r = P.spawn_radius - nu * (t - arrivals[j].t)
        return (r * math.cos(arrivals[j].theta), r * math.sin(arrivals[j].theta))

    played = 0
    for j, arrival in enumerate(arrivals):
        end = contact.get(j, arrival.t + P.tsr_width / nu)
        u = (math.cos(arrival.theta), math.sin(arrival.theta))
        for leg in path:
            lo, hi = max(leg.t0, arrival.t), min(leg.t1, end)
            if hi <= lo:
                continue
            d0, p0 = leg.position(lo), intruder(j, lo)
            dt = leg.t1 - leg.t0
            v = ((leg.x1 - leg.x0) / dt, (leg.y1 - leg.y0) / dt)
            rp, rv = (d0[0] - p0[0], d0[1] - p0[1]), (v[0] + nu * u[0], v[1] + nu * u[1])
            # |rp + rv s|^2 = a^2: an entry at the smaller root s1 > 0 (from outside), deeper than a graze
            qa, qb, qc = rv[0] ** 2 + rv[1] ** 2, rp[0] * rv[0] + rp[1] * rv[1], rp[0] ** 2 + rp[1] ** 2 - a * a
            if qa == 0.0 or qc <= 0.0 or qb * qb - qa * qc <= 1e-12:
                continue
            s1 = (-qb - math.sqrt(qb * qb - qa * qc)) / qa
            if not 0.0 < s1 < hi - lo - 1e-9:
                continue
            played += 1
            te = lo + s1
            out = geo.classify_contact(P, intruder(j, te), leg.position(te))
            assert out.outcome != "breach" or j not in contact, (j, te)  # a breach run: never captured after
    for c in res.captured:
        d = next(leg for leg in path if leg.t0 <= c.contact <= leg.t1).position(c.contact)
        p = intruder(c.intruder, c.contact)
        assert math.hypot(d[0] - p[0], d[1] - p[1]) <= a + 1e-7
        out = geo.classify_contact(P, p, d)
        assert out.outcome == "capture"
        assert c.time == pytest.approx(c.contact + out.duration, abs=1e-9) and c.time <= horizon
    return played


@pytest.mark.parametrize(("process", "horizon", "seed"), SMALL[:6])
def test_returned_plans_are_valid_in_the_game(process: PeriodicArrivals, horizon: float, seed: int) -> None:
    arrivals = _schedule(process, horizon, seed)
    res = clairvoyant(P, arrivals, horizon, motion="free")
    assert res.captures >= 1
    _replay(arrivals, horizon, res)


def test_waiting_ahead_gains_a_capture() -> None:
    # the api defender idles toward the centre and reaches the third intruder too late; flying
    # ahead to the next ray's waiting point wins it (found by the search, checked by the replay)
    arrivals = PeriodicArrivals(8.0).schedule(72.0, np.random.default_rng(np.random.SeedSequence(2023, spawn_key=(2,))))
    api = clairvoyant(P, arrivals, 72.0, contacts="reject")
    free = clairvoyant(P, arrivals, 72.0, motion="free")
    assert free.proven and free.captures > api.captures
    assert any(isinstance(d, WaitAt) for _, d in free.plan)
    _replay(arrivals, 72.0, free)


def test_errors() -> None:
    arrivals = [Arrival(0.0, 0.0)]
    with pytest.raises(ValueError, match="motion='fly'"):
        clairvoyant(P, arrivals, 10.0, motion="fly")
    with pytest.raises(ValueError, match="contacts='maybe'"):
        clairvoyant(P, arrivals, 10.0, contacts="maybe")
    with pytest.raises(ValueError, match="only motion='free' has waiting points"):
        clairvoyant(P, arrivals, 10.0, waiting_points=3)
    with pytest.raises(ValueError, match="waiting_points=0"):
        clairvoyant(P, arrivals, 10.0, motion="free", waiting_points=0)
    with pytest.raises(ValueError, match=r"radii must be in \[0, spawn_radius - sensing_radius\]"):
        clairvoyant(P, arrivals, 10.0, motion="free", waiting_points=[9.5])
    with pytest.raises(ValueError, match="ahead=-1"):
        clairvoyant(P, arrivals, 10.0, motion="free", ahead=-1)
    with pytest.raises(ValueError, match=r"waiting_points=1.5: give a count >= 1 \(an integer\) or a sequence"):
        clairvoyant(P, arrivals, 10.0, motion="free", waiting_points=1.5)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"waiting_points='35': give a count"):
        clairvoyant(P, arrivals, 10.0, motion="free", waiting_points="35")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"waiting_points=\[3.0, 'x'\]: every radius must be a number"):
        clairvoyant(P, arrivals, 10.0, motion="free", waiting_points=[3.0, "x"])  # type: ignore[list-item]


@pytest.mark.parametrize("trial", range(3))
def test_free_is_never_below_an_online_policy_of_the_game(trial: int) -> None:
    # the online policies play the real game (engine, re-planning, every contact), on the same arrivals
    from tdsim.engine import EngineOptions, TrialSpec, run_trial
    from tdsim.io.trial_specs import trial_rng
    from tdsim.model.params import PAPER_PARAMS
    from tdsim.strategies import make_strategy

    process, horizon = PeriodicArrivals(4.0), 32.0
    arrivals = process.schedule(horizon, trial_rng(2023, trial))
    free = clairvoyant(PAPER_PARAMS, arrivals, horizon, motion="free")
    assert free.proven
    rules: list[dict[str, object]] = [{"idle_stop": "guaranteed"}, {"idle_stop": "center"}]
    rules.append({"idle_stop": "radius", "idle_radius": 6.0})
    for name in ("earliest_breach", "earliest_engagement"):
        for rule in rules:
            spec = TrialSpec(PAPER_PARAMS, process, make_strategy(name), horizon, EngineOptions(**rule))  # type: ignore[arg-type]
            online = int(run_trial(spec, trial_rng(2023, trial)).summary["n_captured"])
            assert online <= free.captures, (name, rule)


@pytest.mark.parametrize(("seed", "period", "trial"), [(99, 3.0, 4), (99, 4.0, 3)])
def test_free_is_never_below_the_online_policies_on_these_small_instances(seed: int, period: float, trial: int) -> None:
    # found by a sweep of 6 (4) arrivals x periods x 10 trials x 3 strategies x 6 idle radii, when the free class
    # rejected every non-target contact and idled to the guaranteed radius only: (99, 3, 4) Earliest Breach
    # captures 2 (chasing intruder 0 it is sensed by intruder 1, which breaches anyway), the class 1;
    # (99, 4, 3) Earliest Breach idling at radius 6 captures 2, the class 1
    from tdsim.engine import EngineOptions, TrialSpec, run_trial
    from tdsim.io.trial_specs import trial_rng
    from tdsim.model.params import PAPER_PARAMS
    from tdsim.strategies import make_strategy

    process = PeriodicArrivals(period)
    horizon = (6.0 if period == 3.0 else 4.0) * period
    arrivals = process.schedule(horizon, trial_rng(seed, trial))
    free = clairvoyant(PAPER_PARAMS, arrivals, horizon, motion="free")
    assert free.proven
    for options in (EngineOptions(), EngineOptions(idle_stop="radius", idle_radius=6.0)):
        spec = TrialSpec(PAPER_PARAMS, process, make_strategy("earliest_breach"), horizon, options)
        online = int(run_trial(spec, trial_rng(seed, trial)).summary["n_captured"])
        assert online <= free.captures, options
