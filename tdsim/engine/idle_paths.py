"""Idle flights that keep out of the intruders a teammate is about to engage (teams of two or more).

A defender without a target flies back to its station (or on its idle radial run). On the way it may
come within the sensing radius of an intruder that a teammate has planned to engage: that contact is a
full-information phase against the wrong defender, whose Apollonius circle may meet the target (a
breach the teammate's plan would have prevented). The ring argument (`tdsim.model.ring`) assumes no
such contact.

The rule (`guard`): an intruder is *reserved* while it runs radially and a teammate flies a plan toward
its engagement (``engage``, planned instant t_e). An idle flight (its legs, then holding at their end)
that would enter a reserved intruder's sensing disc before that intruder's t_e is cut short: the
defender flies the longest prefix of the same straight leg after which it can hold, still, without
entering any reserved disc before its t_e (found by bisection on the fraction of the leg, each candidate
checked exactly with the engine's contact kernel, `tdsim.engine.contacts.first_entry`); it holds there
and decides again at the latest t_e among the reserved intruders its full flight would have met (by
then they are engaged, or their fate changed). Where even holding where it is would be sensed, it steps
aside instead: the shortest straight step, then a hold, that no reserved intruder senses before its t_e
(away from the intruder's radial line, else straight away from it; `_step_aside`); where no step of up
to four sensing radii does, the flight is left as planned. The rule is applied when an idle flight is
planned and, to every idle teammate (flying or holding at its station), whenever a defender commits to
a new planned engagement. A single defender is never guarded (the paper's game).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, NamedTuple

from tdsim.engine.bodies import RADIAL, Intruder, leg_geometry
from tdsim.engine.contacts import first_entry
from tdsim.model.engagement import Leg

if TYPE_CHECKING:
    from tdsim.engine.bodies import Defender
    from tdsim.engine.game import Game

__all__ = ["BISECTIONS", "Guarded", "guard", "reserved"]

BISECTIONS = 40
"""Bisection steps on the fraction of the leg flown (2^-40 of the leg: far below any length of the game)."""
SLACK = 1e-6
"""A guarded flight stays out of a reserved disc until this long after the planned engagement: a contact at
the very instant would tie with the planned one (and win by a rounding)."""
STEP_ASIDE_MAX = 4.0
"""The longest step aside, in sensing radii."""


class Guarded(NamedTuple):
    """The idle legs to fly, and when to decide again (nan: no hold, the flight is unchanged)."""

    legs: list[Leg]
    resume: float


class _Path:
    """What `first_entry` reads of a defender: its segments, their bounding box and its speed."""

    __slots__ = ("box", "segs", "speed")

    def __init__(self, legs: list[Leg], speed: float) -> None:
        self.segs, self.box = leg_geometry(legs)
        self.speed = speed


def reserved(game: Game, d: Defender) -> list[tuple[Intruder, float]]:
    """(intruder, planned engagement instant) of every radially running intruder a teammate of ``d`` plans to engage."""
    out = []
    for o in game.defenders:
        if o is d or o.mode != "engage" or not math.isfinite(o.plan_t):
            continue
        it = game.alive.get(o.target)
        if it is not None and it.state == RADIAL:
            out.append((it, min(o.plan_t, it.t_breach)))
    return out


def _met(path: _Path, blocks: list[tuple[Intruder, float]], now: float) -> list[float]:
    """The planned instants of the reserved intruders whose discs the path enters before them (+ `SLACK`)."""
    out = []
    for it, t_e in blocks:
        end = t_e + SLACK
        if end > now and first_entry(it, path, now, it.p.sensing_radius, end) < end:  # type: ignore[arg-type]
            out.append(t_e)
    return out


def guard(game: Game, d: Defender, legs: list[Leg], now: float) -> Guarded:
    """The rule of the module applied to the idle ``legs`` of ``d`` planned at ``now`` (one leg or a hold)."""
    blocks = reserved(game, d)
    if not blocks:
        return Guarded(legs, math.nan)
    met = _met(_Path(legs, d.speed), blocks, now)
    if not met:
        return Guarded(legs, math.nan)
    leg = legs[0]

    def cut(s: float) -> list[Leg]:
        x = leg.x0 + s * (leg.x1 - leg.x0)
        y = leg.y0 + s * (leg.y1 - leg.y0)
        return [Leg(now, now + s * (leg.t1 - leg.t0), leg.x0, leg.y0, x, y)]

    if _met(_Path(cut(0.0), d.speed), blocks, now):
        away = _step_aside(d, blocks, now, leg.x0, leg.y0)  # holding here is sensed too
        return Guarded(legs, math.nan) if away is None else Guarded(away, max(met))
    lo, hi = 0.0, 1.0
    for _ in range(BISECTIONS):
        mid = 0.5 * (lo + hi)
        if _met(_Path(cut(mid), d.speed), blocks, now):
            hi = mid
        else:
            lo = mid
    return Guarded(cut(lo), max(met))


def _step_aside(d: Defender, blocks: list[tuple[Intruder, float]], now: float, x: float, y: float) -> list[Leg] | None:
    """The shortest straight step (then a hold) out of every reserved intruder's way, or None.

    Directions tried, in order, for the reserved intruder whose disc the hold would enter first: away from
    its radial line (perpendicular to it), then straight away from the intruder; lengths up to
    `STEP_ASIDE_MAX` sensing radii, the shortest safe one by bisection (each candidate checked exactly).
    """
    hold = _Path([Leg(now, now, x, y, x, y)], d.speed)
    first = min(
        (first_entry(it, hold, now, it.p.sensing_radius, t_e), k)  # type: ignore[arg-type]
        for k, (it, t_e) in enumerate(blocks)
    )
    it = blocks[first[1]][0]
    ix, iy = it.pos(now)
    r = math.hypot(ix, iy)
    ux, uy = (ix / r, iy / r) if r > 0.0 else (1.0, 0.0)
    dx, dy = x - ix, y - iy
    along = dx * ux + dy * uy
    px, py = dx - along * ux, dy - along * uy
    norm = math.hypot(px, py)
    perp = (px / norm, py / norm) if norm > 1e-12 else (-uy, ux)
    dist = math.hypot(dx, dy)
    directions = [perp] + ([(dx / dist, dy / dist)] if dist > 1e-12 else [])
    reach = STEP_ASIDE_MAX * it.p.sensing_radius

    def step(wx: float, wy: float, length: float) -> list[Leg]:
        return [Leg(now, now + length / d.speed, x, y, x + length * wx, y + length * wy)]

    for wx, wy in directions:
        if _met(_Path(step(wx, wy, reach), d.speed), blocks, now):
            continue
        lo, hi = 0.0, reach
        for _ in range(BISECTIONS):
            mid = 0.5 * (lo + hi)
            if _met(_Path(step(wx, wy, mid), d.speed), blocks, now):
                lo = mid
            else:
                hi = mid
        return step(wx, wy, hi)
    return None
