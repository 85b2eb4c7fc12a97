"""Sensing contacts between one defender's legs and one intruder's current segment: pure kernels.

A contact is the defender coming within the intruder's sensing radius: the first root of a
quadratic along each leg, in the intruder's frame (`geometry.first_contact_time`). Touches
shallower than `tolerances.sensing_tol` (grazing: relative to the radius, never below what rounding
leaves at the clock's time) are not counted, so rounding cannot alternate entry and exit at one
instant. An exact box prune skips the leg scan when the two paths' bounding boxes over the window
are farther apart than the radius.
"""

from __future__ import annotations

import math

from tdsim.engine.bodies import Defender, Intruder
from tdsim.model import geometry as geo
from tdsim.model import tolerances
from tdsim.model.tolerances import PairTolerances


def first_entry(
    it: Intruder, d: Defender, now: float, radius: float, t_max: float, tols: PairTolerances | None = None
) -> float:
    """The first time in [now, t_max) at which ``d`` enters ``it``'s disc of ``radius`` (inf: none).

    ``tols``: the pair's cached tolerances (the game's; ``radius`` is then the intruder's own); None:
    computed for this call."""
    # exact prune: if the boxes around both paths over [now, t_max] are farther apart
    # than the radius (with a margin far above rounding), no leg can bring a contact
    ivx, ivy = it.vx, it.vy
    ix0, iy0, it0 = it.x0, it.y0, it.t0
    ts = it.t_stop
    da, db = (now if now < ts else ts) - it0, (t_max if t_max < ts else ts) - it0
    ax, bx = ix0 + ivx * da, ix0 + ivx * db
    ay, by = iy0 + ivy * da, iy0 + ivy * db
    if ax > bx:
        ax, bx = bx, ax
    if ay > by:
        ay, by = by, ay
    xlo, xhi, ylo, yhi = d.box
    gx = ax - xhi if ax > xhi else (xlo - bx if xlo > bx else 0.0)
    gy = ay - yhi if ay > yhi else (ylo - by if ylo > by else 0.0)
    if tols is None:
        margin = tolerances.prune_margin(it.p, t_max, d.speed)
    else:  # the hottest test of the engine: the cached tolerance, inline
        prune = tols.prune
        until = prune.until
        margin = prune.early if -until < t_max < until else prune.of(t_max)
    reach = radius + margin
    if gx * gx + gy * gy > reach * reach:
        return math.inf
    tol = tolerances.sensing_tol(it.p, radius, t_max, d.speed) if tols is None else tols.sensing.at(t_max)
    for t0, t1, x0, y0, vx, vy in d.segs:
        if t1 <= now:
            continue
        s0 = t0 if t0 > now else now
        if s0 >= t_max:
            break
        # relative position and velocity of the defender seen from the intruder
        px = x0 + vx * (s0 - t0) - (ix0 + ivx * (s0 - it0))
        py = y0 + vy * (s0 - t0) - (iy0 + ivy * (s0 - it0))
        rvx, rvy = vx - ivx, vy - ivy
        span = (t1 if t1 < t_max else t_max) - s0
        t = geo.first_contact_time((px, py), (rvx, rvy), radius, span)
        if t is not None and penetrates(px, py, rvx, rvy, span, radius, tol):
            return s0 + t
    return math.inf


def first_exit(
    it: Intruder, d: Defender, now: float, radius: float, t_max: float, tols: PairTolerances | None = None
) -> float:
    """The first time in [now, t_max) at which ``d``, inside ``it``'s disc, leaves it (inf: none)."""
    tol = tolerances.sensing_tol(it.p, radius, t_max, d.speed) if tols is None else tols.sensing.at(t_max)
    for t0, t1, x0, y0, vx, vy in d.segs:
        if t1 <= now:
            continue
        s0 = t0 if t0 > now else now
        if s0 >= t_max:
            break
        ix, iy = it.pos(s0)
        rel, relv = (x0 + vx * (s0 - t0) - ix, y0 + vy * (s0 - t0) - iy), (vx - it.vx, vy - it.vy)
        if math.hypot(*rel) > radius + tol:
            return s0  # already outside at this piece's start (beyond the graze tolerance)
        t = geo.exit_time(rel, relv, radius)
        if s0 + t < t1:
            return s0 + t
    return math.inf


def penetrates(px: float, py: float, vx: float, vy: float, span: float, radius: float, tol: float) -> bool:
    """Does the relative motion p + v t, 0 <= t <= span, come within radius - tol?

    Contacts shallower than the graze tolerance ``tol`` (`tolerances.sensing_tol`) are not sensing events:
    counting them would let rounding alternate entry and exit at one instant.
    """
    v2 = vx * vx + vy * vy
    t = 0.0 if v2 == 0.0 else min(span, max(0.0, -(px * vx + py * vy) / v2))
    if not math.isfinite(t):
        t = 0.0
    return math.hypot(px + vx * t, py + vy * t) < radius - tol
