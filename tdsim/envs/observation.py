"""What a learning agent sees at a decision epoch: K intruder slots, the defender, the time.

Layout of the flat float64 vector (``K`` slots of `SLOT_FEATURES`, then `GLOBAL_FEATURES`):

slot k (the k-th intruder in its radial run by distance to the target centre, closest first;
ties by intruder id): ``valid`` (1; 0 for padding), ``x``, ``y``, ``radius`` (distance to the
target centre), ``distance`` (to the defender), ``in_contact``, ``capturable``, ``tau`` (delay
until the planned engagement), ``time_to_capture`` (tau + the capture run), ``time_to_breach``
(breach time of the radial run minus now). Padding and the engagement entries of a slot that
is not capturable are zeros. Then ``defender_x``, ``defender_y``, ``time``.

Bounds come from the game's geometry (`observation_bounds`): intruders in their radial run lie
inside the spawn circle (radius R = r_T + rho_T); the defender stays within R + 2 rho_A (its
engagement points lie on an intruder's sensing circle, its detours on a polygon circumscribed
about it, its capture points in the TSR); a radial run lasts at most rho_T/nu, and a capture
run at most rho_A/(1 - nu) (the farthest point of the Apollonius circle from the intruder is
nu d/(1 - nu) away at contact distance d = rho_A); the time lies in [0, horizon].
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from tdsim.engine import Candidate, Game
from tdsim.engine.bodies import RADIAL
from tdsim.model.engagement import Engagement
from tdsim.model.geometry import Point
from tdsim.model.params import GameParams

SLOT_FEATURES = (
    "valid",
    "x",
    "y",
    "radius",
    "distance",
    "in_contact",
    "capturable",
    "tau",
    "time_to_capture",
    "time_to_breach",
)
GLOBAL_FEATURES = ("defender_x", "defender_y", "time")
F = len(SLOT_FEATURES)


@dataclass(frozen=True)
class Bounds:
    """Per-feature bounds of one slot and of the global part (see the module docstring)."""

    low: NDArray[np.float64]
    high: NDArray[np.float64]


def observation_bounds(params: GameParams, horizon: float, max_candidates: int) -> Bounds:
    """The Box bounds of the flat observation for ``max_candidates`` slots."""
    r_spawn = params.spawn_radius
    r_def = r_spawn + 2.0 * params.sensing_radius
    t_run = params.tsr_width / params.speed_ratio
    t_capture = t_run + params.sensing_radius / (1.0 - params.speed_ratio)
    slot_low = [0.0, -r_spawn, -r_spawn, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    slot_high = [1.0, r_spawn, r_spawn, r_spawn, r_spawn + r_def, 1.0, 1.0, t_run, t_capture, t_run]
    low = np.array(slot_low * max_candidates + [-r_def, -r_def, 0.0], dtype=np.float64)
    high = np.array(slot_high * max_candidates + [r_def, r_def, float(horizon)], dtype=np.float64)
    return Bounds(low, high)


def ordered(candidates: Sequence[Candidate], max_candidates: int) -> list[Candidate]:
    """The candidates shown in the slots: closest to the target centre first (ties: lower id)."""
    return sorted(candidates, key=lambda c: (c.radius, c.id))[:max_candidates]


def radial_candidates(game: Game, defender: Point, now: float) -> list[Candidate]:
    """The intruders in their radial run as a defender that is not deciding sees them."""
    out = []
    for it in game.alive.values():
        if it.state == RADIAL and it.t_breach > now:
            x, y = it.pos(now)
            dist = math.hypot(x - defender[0], y - defender[1])
            out.append(Candidate(it.id, (x, y), math.hypot(x, y), dist, dist <= it.p.sensing_radius))
    return out


def build(
    game: Game,
    slots: Sequence[Candidate],
    engagement: Callable[[int], Engagement | None] | None,
    defender: Point,
    now: float,
    max_candidates: int,
    bounds: Bounds,
) -> NDArray[np.float64]:
    """The flat observation; ``engagement`` None: no engagement entries (capturable 0)."""
    obs = np.zeros(max_candidates * F + len(GLOBAL_FEATURES), dtype=np.float64)
    for k, c in enumerate(slots):
        row = obs[k * F : (k + 1) * F]
        row[0] = 1.0
        row[1], row[2] = c.position
        row[3] = c.radius
        row[4] = c.distance
        row[5] = 1.0 if c.in_contact else 0.0
        e = engagement(c.id) if engagement is not None else None
        if e is not None:
            row[6] = 1.0
            row[7] = e.tau
            row[8] = e.tau + e.capture_duration
        row[9] = game.alive[c.id].t_breach - now
    base = max_candidates * F
    obs[base], obs[base + 1] = defender
    obs[base + 2] = now
    # rounding at the boundary (a tau equal to the breach time, a position on the spawn circle)
    # must not leave the Box; anything beyond a few ulps is a real violation and is kept
    return np.minimum(np.maximum(obs, bounds.low), bounds.high, out=obs) if _near(obs, bounds) else obs


def _near(obs: NDArray[np.float64], bounds: Bounds) -> bool:
    """True when every entry is within the bounds up to 1e-9 relative slack, and some is outside."""
    out = (obs < bounds.low) | (obs > bounds.high)
    if not out.any():
        return False
    slack = 1e-9 * np.maximum(1.0, np.maximum(np.abs(bounds.low), np.abs(bounds.high)))
    return bool(np.all((obs >= bounds.low - slack) & (obs <= bounds.high + slack)))


def capturable_mask(slots: Sequence[Candidate], engagement: Callable[[int], Engagement | None]) -> list[bool]:
    """Per slot: can the deciding defender capture this intruder (solves each, cached)?"""
    return [engagement(c.id) is not None for c in slots]
