"""A team's flights that keep out of the intruders a teammate is about to engage (teams of two or more).

A defender may come within the sensing radius of an intruder that a teammate has planned to engage:
that contact is a full-information phase against the wrong defender, whose Apollonius circle may meet
the target (a breach the teammate's plan would have prevented). The ring argument (`tdsim.model.ring`)
assumes no such contact. An intruder is *reserved* while it runs radially and a teammate flies a plan
toward its engagement (``engage``, planned instant t_e); a flight *meets* it if it enters the intruder's
sensing disc before t_e (+ `SLACK`), checked exactly with the engine's contact kernel
(`tdsim.engine.contacts.first_entry`). Two rules, applied when a flight is planned:

* **Engagement flights** (`blocking`): a plan whose flight (its legs to the planned engagement, then its
  planned chase leg to the capture point) meets a reserved intruder is not available at this epoch: the
  engine's solve (`tdsim.engine.game.Game.solve`) reports the intruder not capturable by this defender
  now, so the strategy or the team rule chooses another intruder or defender. An idle defender decides
  again when the first reservation ends (`decide_again_at`: by then that intruder is engaged). A plan that
  starts with the defender already in contact (``method: contact``) is not checked.
* **Idle flights** (`guard`): an idle flight (its leg, then holding at its end) that meets a reserved
  intruder is replaced by the shortest safe *visible* flight when the leg flies inward (its end E is
  nearer the centre than its start P): straight to a point Q of the circle |x| = |E| that P sees
  (cos angle(P, Q) >= |E|/|P|, `VISIBLE_POINTS` candidates over that arc, its two tangent points
  included), then along the chord Q -> E, then holding at E. Each such flight is at most as long to
  the circle as the tangent from P, and the tangent length shrinks at least as fast as a flight
  along any segment aimed into the disc (power of a point), so replacing a return leg this way never
  delays the defender's re-entry into the disc beyond the ring argument's ``sqrt(r_c^2 - r_g^2)``.
  Where no visible flight is safe, the defender flies the longest prefix of the same straight leg
  after which it can hold, still, without meeting any reserved intruder (bisection on the fraction
  of the leg); it holds there and decides again at the latest t_e among the reserved intruders its
  full flight would have met. Where even holding where it is would be sensed, it steps aside instead:
  the shortest straight step, then a hold, that no reserved intruder senses before its t_e (away
  from the intruder's radial line, else straight away from it; `_step_aside`); where no step of up to
  four sensing radii does, the flight is left as planned. A hold or a step aside outside the disc is
  the one case the ring argument does not cover. The idle rule is applied when an idle flight is
  planned and, to every idle teammate (flying or holding at its station), whenever a defender commits
  to a new planned engagement.

A single defender is never guarded (the paper's game).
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

__all__ = [
    "BISECTIONS",
    "VISIBLE_POINTS",
    "Guarded",
    "blocking",
    "decide_again_at",
    "guard",
    "radial_first",
    "reserved",
]

BISECTIONS = 40
"""Bisection steps on the fraction of the leg flown (2^-40 of the leg: far below any length of the game)."""
SLACK = 1e-6
"""A guarded flight stays out of a reserved disc until this long after the planned engagement: a contact at
the very instant would tie with the planned one (and win by a rounding)."""
STEP_ASIDE_MAX = 4.0
"""The longest step aside, in sensing radii."""
VISIBLE_POINTS = 33
"""Candidate points Q over the visible arc of an inward idle flight (odd: the radial point is one)."""


class Guarded(NamedTuple):
    """The idle legs to fly (the planned ones, unchanged, when safe), and when to decide again (nan: no hold)."""

    legs: list[Leg]
    resume: float


class _Path:
    """What `first_entry` reads of a defender: its segments, their bounding box and its speed."""

    __slots__ = ("box", "segs", "speed")

    def __init__(self, legs: list[Leg], speed: float) -> None:
        self.segs, self.box = leg_geometry(legs)
        self.speed = speed


def reserved(
    game: Game, d: Defender, exclude: int = -1, deciding: frozenset[int] = frozenset()
) -> list[tuple[Intruder, float]]:
    """(intruder, planned engagement instant) of every radially running intruder a teammate of ``d`` plans to
    engage (but ``exclude``, and the teammates in ``deciding``)."""
    out = []
    for o in game.defenders:
        if o is d or o.mode != "engage" or not math.isfinite(o.plan_t) or o.target == exclude or o.id in deciding:
            continue
        it = game.alive.get(o.target)
        if it is not None and it.state == RADIAL:
            out.append((it, min(o.plan_t, it.t_breach)))
    return out


def blocking(game: Game, d: Defender, target: int, legs: list[Leg], now: float) -> bool:
    """The engagement rule: does ``d``'s engagement flight ``legs`` (toward ``target``) meet a reserved
    intruder (then the plan is not flown at this epoch)? The reservations of
    teammates deciding in the same team epoch do not count (`tdsim.engine.epochs.Epochs.deciding`): the
    decisions of one epoch are made together, so a plan does not depend on the order in which the epoch
    commits its answers (or on whether an outside decider answers it)."""
    blocks = reserved(game, d, target, game.epochs.deciding(now))
    return bool(blocks) and bool(_met(_Path(legs, d.speed), blocks, now))


def decide_again_at(game: Game, d: Defender) -> float:
    """When ``d``, idle after an epoch, decides again (nan: at its usual wake-ups only).

    If an intruder runs radially that nobody engages while a teammate holds a reservation, at the first
    reservation's end: the engagement rule may have refused a plan that crossed it. Read from the game's
    state, never from what was solved, so an epoch's solves have no side effect."""
    now = game.env.now
    claimed = {o.target for o in game.defenders if o.mode in ("engage", "chase")}
    if not any(it.state == RADIAL and it.t_breach > now and it.id not in claimed for it in game.alive.values()):
        return math.nan
    ends = [t_e for _, t_e in reserved(game, d) if t_e > now]
    return min(ends) if ends else math.nan


def radial_first(now: float, x: tuple[float, float], station: tuple[float, float], speed: float) -> list[Leg]:
    """The return from ``x`` (outside the station's circle) that enters the circle radially, then flies the chord."""
    r, r_s = math.hypot(*x), math.hypot(*station)
    s = r_s / r
    qx, qy = x[0] * s, x[1] * s
    t_q = now + (r - r_s) / speed
    chord = math.hypot(station[0] - qx, station[1] - qy)
    return [Leg(now, t_q, x[0], x[1], qx, qy), Leg(t_q, t_q + chord / speed, qx, qy, station[0], station[1])]


def _met(path: _Path, blocks: list[tuple[Intruder, float]], now: float) -> list[float]:
    """The planned instants of the reserved intruders whose discs the path enters before them (+ `SLACK`)."""
    out = []
    for it, t_e in blocks:
        end = t_e + SLACK
        if end > now and first_entry(it, path, now, it.p.sensing_radius, end) < end:  # type: ignore[arg-type]
            out.append(t_e)
    return out


def guard(game: Game, d: Defender, legs: list[Leg], now: float, enter_first: bool = False) -> Guarded:
    """The idle rule applied to the idle ``legs`` of ``d`` planned at ``now`` (a flight or a hold; a hold or a cut
    applies to the first leg). ``enter_first``: of the safe visible flights, the one that reaches the circle first
    (else the shortest)."""
    blocks = reserved(game, d)
    if not blocks:
        return Guarded(legs, math.nan)
    met = _met(_Path(legs, d.speed), blocks, now)
    if not met:
        return Guarded(legs, math.nan)
    leg = legs[0]
    around = _visible_flight(d, blocks, now, leg.x0, leg.y0, legs[-1].x1, legs[-1].y1, enter_first)
    if around is not None:
        return Guarded(around, math.nan)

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


def _visible_flight(
    d: Defender,
    blocks: list[tuple[Intruder, float]],
    now: float,
    px: float,
    py: float,
    ex: float,
    ey: float,
    enter_first: bool,
) -> list[Leg] | None:
    """The shortest flight P -> Q -> E that meets no reserved intruder, Q on the circle |x| = |E| seen from
    P (``enter_first``: the shortest P -> Q); None if none does, or if E is not nearer the centre than P."""
    r_p, r_e = math.hypot(px, py), math.hypot(ex, ey)
    if not 0.0 < r_e < r_p:
        return None
    omega = math.acos(r_e / r_p)  # the visible arc's half width, seen from the centre
    base = math.atan2(py, px)
    flights = []
    for k in range(VISIBLE_POINTS):
        phi = base + omega * (2.0 * k / (VISIBLE_POINTS - 1) - 1.0)
        qx, qy = r_e * math.cos(phi), r_e * math.sin(phi)
        first, second = math.hypot(qx - px, qy - py), math.hypot(ex - qx, ey - qy)
        flights.append((first if enter_first else first + second, first, second, qx, qy))
    flights.sort()
    speed = d.speed
    for _, first, second, qx, qy in flights:
        t_q = now + first / speed
        legs = [Leg(now, t_q, px, py, qx, qy), Leg(t_q, t_q + second / speed, qx, qy, ex, ey)]
        if not _met(_Path(legs, speed), blocks, now):
            return legs
    return None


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
