"""Lookahead by rollout, in the simplified game of the clairvoyant yardstick.

At a decision, every option (each capturable candidate, and waiting) is scored by the mean number
of captures within ``lookahead`` time units over ``samples`` sampled futures: the option, then the
base policy (Earliest Breach) played to the end of the lookahead. A future is the current
candidates plus arrivals drawn from the periodic process of ``period`` (next arrivals at the
multiples of the period after now, uniform angles), the same futures for every option (common
random numbers), drawn from a stream seeded by (``seed``, the decision time), so the choice is a
function of the context and the strategy is pure. The highest mean wins; ties go to the base
policy's choice, so ``lookahead = 0`` (every score 0) is the base policy exactly.

The forward model is the simplified game of `tdsim.studies.clairvoyant` (stated there): engage by
the earliest sensing-safe engagement flown to the capture, wait on the idle run to the
guaranteed radius until the next arrival, unengaged intruders run radially and breach, no
non-target contacts. The decision itself is then played in the exact game by the engine.

Not registered for scenario files: it needs the game's parameters and the arrival period, which a
scenario's strategy does not receive yet; construct it in Python (`Rollout(params, period, ...)`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from tdsim.engine.decisions import DecisionContext
from tdsim.model.engagement import earliest_engagement
from tdsim.model.geometry import Point
from tdsim.model.params import GameParams


@dataclass(frozen=True)
class _Intruder:
    t0: float  # when it was (or will be) on the spawn circle
    theta: float


def _position(p: GameParams, it: _Intruder, t: float) -> Point:
    r = p.spawn_radius - p.speed_ratio * (t - it.t0)
    return (r * math.cos(it.theta), r * math.sin(it.theta))


def _base_play(p: GameParams, t: float, x: Point, pool: list[_Intruder], end: float) -> int:
    """Captures of Earliest Breach in the simplified game from (t, x) until ``end``."""
    got = 0
    pool = list(pool)
    breach = p.tsr_width / p.speed_ratio
    r_stop = max(0.0, p.guaranteed_radius)
    while t < end:
        alive = sorted((it for it in pool if it.t0 <= t < it.t0 + breach), key=lambda it: (it.t0, it.theta))
        for it in alive:
            e = earliest_engagement(p, x, _position(p, it, t))
            if e is not None:
                pool.remove(it)
                t_c = t + e.capture_time
                if t_c <= end:
                    got += 1
                t, x = t_c, e.capture_point
                break
        else:
            later = [it.t0 for it in pool if it.t0 > t]
            if not later:
                return got
            t_next = min(later)
            r = math.hypot(*x)
            if r > r_stop:
                s = max(r_stop, r - (t_next - t)) / r
                x = (x[0] * s, x[1] * s)
            t = t_next
    return got


@dataclass(frozen=True, slots=True)
class Rollout:
    """Choose the option with the best mean captures over sampled futures (module docstring)."""

    params: GameParams
    period: float
    samples: int = 4
    lookahead: float = 20.0
    seed: int = 0
    name: str = "rollout"
    pure: ClassVar[bool] = True

    def __post_init__(self) -> None:
        if not (isinstance(self.samples, int) and self.samples >= 1):
            raise ValueError(f"samples={self.samples!r}: must be an integer >= 1")
        if not (math.isfinite(self.lookahead) and self.lookahead >= 0):
            raise ValueError(f"lookahead={self.lookahead!r}: must be a finite number >= 0")
        if not (math.isfinite(self.period) and self.period > 0):
            raise ValueError(f"period={self.period!r}: must be a finite number > 0")

    def choose(self, ctx: DecisionContext) -> int | None:
        p = self.params
        by_radius = sorted(ctx.candidates, key=lambda c: (c.radius, c.id))
        capturable = [c for c in by_radius if ctx.engagement(c.id) is not None]
        base = capturable[0].id if capturable else None
        if self.lookahead == 0 or not capturable:
            # nothing to compare (every score is 0, or waiting is the only option): the base choice
            return base
        now, end = ctx.time, ctx.time + self.lookahead
        known = {
            c.id: _Intruder(now - (p.spawn_radius - c.radius) / p.speed_ratio, math.atan2(c.position[1], c.position[0]))
            for c in ctx.candidates
        }
        rng = np.random.default_rng([self.seed, round(now * 1e6)])
        k0 = math.floor(now / self.period + 1e-12) + 1
        n_future = max(0, math.ceil((end - k0 * self.period) / self.period) + 1)
        futures = [
            [_Intruder((k0 + i) * self.period, float(th)) for i, th in enumerate(rng.uniform(0, 2 * math.pi, n_future))]
            for _ in range(self.samples)
        ]
        scores: dict[int | None, float] = {}
        for option in [c.id for c in capturable] + [None]:
            total = 0
            for future in futures:
                if option is None:
                    pool = list(known.values()) + future
                    later = [it.t0 for it in pool if it.t0 > now]
                    if not later:
                        continue
                    t_next = min(later)
                    x = ctx.defender
                    r, r_stop = math.hypot(*x), max(0.0, p.guaranteed_radius)
                    if r > r_stop:
                        s = max(r_stop, r - (t_next - now)) / r
                        x = (x[0] * s, x[1] * s)
                    total += _base_play(p, t_next, x, pool, end)
                else:
                    e = ctx.engagement(option)
                    assert e is not None
                    t_c = now + e.capture_time
                    pool = [it for i, it in known.items() if i != option] + future
                    total += (1 if t_c <= end else 0) + _base_play(p, t_c, e.capture_point, pool, end)
            scores[option] = total / self.samples
        best = max(scores.values())
        if scores[base] == best:
            return base
        return next(o for o in scores if scores[o] == best)
