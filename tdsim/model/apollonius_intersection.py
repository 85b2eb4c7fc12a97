"""The intersection of several Apollonius discs: closed forms (pure, no SimPy).

When an intruder at A senses several defenders D_k, each pair has its own Apollonius disc
(`geometry.apollonius_circle` with the pair's speed ratio nu_k): the points the intruder reaches
strictly before defender k, |X - A| < nu_k |X - D_k|. Squaring and completing the square gives
the centre (A - nu_k^2 D_k) / (1 - nu_k^2) and the radius nu_k |A - D_k| / (1 - nu_k^2). The points
it reaches before every one of them are the intersection K of the discs: a compact convex set
(it holds A itself whenever no defender stands on A).

Every extremum here is found among finitely many candidates, so each is a closed form:

* the farthest point of K from a point O: |X - O| is convex, so its maximum over K is at an
  extreme point of K. Along the open arc of one circle inside all the others the only local
  maximum is that circle's farthest point from O, so the maximiser is either some disc's farthest
  point (when it lies in every other disc; then it is the maximum, since K is inside that disc)
  or a point where two circles cross that lies in every disc (a vertex of K).
* the nearest point of K to a point x (the projection onto K): by the optimality conditions at
  most two constraints are active, so it is x's projection onto one disc (when that lies in every
  other disc; then it is the answer) or a vertex of K. K is empty exactly when no candidate lies
  in every disc (the projection of any point onto a non-empty K is among the candidates).

Membership is tested within ``tol`` (default `geometry.TANGENCY_TOL`), so a vertex computed on
two circles, or a point on a third circle through it, counts as inside.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import NamedTuple

from tdsim.model.geometry import TANGENCY_TOL, Point

Disc = tuple[float, float, float]
"""(centre x, centre y, radius) of a closed disc."""


def contains_all(discs: Sequence[Disc], x: Point, tol: float = TANGENCY_TOL) -> bool:
    """Is ``x`` in every disc (within ``tol`` of its circle counts as in)?"""
    return all(math.hypot(x[0] - cx, x[1] - cy) <= r + tol for cx, cy, r in discs)


def depth(discs: Sequence[Disc], x: Point) -> float:
    """min_k (r_k - |x - c_k|): how far inside every disc ``x`` lies (< 0: outside one)."""
    return min(r - math.hypot(x[0] - cx, x[1] - cy) for cx, cy, r in discs)


def circle_crossings(a: Disc, b: Disc, tol: float = TANGENCY_TOL) -> list[Point]:
    """The points where the circles of ``a`` and ``b`` cross (two, one when tangent within
    ``tol``, none when apart, nested, concentric or identical)."""
    (x1, y1, r1), (x2, y2, r2) = a, b
    dx, dy = x2 - x1, y2 - y1
    d = math.hypot(dx, dy)
    if d == 0.0 or d > r1 + r2 + tol or d < abs(r1 - r2) - tol:
        return []
    # at distance s along the line of centres from a's centre, half-chord h across it
    s = (r1 * r1 - r2 * r2 + d * d) / (2.0 * d)
    h = math.sqrt(max(r1 * r1 - s * s, 0.0))
    ux, uy = dx / d, dy / d
    mx, my = x1 + s * ux, y1 + s * uy
    if h == 0.0:
        return [(mx, my)]
    return [(mx - h * uy, my + h * ux), (mx + h * uy, my - h * ux)]


def _first_best(
    points: Sequence[Point], score: Callable[[Point], float], ok: Callable[[Point, float], bool]
) -> Point | None:
    """The point of highest ``score`` among those ``ok`` accepts (the first of equals; None: no point is)."""
    best: Point | None = None
    best_score = -math.inf
    for p in points:
        s = score(p)
        if s > best_score and ok(p, s):
            best, best_score = p, s
    return best


def vertices(discs: Sequence[Disc], tol: float = TANGENCY_TOL) -> list[Point]:
    """Every pairwise circle crossing (candidates for the vertices of the intersection)."""
    out: list[Point] = []
    for i in range(len(discs)):
        for j in range(i + 1, len(discs)):
            out.extend(circle_crossings(discs[i], discs[j], tol))
    return out


class Farthest(NamedTuple):
    """The intersection's point farthest from the origin and the discs whose circles pass there."""

    point: Point
    distance: float
    binding: tuple[int, ...]
    """Indices of the discs whose circle holds ``point`` (within tol), in the given order."""


def farthest_point(
    discs: Sequence[Disc], origin: Point = (0.0, 0.0), fallback: Point = (1.0, 0.0), tol: float = TANGENCY_TOL
) -> Farthest | None:
    """The point of the intersection of ``discs`` farthest from ``origin`` (None: it is empty).

    ``fallback``: the unit direction used for a disc centred on ``origin`` (every point of its
    circle is as far). Ties go to the first candidate: the discs' own farthest points in order,
    then the vertices.
    """
    ox, oy = origin
    cands: list[Point] = []
    for cx, cy, r in discs:
        dc = math.hypot(cx - ox, cy - oy)
        ux, uy = ((cx - ox) / dc, (cy - oy) / dc) if dc > 0.0 else fallback
        cands.append((cx + r * ux, cy + r * uy))
    cands.extend(vertices(discs, tol))
    best = _first_best(cands, lambda x: math.hypot(x[0] - ox, x[1] - oy), lambda x, _: contains_all(discs, x, tol))
    if best is None:
        return None
    best_d = math.hypot(best[0] - ox, best[1] - oy)
    binding = tuple(k for k, (cx, cy, r) in enumerate(discs) if math.hypot(best[0] - cx, best[1] - cy) >= r - tol)
    return Farthest(best, best_d, binding)


def project(disc: Disc, x: Point) -> Point:
    """The point of ``disc`` nearest to ``x`` (``x`` itself when inside)."""
    cx, cy, r = disc
    dx, dy = x[0] - cx, x[1] - cy
    dist = math.hypot(dx, dy)
    if dist <= r:
        return x
    return (cx + r * dx / dist, cy + r * dy / dist)


def nearest_point(discs: Sequence[Disc], x: Point, tol: float = TANGENCY_TOL) -> Point | None:
    """The point of the intersection of ``discs`` nearest to ``x`` (None: it is empty)."""
    cands = [project(disc, x) for disc in discs]
    cands.extend(vertices(discs, tol))
    return _first_best(cands, lambda p: -math.hypot(p[0] - x[0], p[1] - x[1]), lambda p, _: contains_all(discs, p, tol))


class IntersectionOutcome(NamedTuple):
    """What the intersection decides at a contact (the rule of `classify_intersection`)."""

    outcome: str
    """'breach', 'escape', 'capture', or 'empty' (no point lies in every disc)."""
    farthest: Farthest | None
    clearance: float
    """dist(target centre, K) - r_T: by how much K clears the target (< 0: meets it)."""
    reach: float
    """max over K of |X| minus the TSR radius r_T + rho_T (> 0: K leaves the TSR)."""


def classify_intersection(
    discs: Sequence[Disc],
    target_radius: float,
    tsr_radius: float,
    fallback: Point = (1.0, 0.0),
    tol: float = TANGENCY_TOL,
) -> IntersectionOutcome:
    """The intersection rule: breach if K meets the target (clearance < -tol), else escape if it
    leaves the TSR (reach > tol), else capture at its point farthest from the target centre.

    For one disc this is `geometry.classify_contact`'s rule (same tolerances). The target and the
    TSR are centred at the origin.
    """
    far = farthest_point(discs, (0.0, 0.0), fallback, tol)
    near = nearest_point(discs, (0.0, 0.0), tol)
    if far is None or near is None:
        return IntersectionOutcome("empty", None, math.nan, math.nan)
    clearance = math.hypot(*near) - target_radius
    reach = far.distance - tsr_radius
    if clearance < -tol:
        return IntersectionOutcome("breach", far, clearance, reach)
    if reach > tol:
        return IntersectionOutcome("escape", far, clearance, reach)
    return IntersectionOutcome("capture", far, clearance, reach)


def deepest_of(discs: Sequence[Disc], points: Sequence[Point], tol: float = TANGENCY_TOL) -> Point | None:
    """Of ``points``, the one deepest inside every disc (`depth`), among those in all (None: none is)."""
    return _first_best(points, lambda p: depth(discs, p), lambda _, dp: dp >= -tol)


def exit_crossing(start: Point, end: Point, radius: float) -> Point:
    """Where the segment from ``start`` (|start| <= radius) to ``end`` (|end| > radius) crosses the
    circle of ``radius`` about the origin: the root s in [0, 1] of |start + s (end - start)| = radius.

    |X(s)| is convex along the segment, so it crosses outward exactly once.
    """
    ax, ay = start
    vx, vy = end[0] - ax, end[1] - ay
    a = vx * vx + vy * vy
    b = ax * vx + ay * vy
    c = ax * ax + ay * ay - radius * radius  # <= 0
    if a == 0.0:
        return start
    disc = math.sqrt(max(b * b - a * c, 0.0))
    # the root >= 0 of a s^2 + 2 b s + c = 0, in the form without cancellation
    s = (-b + disc) / a if b <= 0.0 else (-c / (b + disc) if b + disc > 0.0 else 0.0)
    s = min(1.0, max(0.0, s))
    return (ax + s * vx, ay + s * vy)


def unit_toward(p: Point, fallback: Point) -> Point:
    """u(p) = p / |p| (``fallback`` at the origin)."""
    d = math.hypot(*p)
    return (p[0] / d, p[1] / d) if d > 0.0 else fallback


def scaled(u: Point, r: float) -> Point:
    return (r * u[0], r * u[1])


def _deepest_own_point(discs: Sequence[Disc], intruder: Point, radius: float) -> Point | None:
    """Of the discs' own points radius u(c_k) (the one-disc rule; the intruder's direction for a disc centred
    on the origin), the one deepest inside every disc (None: none is in all)."""
    fb = unit_toward(intruder, (1.0, 0.0))
    return deepest_of(discs, [scaled(unit_toward((cx, cy), fb), radius) for cx, cy, _ in discs])


def breach_point(discs: Sequence[Disc], intruder: Point, target_radius: float, rule: str) -> Point:
    """Where an intruder whose intersection meets the target runs (contract: a breach outcome).

    'rational': the point of K and the target nearest to the intruder (the projection onto the
    intersection of the discs and the target disc). 'apollonius_center': of the discs' own breach
    points r_T u(c_k) (the one-disc rule), the deepest inside K; when none lies in K, the
    rational point. Either is in K, so the straight run to it is safe (K is convex and holds A).
    """
    if rule == "apollonius_center" and (p := _deepest_own_point(discs, intruder, target_radius)) is not None:
        return p
    p = nearest_point([*discs, (0.0, 0.0, target_radius)], intruder)
    if p is None:
        raise ValueError("breach_point: the intersection does not meet the target (not a breach contact)")
    return p


def escape_point(discs: Sequence[Disc], intruder: Point, farthest: Point, tsr_radius: float) -> Point:
    """Where an intruder whose intersection leaves the TSR runs (contract: an escape outcome).

    Of the discs' own escape points (r_T + rho_T) u(c_k) (the one-disc rule), the deepest inside
    K; when none lies in K, the point where the straight run toward K's farthest point crosses the
    TSR boundary. Either is in K.
    """
    p = _deepest_own_point(discs, intruder, tsr_radius)
    return p if p is not None else exit_crossing(intruder, farthest, tsr_radius)
