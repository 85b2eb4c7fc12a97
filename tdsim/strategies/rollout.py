"""Lookahead by rollout, in the simplified game of the clairvoyant yardstick.

At a decision, every option (each capturable candidate, and waiting) is scored over the same
``samples`` futures (common random numbers): the option, then the base policy (Earliest Breach)
played in the forward model below; the highest mean score wins, ties going to the base policy's
choice, so ``lookahead = 0`` is the base policy exactly.

**A future** is the intruders in their run now (the candidates), the announced arrivals
(``DecisionContext.announced`` where the game gives warning time: their times, angles and speed
ratios, used exactly) and, after the last of them, arrivals drawn from the periodic process of
``period`` (the multiples of the period, uniform angles) up to the window's end now +
``lookahead``. Only the part nobody announced is sampled: with the whole window announced the
``samples`` futures coincide. They are drawn from a stream seeded by (``seed``, the decision
time), so the choice is a function of the context and the strategy is pure.

**The score of a future** (``end``) values what the window leaves undecided, because "captures
within the window" (``"captures"``, the historical objective) makes letting an intruder through
look free whenever a later capture inside the window replaces it:

- ``"fates"`` (the default): the window's intruders (those in play now and those arriving before
  the window's end) are played to their fates, captured or breached, with no arrival after the
  end; the score is how many of them are captured. The set is the same for every option, so
  the score is that set's size minus its losses: a decline is charged exactly unless a capture of
  the same set replaces it. It plays past the window's end (dearer).
- ``"lost"``: the captures completed within the window minus the intruders that breach within it;
  an intruder still in play (or a capture completing) after the end counts 0. It stops at the end.
- ``"captures"``: the captures completed within the window only.

**The forward model** is the simplified game of `tdsim.studies.clairvoyant` (stated there): engage
by the earliest sensing-safe engagement flown to the capture, wait until the next arrival,
unengaged intruders run radially and breach, no non-target contacts. A wait is the engine's: the
idle run to the guaranteed radius, or, with ``warning_time`` w > 0 (the game's, which the
defender knows), the engine's warned wait (``warned_idle: waiting_point``): once the next arrival
is announced (w before it spawns) the defender flies straight to its waiting point
(`tdsim.model.waiting.earliest_ray_point`, as `tdsim.engine.announcements` chooses it) and holds
there, and every announcement is a decision of the base policy, as it is an epoch of the engine.
Every arrival of a future, sampled ones included, counts as announced w before it spawns. The
decision itself is then played in the exact game by the engine.

Not registered for scenario files: it needs the game's parameters and the arrival period, which a
scenario's strategy does not receive yet; construct it in Python (`Rollout(params, period, ...)`).
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from tdsim.engine.announcements import WAIT_CLEARANCE
from tdsim.engine.decisions import DecisionContext
from tdsim.model.engagement import earliest_engagement
from tdsim.model.geometry import Point
from tdsim.model.params import GameParams
from tdsim.model.waiting import earliest_ray_point

ENDS = ("fates", "lost", "captures")
"""How a future's score values the end of the window (module docstring)."""


@dataclass(frozen=True, slots=True)
class FutureIntruder:
    """An intruder of a future: when it was (or will be) on the spawn circle, its angle and speed ratio."""

    t0: float
    theta: float
    speed: float


@functools.lru_cache(maxsize=32)
def _params_at(p: GameParams, speed: float) -> GameParams:
    """The game's parameters for an intruder of its own speed ratio (the solver reads it there)."""
    return p if speed == p.speed_ratio else dataclasses.replace(p, speed_ratio=speed, check_assumption=False)


def _position(p: GameParams, it: FutureIntruder, t: float) -> Point:
    r = p.spawn_radius - it.speed * (t - it.t0)
    return (r * math.cos(it.theta), r * math.sin(it.theta))


def _breach(p: GameParams, it: FutureIntruder) -> float:
    return it.t0 + p.tsr_width / it.speed


def _idle(p: GameParams, x: Point, seconds: float) -> Point:
    """Where the idle run toward the guaranteed radius takes the defender in ``seconds``."""
    r, r_stop = math.hypot(*x), max(0.0, p.guaranteed_radius)
    if r <= r_stop:
        return x
    s = max(r_stop, r - seconds) / r
    return (x[0] * s, x[1] * s)


def _toward(x: Point, w: Point, seconds: float) -> Point:
    """Where a straight flight at speed 1 from ``x`` toward ``w``, holding there, is after ``seconds``."""
    dist = math.hypot(w[0] - x[0], w[1] - x[1])
    if dist <= seconds:
        return w
    s = seconds / dist
    return (x[0] + (w[0] - x[0]) * s, x[1] + (w[1] - x[1]) * s)


def wait_step(
    p: GameParams, t: float, x: Point, pool: Sequence[FutureIntruder], warning: float = 0.0
) -> tuple[float, Point] | None:
    """The engine's wait from ``x`` at ``t`` (module docstring) to the next decision: the next
    arrival, or with ``warning`` > 0 an announcement before it; (its time, the defender's position
    then), or None when nothing arrives after ``t``."""
    later = [it for it in pool if it.t0 > t]
    if not later:
        return None
    first = min(later, key=lambda it: it.t0)
    if warning <= 0.0:
        return first.t0, _idle(p, x, first.t0 - t)
    stop = min([first.t0] + [it.t0 - warning for it in later if t < it.t0 - warning < first.t0])
    if first.t0 - warning > t:  # not announced yet: the idle run until its announcement
        return stop, _idle(p, x, stop - t)
    outer = p.spawn_radius - p.sensing_radius * (1.0 + WAIT_CLEARANCE)
    return stop, _toward(x, earliest_ray_point(x, first.t0 - t, first.theta, outer), stop - t)


def base_play(
    p: GameParams,
    t: float,
    x: Point,
    pool: Sequence[FutureIntruder],
    end: float,
    mode: str,
    warning: float = 0.0,
) -> int:
    """The score (``mode``, one of `ENDS`) of Earliest Breach in the forward model from the defender
    at ``x`` at time ``t``, against the intruders of ``pool`` not yet decided, for a window ending at
    ``end``, with the game's warning time ``warning``. The caller gives only intruders arriving before ``end``."""
    got = 0
    pool = list(pool)
    fates = mode == "fates"
    while fates or t < end:
        alive = sorted(
            (it for it in pool if it.t0 <= t < _breach(p, it)), key=lambda it: (_breach(p, it), it.t0, it.theta)
        )
        for it in alive:
            e = earliest_engagement(_params_at(p, it.speed), x, _position(p, it, t))
            if e is not None:
                pool.remove(it)
                t_c = t + e.capture_time
                if fates or t_c <= end:
                    got += 1
                t, x = t_c, e.capture_point
                break
        else:
            step = wait_step(p, t, x, pool, warning)
            if step is None:
                break
            t, x = step
    if mode == "lost":
        got -= sum(1 for it in pool if _breach(p, it) <= end)
    return got


@dataclass(frozen=True, slots=True)
class Rollout:
    """Choose the option with the best mean score over common sampled futures (module docstring)."""

    params: GameParams
    period: float
    samples: int = 4
    lookahead: float = 20.0
    seed: int = 0
    end: str = "fates"
    warning_time: float = 0.0
    name: str = "rollout"
    pure: ClassVar[bool] = True

    def __post_init__(self) -> None:
        if not (isinstance(self.samples, int) and self.samples >= 1):
            raise ValueError(f"samples={self.samples!r}: must be an integer >= 1")
        if not (math.isfinite(self.lookahead) and self.lookahead >= 0):
            raise ValueError(f"lookahead={self.lookahead!r}: must be a finite number >= 0")
        if not (math.isfinite(self.period) and self.period > 0):
            raise ValueError(f"period={self.period!r}: must be a finite number > 0")
        if self.end not in ENDS:
            raise ValueError(f"end={self.end!r}: give one of {', '.join(ENDS)}")
        w = self.warning_time
        if isinstance(w, bool) or not isinstance(w, (int, float)) or not (math.isfinite(w) and w >= 0):
            raise ValueError(f"warning_time={w!r}: must be a finite number >= 0 (the game's warning time)")

    def known(self, ctx: DecisionContext) -> dict[int, FutureIntruder]:
        """The candidates as intruders of the forward model, by id (speed from the breach time
        where the context gives it, else the game's)."""
        p, now = self.params, ctx.time
        out: dict[int, FutureIntruder] = {}
        for c in ctx.candidates:
            left = c.breach_time - now if math.isfinite(c.breach_time) else math.nan
            speed = (c.radius - p.target_radius) / left if left > 0 else p.speed_ratio
            if abs(speed - p.speed_ratio) <= 1e-9:
                speed = p.speed_ratio  # the game's own intruders: no rounding of the breach time
            out[c.id] = FutureIntruder(
                now - (p.spawn_radius - c.radius) / speed, math.atan2(c.position[1], c.position[0]), speed
            )
        return out

    def futures(self, ctx: DecisionContext) -> list[list[FutureIntruder]]:
        """The ``samples`` futures of the decision, shared by every option: the announced arrivals
        before the window's end exactly, then sampled arrivals after the last announced one."""
        p, now = self.params, ctx.time
        end = now + self.lookahead
        announced = [FutureIntruder(a.time, a.angle, a.speed_ratio) for a in ctx.announced if now < a.time < end]
        after = max([now] + [a.time for a in ctx.announced])
        k0 = math.floor(after / self.period + 1e-9) + 1
        times = []
        k = k0
        while k * self.period < end:
            times.append(k * self.period)
            k += 1
        rng = np.random.default_rng([self.seed, round(now * 1e6)])
        out = []
        for _ in range(self.samples):
            angles = rng.uniform(-math.pi, math.pi, len(times))
            out.append(
                announced + [FutureIntruder(t, float(th), p.speed_ratio) for t, th in zip(times, angles, strict=True)]
            )
        return out

    def scores(self, ctx: DecisionContext) -> dict[int | None, list[int]]:
        """Every option's score in each future (the same futures, in the same order, for every
        option): capturable candidates by radius, then waiting (None)."""
        p, now = self.params, ctx.time
        end = now + self.lookahead
        by_radius = sorted(ctx.candidates, key=lambda c: (c.radius, c.id))
        capturable = [c.id for c in by_radius if ctx.engagement(c.id) is not None]
        known = self.known(ctx)
        futures = self.futures(ctx)
        out: dict[int | None, list[int]] = {}
        for option in [*capturable, None]:
            row = []
            for future in futures:
                if option is None:
                    pool = list(known.values()) + future
                    step = wait_step(p, now, ctx.defender, pool, self.warning_time)
                    if step is None:
                        # nothing arrives: the intruders in play breach (lost) or stay undecided
                        row.append(base_play(p, now, ctx.defender, [], end, self.end) - self._lost_now(pool, end))
                        continue
                    row.append(base_play(p, *step, pool, end, self.end, self.warning_time))
                else:
                    e = ctx.engagement(option)
                    assert e is not None
                    t_c = now + e.capture_time
                    pool = [it for i, it in known.items() if i != option] + future
                    first = 1 if (self.end == "fates" or t_c <= end) else 0
                    row.append(first + base_play(p, t_c, e.capture_point, pool, end, self.end, self.warning_time))
            out[option] = row
        return out

    def _lost_now(self, pool: list[FutureIntruder], end: float) -> int:
        """Waiting with nothing to come: in 'lost' mode, the intruders in play that breach by the end."""
        return sum(1 for it in pool if _breach(self.params, it) <= end) if self.end == "lost" else 0

    def choose(self, ctx: DecisionContext) -> int | None:
        by_radius = sorted(ctx.candidates, key=lambda c: (c.radius, c.id))
        capturable = [c for c in by_radius if ctx.engagement(c.id) is not None]
        base = capturable[0].id if capturable else None
        if self.lookahead == 0 or not capturable:
            # nothing to compare (the window is empty, or waiting is the only option): the base choice
            return base
        means = {o: sum(row) / self.samples for o, row in self.scores(ctx).items()}
        best = max(means.values())
        if means[base] == best:
            return base
        return next(o for o in means if means[o] == best)
