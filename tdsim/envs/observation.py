"""What a learning agent sees at a decision epoch: K intruder slots, the defender, the time.

Layout of the flat float64 vector (``K`` slots of `SLOT_FEATURES`, then `GLOBAL_FEATURES`).
The slot features, their order (closest to the target centre first, ties by intruder id) and
their bounds are defined in `tdsim.strategies.slot_features`, shared with the strategies that
score candidates (`tdsim.strategies.linear_score`), so a policy trained here plays the same
choices inside `run_trial`. Padding slots are zeros. Then ``defender_x``, ``defender_y`` (within
R + 2 rho_A of the centre) and ``time`` (in [0, horizon]).

With a warning time w > 0 (``defender.warning_time``) the vector goes on with ``A`` slots of
`ANNOUNCED_FEATURES`, the arrivals announced and not yet spawned, earliest first (beyond A: not
shown): ``announced`` (1; padding slots are all zeros), ``time_to_spawn`` (in [0, w]),
``spawn_x``, ``spawn_y`` (the spawn point, within R of the centre) and ``speed_ratio`` (in
[0, 1]). ``A`` (`announced_slots`) is fixed per scenario cell: ``floor(w / T) + 1`` for periodic
arrivals (times the batch size for batches), the most that can be announced at once, and
`ANNOUNCED_SLOTS` for Poisson arrivals. Without a warning there are no such slots: the vector is
the one above, entry for entry.

Every entry a few ulps outside its bound (rounding at a boundary) is clamped to it, entry by
entry (`clamp_near`); anything farther out is kept, a real violation the Box check reports.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from tdsim.engine import Announcement, Candidate, Game
from tdsim.engine.bodies import RADIAL
from tdsim.model.engagement import Engagement
from tdsim.model.geometry import Point
from tdsim.model.params import GameParams
from tdsim.strategies.slot_features import (
    SLOT_FEATURES,
    clamp_near,
    defender_reach,
    ordered,
    slot_bounds,
    slot_values,
)

GLOBAL_FEATURES = ("defender_x", "defender_y", "time")
F = len(SLOT_FEATURES)
ANNOUNCED_FEATURES = ("announced", "time_to_spawn", "spawn_x", "spawn_y", "speed_ratio")
ANNOUNCED_SLOTS = 8
"""Announcement slots shown for arrival processes without a bound on the arrivals announced at once."""

__all__ = [
    "ANNOUNCED_FEATURES",
    "ANNOUNCED_SLOTS",
    "GLOBAL_FEATURES",
    "SLOT_FEATURES",
    "Bounds",
    "F",
    "announced_slots",
    "build",
    "capturable_mask",
    "observation_bounds",
    "ordered",
    "radial_candidates",
]


@dataclass(frozen=True)
class Bounds:
    """Per-feature bounds of one slot and of the global part (see the module docstring)."""

    low: NDArray[np.float64]
    high: NDArray[np.float64]


def announced_slots(arrivals: object, warning_time: float) -> int:
    """How many announcement slots an observation has (0 without a warning; module docstring)."""
    if warning_time <= 0:
        return 0
    source = getattr(arrivals, "base", arrivals)  # through HeterogeneousArrivals
    period = getattr(source, "period", None)
    if isinstance(period, (int, float)) and period > 0:
        return int(getattr(source, "size", 1)) * (math.floor(warning_time / period) + 1)
    return ANNOUNCED_SLOTS


def observation_bounds(
    params: GameParams, horizon: float, max_candidates: int, max_announced: int = 0, warning_time: float = 0.0
) -> Bounds:
    """The Box bounds of the flat observation for ``max_candidates`` slots and ``max_announced``
    announcement slots (announced arrivals at most ``warning_time`` ahead)."""
    slot_low, slot_high = slot_bounds(params)
    r_def = defender_reach(params)
    rs = params.spawn_radius
    low = slot_low * max_candidates + [-r_def, -r_def, 0.0] + [0.0, 0.0, -rs, -rs, 0.0] * max_announced
    high = slot_high * max_candidates + [r_def, r_def, float(horizon)]
    high += [1.0, float(warning_time), rs, rs, 1.0] * max_announced
    return Bounds(np.array(low, dtype=np.float64), np.array(high, dtype=np.float64))


def radial_candidates(game: Game, defender: Point, now: float) -> list[Candidate]:
    """The intruders in their radial run as a defender that is not deciding sees them."""
    out = []
    for it in game.alive.values():
        if it.state == RADIAL and it.t_breach > now:
            x, y = it.pos(now)
            dist = math.hypot(x - defender[0], y - defender[1])
            out.append(Candidate(it.id, (x, y), math.hypot(x, y), dist, dist <= it.p.sensing_radius, it.t_breach))
    return out


def build(
    game: Game,
    slots: Sequence[Candidate],
    engagement: Callable[[int], Engagement | None] | None,
    defender: Point,
    now: float,
    max_candidates: int,
    bounds: Bounds,
    max_announced: int = 0,
) -> NDArray[np.float64]:
    """The flat observation; ``engagement`` None: no engagement entries (capturable 0);
    ``max_announced`` announcement slots filled from ``game.announced()``."""
    values: list[float] = []
    alive = game.alive
    for c in slots:
        e = engagement(c.id) if engagement is not None else None
        values += slot_values(c, e, alive[c.id].t_breach - now)
    if len(slots) < max_candidates:
        values += [0.0] * ((max_candidates - len(slots)) * F)
    values += (defender[0], defender[1], now)
    if max_announced:
        values += announced_values(game.announced(), now, game.p.spawn_radius, max_announced)
    out = np.array(values, dtype=np.float64)
    low, high = bounds.low, bounds.high
    if out.shape != low.shape:
        raise ValueError(f"observation of {out.size} entries for bounds of {low.size}")
    below, above = np.less(out, low), np.greater(out, high)  # NaN is neither: kept, as clamp_near keeps it
    if np.count_nonzero(below) or np.count_nonzero(above):  # rare: only these entries need clamp_near
        for i in np.flatnonzero(below | above).tolist():
            out[i] = clamp_near(float(out[i]), float(low[i]), float(high[i]))
    return out


def capturable_mask(slots: Sequence[Candidate], engagement: Callable[[int], Engagement | None]) -> list[bool]:
    """Per slot: can the deciding defender capture this intruder (solves each, cached)?"""
    return [engagement(c.id) is not None for c in slots]


def announced_values(announced: Sequence[Announcement], now: float, spawn_radius: float, slots: int) -> list[float]:
    """The announcement slots' entries: the earliest ``slots`` announcements, then zeros."""
    n = len(ANNOUNCED_FEATURES)
    out = [0.0] * (slots * n)
    for k, a in enumerate(sorted(announced, key=lambda a: a.time)[:slots]):
        row = [1.0, max(0.0, a.time - now), spawn_radius * math.cos(a.angle), spawn_radius * math.sin(a.angle)]
        out[k * n : (k + 1) * n] = [*row, a.speed_ratio]
    return out
