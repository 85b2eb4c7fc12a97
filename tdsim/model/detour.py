"""Sensing-safe detours around the intruder's sensing disc, and their polygon plans.

In the intruder's co-moving frame the sensing disc |q| <= rho_A stands still. A surface point
rho_A u(phi) that the defender at q0 cannot see directly (q0 . q1 < rho_A^2, i.e. outside the
visible arc |phi - psi0| <= omega, cos(omega) = rho_A / |q0|) is reached by a detour:

* the infimum: a tangent leg and a slide along the circle (on the sensing boundary, never
  flown; `pieces.InfimumPieces`);
* the executed plan: a circumscribed polygon of straight relative legs just outside the disc,
  vertices on a fixed grid of ``detour_sides`` directions, inradius rho_A (1 + ``detour_margin``),
  entered at the polygon's tangent vertex from q0 and left by a radial drop onto the circle
  (`pieces.PolygonPieces` is its time). Straight relative legs are straight ground legs at
  constant velocity, so every later sensing check stays a quadratic root.

This module holds the planner's configuration, the polygon (cached per game and
configuration), the layout of detour pieces over the invisible offsets, and the waypoints of
the executed plan. Angles here are in a branch's detour frame: the clockwise detour is the
counter-clockwise one of the defender reflected across the intruder's line.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache
from operator import itemgetter

import numpy as np

from tdsim.model import geometry as geo
from tdsim.model.geometry import Point
from tdsim.model.pieces import NO_PIECES, PolygonPieces
from tdsim.model.rootfind import PieceFn
from tdsim.model.surface import BranchConstants

TWO_PI = 2.0 * math.pi

HOPELESS_MARGIN = 1e-9
"""A detour side is skipped only if its fastest vertex time beats tau by this much: far above
rounding, so the search it saves could not have found a point either."""


@dataclass(frozen=True, slots=True)
class PlannerConfig:
    """How detours are executed.

    detour_sides: directions of the polygon grid around the sensing disc (even, >= 16).
    detour_margin: relative clearance of the polygon's edges outside the disc.
    """

    detour_sides: int = 256
    detour_margin: float = 1e-6

    def __post_init__(self) -> None:
        if self.detour_sides < 16 or self.detour_sides % 2:
            raise ValueError(f"detour_sides={self.detour_sides!r}: must be an even integer >= 16")
        if not 0.0 < self.detour_margin < 1e-2:
            raise ValueError(f"detour_margin={self.detour_margin!r}: must satisfy 0 < margin < 1e-2")


DEFAULT_PLANNER = PlannerConfig()


# --------------------------------------------------------------------------------------
# polygon grid around the disc (cached per (rho_A, nu, sides, margin))
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Polygon:
    """The circumscribed polygon: vertex k at angle k step, radius rho_v; edge k is V_k -> V_k+1."""

    n: int
    step: float
    a: float
    a_s: float
    rho_v: float
    vx: np.ndarray
    vy: np.ndarray
    prefix: np.ndarray  # prefix sums of ccw edge times over 3n edges
    edge_unit: np.ndarray  # time per unit length along edge k (V_k -> V_k+1)
    curv: float  # bound on |T''| of the edge-and-drop path on one edge (see PolygonPieces)
    curv_direct: float  # |W'|^2 / k^1.5: the 1/|d| part for the first (direct) edge
    prefix_l: list[float]  # prefix and edge_unit as Python floats, for the scalar paths
    edge_unit_l: list[float]
    vertices: list[Point]  # (vx, vy) as Python floats

    def vertex(self, k: int) -> Point:
        return self.vertices[k % self.n]


def polygon_for(c: BranchConstants, cfg: PlannerConfig) -> Polygon:
    """The polygon of one game's sensing disc under a planner configuration."""
    return polygon(c.rho_a, c.nu, cfg.detour_sides, cfg.detour_margin)


@lru_cache(maxsize=64)
def polygon(a: float, nu: float, n: int, margin: float) -> Polygon:
    """The polygon around the disc of radius a, with its edge times and curvature bounds."""
    step = TWO_PI / n
    a_s = a * (1.0 + margin)
    rho_v = a_s / math.cos(step / 2.0)
    ang = np.arange(n) * step
    vx, vy = rho_v * np.cos(ang), rho_v * np.sin(ang)
    ex = np.roll(vx, -1) - vx
    ey = np.roll(vy, -1) - vy
    edge = geo.relative_leg_time_array(ex, ey, nu)
    prefix = np.concatenate([[0.0], np.cumsum(np.tile(edge, 3))])
    edge_len = 2.0 * a_s * math.tan(step / 2.0)
    edge_unit = edge / edge_len
    # curvature bounds of the edge-and-drop path (x = u - m in [-step/2, step/2]):
    k = 1.0 - nu * nu
    sec, tan = 1.0 / math.cos(step / 2.0), math.tan(step / 2.0)
    g0 = (nu + 1.0) / k
    g1 = (nu + nu * nu / math.sqrt(k)) / k
    g2 = (nu + nu * nu / math.sqrt(k) + nu**4 / k**1.5) / k
    rho2 = a_s * (sec * tan * tan + sec**3)
    t2 = rho2 * g0 + 2.0 * a_s * sec * tan * g1 + (a_s * sec - a) * g2
    t1_edge = float(np.max(edge_unit)) * 2.0 * a_s * tan * sec * sec
    w1 = a_s * sec * sec
    w2 = a_s * (sec**3 * (1.0 + tan * tan) + sec + 2.0 * sec * tan)
    t1_direct = w2 / (1.0 - nu)
    curv = t2 + max(t1_edge, t1_direct)
    return Polygon(
        n,
        step,
        a,
        a_s,
        rho_v,
        vx,
        vy,
        prefix,
        edge_unit,
        curv,
        w1 * w1 / k**1.5,
        prefix.tolist(),
        edge_unit.tolist(),
        list(zip(vx.tolist(), vy.tolist(), strict=True)),
    )


def segment_clearance(p: Point, q: Point) -> float:
    """Minimum distance from the origin to the segment p-q."""
    dx, dy = q[0] - p[0], q[1] - p[1]
    d2 = dx * dx + dy * dy
    if d2 == 0.0:
        return math.hypot(*p)
    s = min(1.0, max(0.0, -(p[0] * dx + p[1] * dy) / d2))
    return math.hypot(p[0] + s * dx, p[1] + s * dy)


def first_vertex(poly: Polygon, q0: Point) -> int | None:
    """The polygon vertex the ccw detour flies to first (the polygon's tangent vertex from q0)."""
    rho0 = math.hypot(*q0)
    psi0 = math.atan2(q0[1], q0[0])
    omega_s = math.acos(min(1.0, poly.a_s / rho0))
    j = round((psi0 + omega_s) / poly.step)
    for jj in (j, j - 1, j - 2, j - 3):
        if segment_clearance(q0, poly.vertex(jj)) > poly.a:
            return jj
    return None


def intervals_visible(
    psi0: float, omega: float, lo: float, hi: float
) -> tuple[list[tuple[float, float]], list[tuple[float, float]]]:
    """Split [lo, hi] into the parts inside / outside the arc |psi - psi0| <= omega (mod 2 pi).

    Inside, the straight leg from q0 reaches the disc from outside (`geometry.straight_is_safe`);
    outside, only a detour is safe.
    """
    vis: list[tuple[float, float]] = []
    for s in (-TWO_PI, 0.0, TWO_PI):
        a0, a1 = max(lo, psi0 - omega + s), min(hi, psi0 + omega + s)
        if a0 <= a1:
            vis.append((a0, a1))
    vis.sort()
    rest: list[tuple[float, float]] = []
    cur = lo
    for a0, a1 in vis:
        if a0 > cur:
            rest.append((cur, a0))
        cur = max(cur, a1)
    if cur < hi:
        rest.append((cur, hi))
    return vis, rest


# --------------------------------------------------------------------------------------
# the polygon detour: its pieces over the invisible offsets, and its waypoints
# --------------------------------------------------------------------------------------


def polygon_pieces(
    c: BranchConstants,
    r_a: float,
    cfg: PlannerConfig,
    q: Point,
    sign: float,
    rest: list[tuple[float, float]],
    hi: float,
    tau_at: Callable[[float], float],
) -> tuple[list[float], list[float], PieceFn]:
    """Pieces (one polygon edge each, sorted) of the offsets ``rest`` reached by the detour on one side.

    q: the defender in the detour frame (q0, reflected for the clockwise side, ``sign`` -1).
    hi, tau_at: the end of the searched range and tau(phi); a side whose nearest vertex cannot
    be reached by tau(hi) (by `HOPELESS_MARGIN`) has no feasible piece and is skipped (tau(hi)
    is evaluated only for that test).
    """
    empty: tuple[list[float], list[float], PieceFn] = ([], [], NO_PIECES)
    nu = c.nu
    psi0 = math.atan2(q[1], q[0])
    poly = polygon_for(c, cfg)
    j = first_vertex(poly, q)
    if j is None:
        return empty
    vj = poly.vertex(j)
    base = geo.relative_leg_time(vj[0] - q[0], vj[1] - q[1], nu)
    step = poly.step
    psi_j = j * step
    b0 = j % poly.n
    prefix = poly.prefix_l
    p_b0 = prefix[b0]
    out: list[tuple[float, float, int, bool]] = []
    any_direct, min_k = False, math.inf  # over the pieces laid out, for the hopeless test
    for a0, a1 in rest:
        # target angle psi = sign*phi in the detour frame, unwrapped past the detour's start
        pa, pb = (sign * a0, sign * a1) if sign > 0 else (sign * a1, sign * a0)
        ua = psi0 + (pa - psi0) % TWO_PI
        ub = ua + (pb - pa)  # no wrap inside an invisible interval
        off = ua - pa  # u = psi + off
        segs: list[tuple[float, float, int, bool]] = []
        if ua < psi_j:  # first edge, flown straight from q0
            segs.append((ua, min(ub, psi_j), j - 1, True))
        if ub >= psi_j:
            for kk in range(max(j, math.floor(ua / step)), max(j, math.floor(ub / step)) + 1):
                u0, u1 = max(ua, kk * step), min(ub, (kk + 1) * step)
                if u1 >= u0:
                    segs.append((u0, u1, kk, False))
        for u0, u1, kk, direct in segs:
            any_direct = any_direct or direct
            min_k = min(min_k, kk)
            if sign > 0:
                out.append((u0 - off, u1 - off, kk, direct))
            else:
                out.append((-(u1 - off), -(u0 - off), kk, direct))
    if out and not any_direct:
        # every path first flies to a vertex at least min_k away, and tau(phi) <= tau(hi) (tau
        # grows with phi): when even that cannot be met, no piece can be (the far side, mostly)
        min_const = base + (prefix[b0 + max(int(min_k) - j, 0)] - p_b0)
        if min_const > tau_at(hi) + HOPELESS_MARGIN:
            return empty
    out.sort(key=itemgetter(0))  # stable: equal starts keep their order
    ks = [e[2] for e in out]
    dl = [e[3] for e in out]
    const = [0.0 if d else base + (prefix[b0 + max(kk - j, 0)] - p_b0) for kk, d in zip(ks, dl, strict=True)]
    return [e[0] for e in out], [e[1] for e in out], PolygonPieces(c, r_a, sign, poly, q, ks, const, dl)


def polygon_waypoints(c: BranchConstants, cfg: PlannerConfig, q: Point, sign: float, phi: float) -> list[Point]:
    """Relative waypoints q -> V_j ... V_k -> W(u) -> rho_A u(sign phi) of the detour plan, in the detour frame.

    The first edge (target before the tangent vertex) is flown straight from q to W(u);
    W(u) is left out when it coincides with the last vertex.
    """
    a = c.rho_a
    poly = polygon_for(c, cfg)
    j = first_vertex(poly, q)
    assert j is not None
    psi = sign * phi
    psi0 = math.atan2(q[1], q[0])
    u = psi0 + (psi - psi0) % TWO_PI
    q1 = (a * math.cos(psi), a * math.sin(psi))
    step = poly.step
    if u < j * step:
        k, pts = j - 1, [q]
    else:
        k = max(j, math.floor(u / step))
        n, vs = poly.n, poly.vertices
        pts = [q] + [vs[i % n] for i in range(j, k + 1)]
    rho = poly.a_s / math.cos(u - (k + 0.5) * step)
    w = (rho * math.cos(psi), rho * math.sin(psi))
    if math.hypot(w[0] - pts[-1][0], w[1] - pts[-1][1]) > 1e-15:
        pts.append(w)
    pts.append(q1)
    return pts
