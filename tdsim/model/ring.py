"""A ring of N stations: the worst cycle of a defender and when a team surely captures everybody (pure).

The single defender (the paper's game, docs/papers/errata.md, "Every intruder is captured for T >= 13"): the worst
engagement is an intruder spawning diametrically opposite a defender at the guaranteed radius
``r_g = rho_T/nu - r_T``. It is reached at the frontal surface point with zero slack at
``T_1 = rho_T/nu - rho_A/(1+nu)``, the chase lasts ``rho_A/(1-nu)``, so capture comes at
``T_1 + rho_A/(1-nu)`` (10.095 on the paper's parameters, `bounds.first_capture_time`), on the
capture circle ``r_c = r_T + 2 gamma rho_A``; the idle run back to ``r_g`` takes ``r_c - r_g``
(4.762). From any point within ``r_g`` every spawn is capturable within ``T_1 + rho_A/(1-nu)``, so
``T >= single_defender_cycle = 14.857`` means every arrival finds the defender ready.

A ring of N (`tdsim.engine` ``team: {start: ring, idle: station}``): stations on ``r_g`` at angles
``2 pi k/N``. Two arguments, both *sufficient* conditions for capturing every intruder, both
ignoring non-target contacts (an intruder engaged by one defender that senses another; the engine's
team flight rules, `tdsim.engine.idle_paths`, keep flights out of those contacts where a safe flight
exists, and a flight aimed at a point of the circle r_g that it sees never delays the return past A):

* **Arc** (`arc_worst_cycle`). If every arrival finds all defenders at their stations and is taken
  by the nearest one (what ``assignment: optimal`` does: the nearest station's defender has the
  smallest capture time, checked on a grid in the tests), that defender's angular distance is at
  most ``pi/N`` and it is back at its station after
  ``cycle(offset) = capture time + |capture point - station|``. So
  ``T >= max_{offset <= pi/N} cycle(offset)`` keeps the ring at its stations. The worst distance
  shrinks with N, but the cycle hardly does: the chase and the return leg to the station dominate.
* **Pooled** (`pooled_period`). A defender inside the disc ``|x| <= r_g`` captures every spawn
  within ``T_1 + rho_A/(1-nu)`` on the capture circle; flying straight back to its station it is
  inside that disc again after at most the tangent length ``sqrt(r_c^2 - r_g^2)`` (power of a
  point: a segment from a point at radius r to a point of the circle enters the disc within
  ``sqrt(r^2 - r_g^2)``). So a defender is unavailable for at most
  ``A = T_1 + rho_A/(1-nu) + sqrt(r_c^2 - r_g^2)`` after it engages. If ``T >= A/N``, at most
  ``N - 1`` earlier arrivals fall in any window of length A, so each arrival finds a defender
  inside the disc and is engaged at once (by any rule that engages a capturable unclaimed intruder
  when a defender is free: ``independent`` and ``optimal``). `station_availability` is the same
  time when the engagement starts at a station (sharp for that start; not a bound for others).

Times are in the units of the paper's game (defender speed 1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from tdsim.model.bounds import capture_duration_max, first_capture_time, first_engagement_time
from tdsim.model.engagement import earliest_engagement
from tdsim.model.geometry import Point, first_contact_time
from tdsim.model.params import GameParams

RING_INSET = 1e-12
"""Ring stations sit this fraction inside the guaranteed radius (`ring_stations`, the engine's ``start: ring``).
The spawn exactly opposite a station on r_g is a zero-slack engagement; the float r_g (rho_T/nu - r_T,
rounded) can lie above the true one, where the solver's margin is -9e-16 and that spawn is lost by a
rounding (worst-case arrivals find it); 1e-12 inside, it is captured."""


def ring_stations(params: GameParams, size: int) -> tuple[Point, ...]:
    """The N stations on the guaranteed radius (`RING_INSET` inside), the first at angle 0 (``start: ring``)."""
    _check_size(size, 1, "must be an integer >= 1")
    r = max(0.0, params.guaranteed_radius) * (1.0 - RING_INSET)
    return tuple((r * math.cos(2.0 * math.pi * k / size), r * math.sin(2.0 * math.pi * k / size)) for k in range(size))


def _check_size(size: int, least: int, rule: str) -> None:
    if isinstance(size, bool) or not isinstance(size, int) or size < least:
        raise ValueError(f"size={size!r}: {rule}")


def single_defender_cycle(params: GameParams) -> float:
    """``T_1 + rho_A/(1-nu) + r_c - r_g``: worst capture from the guaranteed radius plus the idle run back."""
    return first_capture_time(params) + params.capture_radius - params.guaranteed_radius


def availability_bound(params: GameParams) -> float:
    """``A = T_1 + rho_A/(1-nu) + sqrt(r_c^2 - r_g^2)``: longest time a ring defender is away from the disc r_g."""
    r_c, r_g = params.capture_radius, params.guaranteed_radius
    return first_engagement_time(params) + capture_duration_max(params) + math.sqrt(r_c * r_c - r_g * r_g)


def disc_entry_distance(start: Point, end: Point, radius: float) -> float:
    """Distance along the segment start -> end until it first meets the closed disc ``|x| <= radius``.

    0 if ``start`` is inside; the segment's length if it meets the disc only at ``end``; inf if never.
    The entry is `geometry.first_contact_time` of the unit-speed motion along the segment.
    """
    dx, dy = end[0] - start[0], end[1] - start[1]
    length = math.hypot(dx, dy)
    if start[0] * start[0] + start[1] * start[1] <= radius * radius:
        return 0.0
    t = None if length == 0.0 else first_contact_time(start, (dx / length, dy / length), radius, length)
    if t is not None:
        return t
    return length if math.hypot(*end) <= radius * (1 + 1e-12) else math.inf


@dataclass(frozen=True, slots=True)
class StationCycle:
    """One engagement from a ring station of an intruder spawning ``offset`` radians away from it.

    capture_time: decision to capture (the sensing-safe earliest engagement, `earliest_engagement`);
    capture_point; return_time: the straight flight back to the station; cycle: capture_time +
    return_time (back at the station); availability: capture_time + the flight until the defender is
    inside the disc r_g again (`disc_entry_distance`).
    """

    offset: float
    capture_time: float
    capture_point: Point
    return_time: float
    cycle: float
    availability: float


def station_cycle(params: GameParams, offset: float) -> StationCycle | None:
    """The engagement of a spawn at angle ``offset`` from the station (r_g, 0); None if not capturable."""
    r_g = params.guaranteed_radius
    station = (r_g, 0.0)
    r_s = params.spawn_radius
    eng = earliest_engagement(params, station, (r_s * math.cos(offset), r_s * math.sin(offset)))
    if eng is None:
        return None
    cp = eng.capture_point
    back = math.hypot(cp[0] - station[0], cp[1] - station[1])
    entry = disc_entry_distance(cp, station, r_g)
    ct = eng.capture_time
    return StationCycle(float(offset), ct, cp, back, ct + back, ct + entry)


def _worst(params: GameParams, hi: float, key: str, samples: int) -> StationCycle:
    """The largest ``key`` of `station_cycle` over offsets in [0, hi]: a grid, then golden-section refinement."""
    offsets = np.linspace(0.0, hi, samples)
    found = [c for x in offsets if (c := station_cycle(params, float(x))) is not None]
    if not found:
        raise ValueError(f"no spawn within {hi!r} rad of a station is capturable: check the parameters")
    vals = [getattr(c, key) for c in found]
    i = int(np.argmax(vals))
    best = found[i]
    step = hi / (samples - 1)
    a, b = max(0.0, best.offset - step), min(hi, best.offset + step)
    g = (math.sqrt(5.0) - 1.0) / 2.0
    for _ in range(30):  # the bracket shrinks to 0.618^30 ~ 5e-7 of a grid step
        x1, x2 = b - g * (b - a), a + g * (b - a)
        c1, c2 = station_cycle(params, x1), station_cycle(params, x2)
        v1 = -math.inf if c1 is None else getattr(c1, key)
        v2 = -math.inf if c2 is None else getattr(c2, key)
        for c, v in ((c1, v1), (c2, v2)):
            if c is not None and v > getattr(best, key):
                best = c
        if v1 >= v2:
            b = x2
        else:
            a = x1
    return best


@lru_cache(maxsize=256)  # pure and a few hundred solves: reports and figures ask again for the same game
def arc_worst_cycle(params: GameParams, size: int, samples: int = 31) -> StationCycle:
    """The arc argument: the longest station-to-station cycle over offsets in [0, pi/size] (size >= 2)."""
    _check_size(size, 2, "the arc argument is for rings of 2 or more stations")
    return _worst(params, math.pi / size, "cycle", samples)


@lru_cache(maxsize=64)
def station_availability(params: GameParams, samples: int = 61) -> StationCycle:
    """The longest `StationCycle.availability` over offsets in [0, pi) (just short of the exact tie at pi)."""
    return _worst(params, math.pi * (1.0 - 1e-9), "availability", samples)


def pooled_period(params: GameParams, size: int, availability: float | None = None) -> float:
    """``A / N``: from this period on, a ring of N surely engages every arrival at once (the pooled argument).

    ``availability`` defaults to the bound A (`availability_bound`); pass `station_availability` to
    get the value for engagements that start at a station, or `single_defender_cycle` for the radial
    idle run (``idle: guaranteed``), whose return to the disc is ``r_c - r_g``.
    """
    _check_size(size, 1, "must be an integer >= 1")
    a = availability_bound(params) if availability is None else float(availability)
    return a / size


def smallest_sufficient_team(params: GameParams, period: float, availability: float | None = None) -> int:
    """The smallest team the ring argument guarantees at ``period``.

    One defender (the paper's game, its radial idle run) when ``period >= single_defender_cycle``;
    otherwise the smallest ring of two or more with ``period >= A/N`` (`pooled_period`), ``ceil(A/period)``.
    """
    if not (math.isfinite(period) and period > 0.0):
        raise ValueError(f"period={period!r}: must be a finite number > 0")
    if period >= single_defender_cycle(params):
        return 1
    a = availability_bound(params) if availability is None else float(availability)
    return max(2, math.ceil(a / period - 1e-12))
