"""The moving bodies of one game and their state: intruders and defenders.

An intruder moves on one constant-velocity segment at a time: its radial run from the spawn
circle, or, after a full-information contact, a run toward its capture, breach or escape point.
A defender flies a list of constant-velocity ground legs (`Leg`); ``segments`` holds them as
plain tuples (the contact kernels' input), with an endless hold at the last point.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from itertools import chain
from typing import Any

from tdsim.model.arrivals import Arrival
from tdsim.model.engagement import Engagement, Leg
from tdsim.model.geometry import Point
from tdsim.model.params import GameParams
from tdsim.model.tolerances import PairTolerances

# an intruder's phase; plain ints because the game loop compares them millions of times
RADIAL, RUN, CHASE, DONE = 0, 1, 2, 3
"""RADIAL: running inward (first or resumed run); RUN: full-information run to a breach or escape
point; CHASE: full-information run to its capture point, the defender chasing; DONE: ended."""

Segment = tuple[float, float, float, float, float, float]
"""(t0, t1, x0, y0, vx, vy) of a constant-velocity leg; t1 may be inf (a hold)."""

_LEG = tuple.__new__
"""Builds a `Leg` from its eight fields without the named tuple's Python ``__new__`` (same object)."""

END_KIND_MODE = {"breached": "breach_run", "escaped": "escape_run", "captured": "capture_run"}
"""The intruder_path mode of a full-information run, by the outcome it runs to."""


class Intruder:
    """One intruder: its arrival, its current segment and its record."""

    __slots__ = (
        "captured_by",
        "end_kind",
        "id",
        "in_contact",
        "last_t",
        "outcome",
        "p",
        "pair_next",
        "pair_p",
        "pair_tol",
        "path",
        "proc",
        "reacts_to",
        "same_instant",
        "state",
        "t0",
        "t_arrival",
        "t_breach",
        "t_end",
        "t_engaged",
        "t_sensed",
        "t_stop",
        "theta",
        "vx",
        "vy",
        "wake_at",
        "wake_timer",
        "x0",
        "x_end",
        "y0",
        "y_end",
    )

    def __init__(self, idx: int, arr: Arrival, p: GameParams):
        self.id = idx
        self.t_arrival = arr.t
        self.theta = arr.theta
        self.p = p
        self.state = RADIAL
        rs = p.spawn_radius
        c, s = math.cos(arr.theta), math.sin(arr.theta)
        self.t0, self.x0, self.y0 = arr.t, rs * c, rs * s
        self.vx, self.vy = -p.speed_ratio * c, -p.speed_ratio * s
        self.t_breach = arr.t + p.tsr_width / p.speed_ratio
        self.t_stop = self.t_breach
        self.end_kind = "breached"
        self.outcome = "active"
        self.t_end = math.nan
        self.x_end = math.nan
        self.y_end = math.nan
        self.t_sensed = math.nan
        self.t_engaged = math.nan
        self.captured_by = -1
        self.in_contact: set[int] = set()
        """Defenders inside this intruder's sensing disc that are not after it (it resumed its run)."""
        self.reacts_to = -1
        """The defender whose contact started the current full-information run (-1: radial run)."""
        self.pair_next: list[tuple[float, str, int] | None] = []
        """Per defender: the pair's next event, None when it must be recomputed."""
        self.pair_p: list[GameParams] = [p]
        """Per defender: the pair's game (`tdsim.model.defender_speed.pair_params`)."""
        self.pair_tol: list[PairTolerances] = []
        """Per defender: the pair's clock-dependent tolerances (set by the game)."""
        self.wake_at: tuple[float, str, int] = (math.nan, "", -1)
        """Its next event (time, kind, defender) as last computed."""
        self.wake_timer: Any = None
        """The SimPy timeout its lifecycle waits on; any other of its timers that fires is stale."""
        self.proc: Any = None
        """Its lifecycle (`tdsim.engine.game.Game`'s process from arrival to fate)."""
        self.same_instant = 0
        self.last_t = -1.0
        self.path: list[tuple[float, float, float, float, float, float, float, float, str, int]] | None = None
        """Flown segments (t0, t1, x0, y0, x1, y1, vx, vy, mode, defender), when recorded."""

    def pos(self, t: float) -> Point:
        dt = min(t, self.t_stop) - self.t0
        return (self.x0 + self.vx * dt, self.y0 + self.vy * dt)

    def segment_to(self, t: float) -> tuple[float, float, float, float, float, float, float, float, str, int]:
        """The current segment as flown up to ``t``: (t0, t1, x0, y0, x1, y1, vx, vy, mode, defender)."""
        x1, y1 = self.pos(t)
        mode = "radial" if self.reacts_to < 0 else END_KIND_MODE[self.end_kind]
        return (self.t0, t, self.x0, self.y0, x1, y1, self.vx, self.vy, mode, self.reacts_to)

    def close_segment(self, t: float) -> None:
        """Record the current segment as flown up to ``t`` (when the path is recorded)."""
        if self.path is not None:
            self.path.append(self.segment_to(t))

    def run_to(self, t: float, target: Point, speed: float, kind: str, defender: int, close: bool = True) -> None:
        """Leave the radial run at ``t``: run straight to ``target`` at ``speed``, ending as ``kind``.

        ``close=False``: the current segment starts at ``t`` (a hold) and is replaced, not recorded."""
        if close:
            self.close_segment(t)
        x, y = self.pos(t)
        d = math.hypot(target[0] - x, target[1] - y)
        dur = d / speed
        self.t0, self.x0, self.y0 = t, x, y
        self.vx, self.vy = ((target[0] - x) / dur, (target[1] - y) / dur) if dur > 0 else (0.0, 0.0)
        self.t_stop = t + dur
        self.end_kind = kind
        self.reacts_to = defender


class Defender:
    """One defender: its legs, what it is doing, and its flown path.

    ``mode``: 'idle' (radial run toward its stop radius, or holding), 'engage' (flying a plan
    toward a planned engagement), 'chase' (the full-information phase of its target), 'replan'
    (a plan failed: holding until the next epoch).
    """

    __slots__ = (
        "box",
        "deciding",
        "flown",
        "id",
        "leg_modes",
        "legs",
        "mode",
        "plan",
        "plan_t",
        "proc",
        "segs",
        "speed",
        "station",
        "target",
        "version",
    )

    def __init__(self, idx: int, start: Point = (0.0, 0.0), speed: float = 1.0) -> None:
        self.id = idx
        self.speed = speed
        self.station = start
        """Where the defender starts, and where ``idle='station'`` sends it back."""
        self.legs: list[Leg] = [Leg(0.0, 0.0, start[0], start[1], start[0], start[1])]
        self.segs, self.box = leg_geometry(self.legs)
        self.leg_modes: list[tuple[str, int]] = [("hold", -1)]
        self.mode = "idle"
        self.target = -1
        self.plan: Engagement | None = None
        self.plan_t = math.nan  # absolute time of the planned engagement
        self.version = 0
        """Bumped at every epoch: a wake-up carrying an older version is stale."""
        self.proc: Any = None
        self.deciding = False
        """True while an outside decider's answer is applied (the defender acts, as if running)."""
        self.flown: list[tuple[Leg, str, int]] = []

    def pos(self, t: float) -> Point:
        for t0, t1, x0, y0, x1, y1, _, _ in self.legs:
            if t <= t1:  # Leg.position, inlined: the game asks for positions at every epoch and contact
                dt = t1 - t0
                if dt <= 0.0:
                    return (x1, y1)
                s = min(1.0, max(0.0, (t - t0) / dt))
                return (x0 + s * (x1 - x0), y0 + s * (y1 - y0))
        last = self.legs[-1]
        return (last.x1, last.y1)

    def engaging(self, intruder: int) -> bool:
        """Is this defender flying a plan toward ``intruder``'s engagement?"""
        return self.target == intruder and self.mode == "engage"


def leg_geometry(legs: list[Leg]) -> tuple[list[Segment], tuple[float, float, float, float]]:
    """The legs as the contact kernels read them, in one pass: the segments (t0, t1, x0, y0, vx, vy)
    of each leg with positive duration, then an endless hold at the last point; and the bounding
    box (xmin, xmax, ymin, ymax) of every leg's end points, holds included."""
    out = []
    for t0, t1, x0, y0, x1, y1, vx, vy in legs:
        if t1 > t0:
            if vx != vx:  # NaN: derived from the end points (`Leg.velocity`)
                dt = t1 - t0
                vx, vy = (x1 - x0) / dt, (y1 - y0) / dt
            out.append((t0, t1, x0, y0, vx, vy))
    last = legs[-1]
    x1, y1 = last[4], last[5]
    out.append((last[1], math.inf, x1, y1, 0.0, 0.0))
    if len(legs) == 1:  # the usual case (an idle run, a hold, a chase): no lists to build
        x0, y0 = last[2], last[3]
        return out, (x1 if x1 < x0 else x0, x1 if x1 > x0 else x0, y1 if y1 < y0 else y0, y1 if y1 > y0 else y0)
    _, _, x0s, y0s, x1s, y1s, _, _ = zip(*legs, strict=True)
    xs, ys = x0s + x1s, y0s + y1s
    return out, (min(xs), max(xs), min(ys), max(ys))


def shifted_geometry(
    plan_legs: Sequence[Leg], now: float, last: Leg
) -> tuple[list[Leg], list[Segment], tuple[float, float, float, float]]:
    """A plan's legs (timed from the plan's start) shifted to the clock ``now``, then ``last`` as it is,
    with their `leg_geometry`, in one pass: ``(legs, *leg_geometry(legs))``. The box has the same values,
    found by comparisons as the legs go (a leg that starts where the one before it ended adds no point)."""
    legs: list[Leg] = []
    out: list[Segment] = []
    first = plan_legs[0] if plan_legs else last
    xlo = xhi = x_end = first[2]
    ylo = yhi = y_end = first[3]
    n_plan = len(plan_legs)
    for k, (t0, t1, x0, y0, x1, y1, vx, vy) in enumerate(chain(plan_legs, (last,))):
        if k < n_plan:
            t0, t1 = t0 + now, t1 + now
            legs.append(_LEG(Leg, (t0, t1, x0, y0, x1, y1, vx, vy)))
        else:
            legs.append(last)
        if t1 > t0:
            if vx != vx:  # NaN: derived from the end points (`Leg.velocity`)
                dt = t1 - t0
                vx, vy = (x1 - x0) / dt, (y1 - y0) / dt
            out.append((t0, t1, x0, y0, vx, vy))
        if x0 != x_end or y0 != y_end:  # a jump: this leg's start is a point of the box too
            if x0 < xlo:
                xlo = x0
            elif x0 > xhi:
                xhi = x0
            if y0 < ylo:
                ylo = y0
            elif y0 > yhi:
                yhi = y0
        if x1 < xlo:
            xlo = x1
        elif x1 > xhi:
            xhi = x1
        if y1 < ylo:
            ylo = y1
        elif y1 > yhi:
            yhi = y1
        x_end, y_end = x1, y1
    out.append((last[1], math.inf, last[4], last[5], 0.0, 0.0))
    return legs, out, (xlo, xhi, ylo, yhi)


def segments(legs: list[Leg]) -> list[Segment]:
    """The segments of `leg_geometry`."""
    return leg_geometry(legs)[0]


def bounding_box(legs: list[Leg]) -> tuple[float, float, float, float]:
    """The bounding box of `leg_geometry`."""
    return leg_geometry(legs)[1]


def plan_on_clock(plan: Engagement, now: float) -> tuple[list[Leg], list[Segment], tuple[float, float, float, float]]:
    """A plan solved at ``now`` on the clock: its legs to the engagement, then the chase leg, with their
    geometry (`shifted_geometry`)."""
    t_e = now + plan.tau
    cp = plan.capture_point
    chase = Leg(t_e, t_e + plan.capture_duration, plan.point[0], plan.point[1], cp[0], cp[1])
    return shifted_geometry(plan.legs, now, chase)
