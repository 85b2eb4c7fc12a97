"""Non-target contacts along a planned flight, played by the game's rule (the clairvoyant's
``contacts="play"``).

A flight (the defender's legs over one move of the search) may come within rho_A of an intruder
it is not after. The game then starts a full-information phase against the wrong defender, and
this module plays it exactly as the engine does, with the engine's own kernels and tolerances:

- **entry**: the first time the legs come deeper than the graze tolerance into the intruder's
  sensing disc (`tdsim.engine.contacts.penetrates`, `tolerances.sensing_tol` of the intruder's
  breach time, as the engine's pair event); a shallower touch is no contact;
- **the response** (`tdsim.engine.rules.contact_response` with the game's defaults: a non-target,
  ``non_target_escape="resume"``, ``breach_run="rational"``, the tangency tolerance of the
  contact's instant): a breach run (the Apollonius disc meets the target) ends the intruder's
  play (it breaches and can no longer be captured); otherwise it resumes its radial run and stays
  *in contact* while the defender is inside its disc;
- **exit**: the first time the defender, inside, leaves the disc (by more than the graze tolerance
  at a leg's start, else the exit root, as `tdsim.engine.contacts.first_exit`); a later entry is a
  new contact, classified again.

The defender's flight never changes (the game's defender does not react to a non-target's
contact). What a flight leaves: the intruders it put on a breach run, and those it is still in
contact with at the flight's end (the next move starts inside their discs, where the game waits
for an exit before the next contact). All closed forms: the roots of the relative motion's
quadratic on each leg.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

from tdsim.engine.contacts import penetrates
from tdsim.engine.rules import contact_response
from tdsim.model import geometry as geo
from tdsim.model import tolerances
from tdsim.model.engagement import Leg
from tdsim.model.geometry import Point
from tdsim.model.params import GameParams

MAX_CONTACTS = 64
"""Entries per intruder and flight beyond which the flight is refused as degenerate (a flight that
skims a disc's edge back and forth; none of the search's flights comes near it)."""


class RadialRun(NamedTuple):
    """An intruder's radial run: spawned at ``spawn`` on the spawn circle along ``unit``, breaching at ``breach``."""

    spawn: float
    unit: Point
    breach: float


class FlightContacts(NamedTuple):
    """What a flight did to the other intruders: those put on a breach run, those still in contact at its end."""

    lost: frozenset[int]
    inside: frozenset[int]


def _position(p: GameParams, run: RadialRun, t: float) -> Point:
    r = p.spawn_radius - p.speed_ratio * (t - run.spawn)
    return (r * run.unit[0], r * run.unit[1])


def _relative(p: GameParams, leg: Leg, run: RadialRun, s: float) -> tuple[Point, Point]:
    """The defender's position and velocity relative to the intruder at time s on ``leg``."""
    d, a = leg.position(s), _position(p, run, s)
    v, nu = leg.velocity, p.speed_ratio
    return (d[0] - a[0], d[1] - a[1]), (v[0] + nu * run.unit[0], v[1] + nu * run.unit[1])


def first_entry(p: GameParams, legs: Sequence[Leg], run: RadialRun, start: float, end: float) -> float:
    """The first contact in [start, end] (the intruder in its run): inf when none."""
    a = p.sensing_radius
    tol = tolerances.sensing_tol(p, a, run.breach, 1.0)
    stop = min(end, run.breach)
    for leg in legs:
        lo, hi = max(leg.t0, start, run.spawn), min(leg.t1, stop)
        if hi < lo or leg.t1 < start:
            continue
        rel, rel_v = _relative(p, leg, run, lo)
        span = hi - lo
        t = geo.first_contact_time(rel, rel_v, a, span)
        if t is not None and penetrates(rel[0], rel[1], rel_v[0], rel_v[1], span, a, tol):
            return lo + t
    return math.inf


def first_exit(p: GameParams, legs: Sequence[Leg], run: RadialRun, start: float, end: float) -> float:
    """The first time in [start, end) at which the defender, inside the disc, leaves it: inf when none."""
    a = p.sensing_radius
    tol = tolerances.sensing_tol(p, a, run.breach, 1.0)
    stop = min(end, run.breach)
    for leg in legs:
        if leg.t1 <= start:
            continue
        s0 = max(leg.t0, start)
        if s0 >= stop:
            break
        rel, rel_v = _relative(p, leg, run, s0)
        if math.hypot(*rel) > a + tol:
            return s0
        s = s0 + geo.exit_time(rel, rel_v, a)
        if s < min(leg.t1, stop):
            return s
    return math.inf


def responds(p: GameParams, legs: Sequence[Leg], run: RadialRun, t: float) -> str:
    """The game's response of a non-target intruder that senses the defender at ``t``:
    'lost' (a breach or escape run) or 'resume'."""
    leg = next((g for g in legs if g.t0 <= t <= g.t1), legs[-1])
    resp = contact_response(
        p, _position(p, run, t), leg.position(t), False, "resume", "rational", tolerances.tangency_tol(p, t, 1.0)
    )
    return "resume" if resp.action == "resume" else "lost"


def play_flight(
    p: GameParams, legs: Sequence[Leg], runs: dict[int, RadialRun], inside: frozenset[int]
) -> FlightContacts | None:
    """Play the flight ``legs`` against the intruders ``runs`` (the other intruders still in play;
    ``inside``: those in contact with the defender at the flight's start). None: a degenerate flight
    (`MAX_CONTACTS`)."""
    if not legs:
        return FlightContacts(frozenset(), inside & frozenset(runs))
    t0, t1 = legs[0].t0, legs[-1].t1
    # an exact prune: the flight stays in the box of its legs' ends, the intruder on its segment
    xs = [v for leg in legs for v in (leg.x0, leg.x1)]
    ys = [v for leg in legs for v in (leg.y0, leg.y1)]
    box = (min(xs), max(xs), min(ys), max(ys))
    reach = p.sensing_radius * (1.0 + 1e-9) + 1e-12
    spawn_radius, nu = p.spawn_radius, p.speed_ratio
    lost: list[int] = []
    still: list[int] = []
    for j, run in runs.items():
        if run.spawn > t1 or run.breach <= t0:
            continue
        if j not in inside:
            r0 = spawn_radius - nu * (max(t0, run.spawn) - run.spawn)
            r1 = spawn_radius - nu * (min(t1, run.breach) - run.spawn)
            ax, bx = sorted((r0 * run.unit[0], r1 * run.unit[0]))
            ay, by = sorted((r0 * run.unit[1], r1 * run.unit[1]))
            gx = max(ax - box[1], box[0] - bx, 0.0)
            gy = max(ay - box[3], box[2] - by, 0.0)
            if gx * gx + gy * gy > reach * reach:
                continue  # never within rho_A: no contact, and not inside at the end
        s, within = t0, j in inside
        for _ in range(MAX_CONTACTS):
            if within:
                s = first_exit(p, legs, run, s, t1)
                if s == math.inf:
                    if run.breach > t1:
                        still.append(j)
                    break
                within = False
            else:
                s = first_entry(p, legs, run, s, t1)
                if s == math.inf:
                    break
                if responds(p, legs, run, s) == "lost":
                    lost.append(j)
                    break
                within = True
        else:
            return None
    return FlightContacts(frozenset(lost), frozenset(still))
