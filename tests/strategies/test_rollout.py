"""Rollout: common random numbers across options, announced arrivals used exactly, the window's end valued."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import tdsim.strategies.rollout as rollout_module
from tdsim.engine.decisions import Announcement, Candidate, DecisionContext
from tdsim.model.engagement import earliest_engagement
from tdsim.model.geometry import Point
from tdsim.model.params import GameParams
from tdsim.strategies import Rollout
from tdsim.strategies.rollout import FutureIntruder, base_play

P = GameParams(target_radius=4, sensing_radius=1, tsr_width=5, speed_ratio=0.75)


def _context(
    now: float, defender: Point, intruders: list[tuple[float, float]], announced: tuple[Announcement, ...] = ()
) -> DecisionContext:
    """A decision at ``now`` with intruders at (radius, angle), solved by the game's planner."""
    candidates = []
    for i, (r, th) in enumerate(intruders):
        pos = (r * math.cos(th), r * math.sin(th))
        breach = now + (r - P.target_radius) / P.speed_ratio
        candidates.append(Candidate(i, pos, r, math.dist(pos, defender), False, breach))
    by_id = {c.id: c for c in candidates}
    return DecisionContext(
        now, defender, candidates, lambda i: earliest_engagement(P, defender, by_id[i].position), announced=announced
    )


def test_every_option_is_scored_on_the_same_futures(monkeypatch: pytest.MonkeyPatch) -> None:
    ctx = _context(10.0, (0.0, 0.0), [(8.0, 0.3), (8.6, 2.5)])
    assert sum(ctx.engagement(c.id) is not None for c in ctx.candidates) == 2  # two options besides waiting
    seen: list[tuple[FutureIntruder, ...]] = []
    real = rollout_module.base_play

    def record(
        p: GameParams, t: float, x: Point, pool: list[FutureIntruder], end: float, mode: str, warning: float = 0.0
    ) -> int:
        seen.append(tuple(it for it in pool if it.t0 > ctx.time))  # the sampled (future) part
        return real(p, t, x, pool, end, mode, warning)

    monkeypatch.setattr(rollout_module, "base_play", record)
    r = Rollout(P, 2.0, samples=5, lookahead=20.0, seed=3)
    scores = r.scores(ctx)
    assert list(scores) == [0, 1, None] and all(len(row) == 5 for row in scores.values())
    # options in turn, the same 5 futures in the same order for each
    per_option = [seen[k * 5 : (k + 1) * 5] for k in range(3)]
    assert len(seen) == 15 and per_option[0] == per_option[1] == per_option[2]
    assert len(set(per_option[0])) == 5  # and the 5 are different draws
    # pure: the same context gives the same futures; another seed others
    assert r.futures(ctx) == r.futures(ctx)
    assert Rollout(P, 2.0, samples=5, lookahead=20.0, seed=4).futures(ctx) != r.futures(ctx)


def test_announced_arrivals_are_used_exactly_and_only_the_rest_is_sampled() -> None:
    announced = (Announcement(12.0, 1.25, 0.75), Announcement(14.0, -2.0, 0.6))
    ctx = _context(10.0, (0.0, 0.0), [(8.0, 0.3)], announced)
    r = Rollout(P, 2.0, samples=4, lookahead=11.0)
    for future in r.futures(ctx):
        assert future[:2] == [FutureIntruder(12.0, 1.25, 0.75), FutureIntruder(14.0, -2.0, 0.6)]
        # sampled: the multiples of T after the last announced arrival, before the window's end (21)
        assert [it.t0 for it in future[2:]] == [16.0, 18.0, 20.0]
    # the whole window announced: every sample is the same future, and so are the scores
    short = Rollout(P, 2.0, samples=6, lookahead=4.5)
    futures = short.futures(ctx)
    assert all(f == futures[0] for f in futures) and [it.t0 for it in futures[0]] == [12.0, 14.0]
    assert all(len(set(row)) == 1 for row in short.scores(ctx).values())
    # without announcements (warning time 0): only sampled arrivals, from the next multiple of T
    plain = _context(10.0, (0.0, 0.0), [(8.0, 0.3)])
    assert [it.t0 for it in r.futures(plain)[0]] == [12.0, 14.0, 16.0, 18.0, 20.0]


def test_the_windows_end_is_valued_by_the_intruders_fates() -> None:
    intruder = FutureIntruder(0.0, 0.0, P.speed_ratio)
    e = earliest_engagement(P, (0.0, 0.0), (P.spawn_radius, 0.0))
    assert e is not None
    end = e.capture_time / 2  # the capture completes after the window's end
    assert base_play(P, 0.0, (0.0, 0.0), [intruder], end, "captures") == 0
    assert base_play(P, 0.0, (0.0, 0.0), [intruder], end, "lost") == 0  # still undecided: counts 0
    assert base_play(P, 0.0, (0.0, 0.0), [intruder], end, "fates") == 1  # played to its fate
    # an intruder no one can reach breaches inside the window: lost counts it, the others do not
    far = (-8.0, 0.0)
    assert earliest_engagement(P, far, (P.spawn_radius, 0.0)) is None
    breach = P.tsr_width / P.speed_ratio
    assert base_play(P, 0.0, far, [intruder], breach + 1.0, "lost") == -1
    assert base_play(P, 0.0, far, [intruder], breach - 1.0, "lost") == 0  # breaches after the end
    assert base_play(P, 0.0, far, [intruder], breach + 1.0, "fates") == 0
    assert base_play(P, 0.0, far, [intruder], breach + 1.0, "captures") == 0


@settings(max_examples=25, deadline=None)
@given(
    r0=st.floats(7.0, 8.9),
    th0=st.floats(-math.pi, math.pi),
    r1=st.floats(7.0, 8.9),
    th1=st.floats(-math.pi, math.pi),
    now=st.floats(1.0, 30.0),
)
def test_fates_score_is_captures_of_one_set(r0: float, th0: float, r1: float, th1: float, now: float) -> None:
    # every option's score counts captures among the same intruders: never above their number
    ctx = _context(now, (0.0, 0.0), [(r0, th0), (r1, th1)])
    r = Rollout(P, 2.0, samples=2, lookahead=8.0, seed=1)
    futures = r.futures(ctx)
    for option, row in r.scores(ctx).items():
        for future, score in zip(futures, row, strict=True):
            assert 0 <= score <= 2 + len(future), option
    assert r.choose(ctx) in {None, *(c.id for c in ctx.candidates if ctx.engagement(c.id) is not None)}


def test_bad_settings_are_refused() -> None:
    with pytest.raises(ValueError, match=r"end='later': give one of fates, lost, captures"):
        Rollout(P, 2.0, end="later")
    with pytest.raises(ValueError, match=r"period=0.0: must be a finite number > 0"):
        Rollout(P, 0.0)
    with pytest.raises(ValueError, match=r"warning_time=-1.0: must be a finite number >= 0"):
        Rollout(P, 2.0, warning_time=-1.0)
    with pytest.raises(ValueError, match=r"warning_time=nan: must be a finite number >= 0"):
        Rollout(P, 2.0, warning_time=math.nan)


@pytest.mark.parametrize(("period", "warning"), [(4.0, 4.0), (8.0, 16.0)])
def test_the_forward_model_waits_as_the_warned_engine_does(period: float, warning: float) -> None:
    # Earliest Breach played by the forward model over the whole horizon against the true arrivals
    # captures what the engine's Earliest Breach captures with that warning time (the first intruder by
    # the strategy, not the paper's rule, as in the model); the idle-run model misses some of them
    from tdsim.engine import EngineOptions, TrialSpec, run_trial
    from tdsim.io.trial_specs import trial_rng
    from tdsim.model.arrivals import PeriodicArrivals
    from tdsim.model.params import PAPER_PARAMS
    from tdsim.strategies import make_strategy

    horizon = 12 * period
    options = EngineOptions(first_intruder="strategy", warning_time=warning)
    idle_agrees = 0
    for trial in range(6):
        arrivals = PeriodicArrivals(period).schedule(horizon, trial_rng(2023, trial))
        pool = [FutureIntruder(a.t, a.theta, PAPER_PARAMS.speed_ratio) for a in arrivals]
        spec = TrialSpec(PAPER_PARAMS, PeriodicArrivals(period), make_strategy("earliest_breach"), horizon, options)
        engine = int(run_trial(spec, trial_rng(2023, trial)).summary["n_captured"])
        assert base_play(PAPER_PARAMS, 0.0, (0.0, 0.0), pool, horizon, "captures", warning) == engine, trial
        idle_agrees += base_play(PAPER_PARAMS, 0.0, (0.0, 0.0), pool, horizon, "captures") == engine
    assert idle_agrees < 6
