"""Exact engagement solver: when and where the defender starts a full-information phase.

Given the defender's position and an intruder in its radial run, find the
earliest delay tau at which the defender can stand on the intruder's
engagement surface (Eq. 4), so that the Apollonius circle is tangent to the
target and the capture happens on the capture circle.

The paper's Eq. (8) asks only that the surface point be within straight-line
reach, ``|x_A(tau) + rho_A u(theta_e) - x_D| <= tau``. It ignores that the
straight path may cross the intruder's sensing disc first, which starts the
full-information phase early, from a different configuration. This module
solves the sensing-safe problem in the intruder's co-moving frame, where the
disc stands still and the defender's relative velocity ranges over the unit
disc centred at nu u(theta_A):

* a straight relative leg q0 -> q1 has the closed-form minimum time of
  `geometry.relative_leg_time` and is safe iff it reaches the disc from outside
  (q0 . q1 >= rho_A^2);
* otherwise the fastest way is a tangent leg and a slide along the circle, an
  *infimum* (the arc is on the sensing boundary). The executed plan replaces the
  arc by a circumscribed polygon of straight relative legs just outside the
  disc (vertices on a fixed grid of ``detour_sides`` directions, inradius
  rho_A (1 + ``detour_margin``)). Straight relative legs are straight ground legs
  at constant velocity, so every later sensing check stays a quadratic root.

A surface point p(tau) is feasible iff the minimum safe time to reach it is
<= tau (the defender may always arrive later by flying the same legs slower).
The earliest feasible point is found by `rootfind.first_nonnegative`
(Lipschitz-certified, Brent-polished), never by a grid. Where the
unconstrained Eq. (8) optimum is already safe it is returned exactly.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np
from scipy.special import ellipeinc

from tdsim.model import geometry as geo
from tdsim.model.geometry import Point
from tdsim.model.params import GameParams
from tdsim.model.rootfind import PieceFn, first_nonnegative, polish_first

try:  # numpy's own eigenvalue kernel, without np.linalg.eigvals's 30 us of argument checks
    from numpy.linalg import _umath_linalg

    def _eigvals(m: np.ndarray) -> list[complex]:
        """Eigenvalues of a finite real square matrix (NaN where LAPACK did not converge)."""
        with np.errstate(invalid="ignore"):
            return _umath_linalg.eigvals(m, signature="d->D").tolist()

    _eigvals(np.eye(2))
except Exception:  # pragma: no cover - a numpy without that private module

    def _eigvals(m: np.ndarray) -> list[complex]:
        try:
            return [complex(z) for z in np.linalg.eigvals(m).tolist()]
        except np.linalg.LinAlgError:
            return [complex(math.nan, 0.0)] * m.shape[0]


TWO_PI = 2.0 * math.pi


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


@dataclass(frozen=True, slots=True)
class Leg:
    """Constant-velocity ground leg from (x0, y0) at time t0 to (x1, y1) at t1.

    ``vx, vy`` is the velocity actually flown when the planner knows it exactly (from the
    leg's small relative displacement); otherwise (NaN) it is derived from the end points.
    For legs far shorter than their coordinates the derived value carries a relative
    rounding error of ulp(|x|) / length; the stored one does not.
    """

    t0: float
    t1: float
    x0: float
    y0: float
    x1: float
    y1: float
    vx: float = math.nan
    vy: float = math.nan

    @property
    def velocity(self) -> Point:
        if self.vx == self.vx:  # not NaN
            return (self.vx, self.vy)
        dt = self.t1 - self.t0
        if dt <= 0.0:
            return (0.0, 0.0)
        return ((self.x1 - self.x0) / dt, (self.y1 - self.y0) / dt)

    def position(self, t: float) -> Point:
        """Position at time t (clamped to the leg)."""
        dt = self.t1 - self.t0
        if dt <= 0.0:
            return (self.x1, self.y1)
        s = min(1.0, max(0.0, (t - self.t0) / dt))
        return (self.x0 + s * (self.x1 - self.x0), self.y0 + s * (self.y1 - self.y0))

    def shifted(self, dt: float) -> Leg:
        return Leg(self.t0 + dt, self.t1 + dt, self.x0, self.y0, self.x1, self.y1, self.vx, self.vy)


@dataclass(frozen=True, slots=True)
class Engagement:
    """A planned engagement; times are relative to the moment of planning.

    tau: delay until the full-information phase starts (the plan's end).
    point: defender's engagement position; intruder_point: the intruder's then.
    capture_point, capture_duration: outcome of that configuration (Eq. 10).
    legs: the defender's motion plan, constant-velocity ground legs from 0 to tau.
    phi: signed engagement offset; method: 'straight', 'detour-ccw', 'detour-cw',
    'contact' (already in contact) or 'wait' (go, then hold still).
    rule: 'earliest', 'eq8', 'first-intruder' or 'min-total'.
    sensing_safe: the plan keeps the defender outside the intruder's sensing disc
    until tau (always True for 'earliest'; checked for the others).
    tau_infimum: the tangent-and-arc infimum of the same problem (nan if not asked).
    outcome: the contact outcome the configuration gives ('capture' on the surface).
    """

    tau: float
    point: Point
    intruder_point: Point
    capture_point: Point
    capture_duration: float
    legs: tuple[Leg, ...]
    phi: float
    method: str
    rule: str
    sensing_safe: bool
    tau_infimum: float
    outcome: str

    @property
    def capture_time(self) -> float:
        """tau + capture duration: when the capture happens, relative to planning."""
        return self.tau + self.capture_duration


# --------------------------------------------------------------------------------------
# the frame of one problem
# --------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class _Frame:
    r_a: float
    cos_t: float
    sin_t: float
    q0: Point  # defender relative to intruder, intruder-aligned axes
    x_a: Point
    x_d: Point

    def to_ground_offset(self, q: Point) -> Point:
        return (self.cos_t * q[0] - self.sin_t * q[1], self.sin_t * q[0] + self.cos_t * q[1])


def _frame(defender_xy: Point, intruder_xy: Point) -> _Frame:
    r_a = math.hypot(*intruder_xy)
    if r_a == 0.0:
        raise ValueError("intruder at the target centre has no radial direction")
    c, s = intruder_xy[0] / r_a, intruder_xy[1] / r_a
    dx, dy = defender_xy[0] - intruder_xy[0], defender_xy[1] - intruder_xy[1]
    q0 = (c * dx + s * dy, -s * dx + c * dy)
    return _Frame(
        r_a, c, s, q0, (float(intruder_xy[0]), float(intruder_xy[1])), (float(defender_xy[0]), float(defender_xy[1]))
    )


# --------------------------------------------------------------------------------------
# polygon grid around the disc (cached per (rho_A, nu, sides, margin))
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class _Polygon:
    n: int
    step: float
    a: float
    a_s: float
    rho_v: float
    vx: np.ndarray
    vy: np.ndarray
    prefix: np.ndarray  # prefix sums of ccw edge times over 3n edges
    edge_unit: np.ndarray  # time per unit length along edge k (V_k -> V_k+1)
    curv: float  # bound on |T''| of the edge-and-drop path on one edge (see _PolyFn)
    curv_direct: float  # |W'|^2 / k^1.5: the 1/|d| part for the first (direct) edge
    prefix_l: list[float]  # prefix and edge_unit as Python floats, for the scalar paths
    edge_unit_l: list[float]
    vertices: list[Point]  # (vx, vy) as Python floats

    def vertex(self, k: int) -> Point:
        return self.vertices[k % self.n]


@lru_cache(maxsize=64)
def _polygon(a: float, nu: float, n: int, margin: float) -> _Polygon:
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
    return _Polygon(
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


def _segment_clearance(p: Point, q: Point) -> float:
    """Minimum distance from the origin to the segment p-q."""
    dx, dy = q[0] - p[0], q[1] - p[1]
    d2 = dx * dx + dy * dy
    if d2 == 0.0:
        return math.hypot(*p)
    s = min(1.0, max(0.0, -(p[0] * dx + p[1] * dy) / d2))
    return math.hypot(p[0] + s * dx, p[1] + s * dy)


def _first_vertex(poly: _Polygon, q0: Point) -> int | None:
    """The polygon vertex the ccw detour flies to first (the polygon's tangent vertex from q0)."""
    rho0 = math.hypot(*q0)
    psi0 = math.atan2(q0[1], q0[0])
    omega_s = math.acos(min(1.0, poly.a_s / rho0))
    j = round((psi0 + omega_s) / poly.step)
    for jj in (j, j - 1, j - 2, j - 3):
        if _segment_clearance(q0, poly.vertex(jj)) > poly.a:
            return jj
    return None


# --------------------------------------------------------------------------------------
# one branch of the surface: feasibility functions and their pieces
# --------------------------------------------------------------------------------------


@lru_cache(maxsize=256)
def _lipschitz(params: GameParams) -> float:
    """Lipschitz bound in phi of tau(phi) - T(phi) for every reach time T used here."""
    a, be, ga, nu = params.sensing_radius, params.beta, params.gamma, params.speed_ratio
    k = params.target_radius + ga * a
    qmin = math.sqrt(k * k - (be * a) ** 2)
    return (be * a / nu) * (1.0 + be * a / qmin) + a / (1.0 - nu)


@lru_cache(maxsize=256)
def _tau_curvature(params: GameParams) -> float:
    """|tau''(phi)| = |d^2 r'/d phi^2| / nu over [0, pi], estimated with a 25% margin.

    Not a proof: the closed-form d r'/d phi is differenced on 8001 points and the maximum
    enlarged by 25%. The function is smooth and slowly varying on that scale (its third
    derivative is bounded by the same constants), so the margin dwarfs the sampling error;
    a closed-form bound would make the second-order certificate of the solver fully rigorous.
    """
    phi = np.linspace(0.0, math.pi, 8001)
    d1 = geo.surface_radius_dphi(params, phi)
    d2 = np.gradient(d1, phi)
    return 1.25 * float(np.max(np.abs(d2))) / params.speed_ratio


def _leg_time_grad(dx: np.ndarray, dy: np.ndarray, nu: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """relative_leg_time and its gradient in (dx, dy): T = (s - nu dx)/k, s = sqrt(nu^2 dx^2 + k|d|^2).

    dT/ddx = (dx/s - nu)/k, dT/ddy = dy/s (since nu^2 + k = 1).
    """
    k = 1.0 - nu * nu
    ndx = nu * dx
    s = np.sqrt(ndx * ndx + k * (dx * dx + dy * dy))
    with np.errstate(divide="ignore", invalid="ignore"):
        gx = (dx / s - nu) / k
        gy = dy / s
    return (s - ndx) / k, gx, gy


def _intervals_visible(
    psi0: float, omega: float, lo: float, hi: float
) -> tuple[list[tuple[float, float]], list[tuple[float, float]]]:
    """Split [lo, hi] into the parts inside / outside the arc |psi - psi0| <= omega (mod 2 pi)."""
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


class _LegFn:
    """tau(phi) - (const + leg time from a fixed point p to a u(sign*phi)), per piece.

    Covers the straight reach (one piece, p = q0) and the polygon detours (p = the last
    vertex of each piece). ``vec`` serves the vectorised first pass, ``scalar`` the
    refinement and polishing, where numpy's per-call overhead would dominate.
    """

    __slots__ = ("_arr", "b", "cl", "pxl", "pyl", "sign")

    def __init__(self, b: _Branch, sign: float, px: list[float], py: list[float], const: list[float]):
        self.b, self.sign = b, sign
        self.pxl, self.pyl, self.cl = px, py, const
        self._arr: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None

    def vec(self, x: np.ndarray, pid: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        if self._arr is None:
            self._arr = (np.array(self.pxl), np.array(self.pyl), np.array(self.cl))
        px, py, const = self._arr
        b, a, sg = self.b, self.b.a, self.sign
        psi = sg * x
        c, s_ = np.cos(psi), np.sin(psi)
        dx, dy = a * c - px[pid], a * s_ - py[pid]
        t, gx, gy = _leg_time_grad(dx, dy, b.nu)
        cx, sx = np.cos(x), np.sin(x)
        q = np.sqrt(b.k2 - (b.ba * sx) ** 2)
        rp = b.ba * cx + q
        drp = -b.ba * sx * (1.0 + b.ba * cx / q)
        der = -drp / b.nu - sg * (gx * (-a * s_) + gy * (a * c))
        return (b.r_a - rp) / b.nu - (const[pid] + t), der, np.hypot(dx, dy)

    def scalar(self, x: float, i: int) -> tuple[float, float, float]:
        b, a, sg, nu = self.b, self.b.a, self.sign, self.b.nu
        psi = sg * x
        c, s_ = math.cos(psi), math.sin(psi)
        dx, dy = a * c - self.pxl[i], a * s_ - self.pyl[i]
        ndx = nu * dx
        d2 = dx * dx + dy * dy
        kk = b.kk
        sq = math.sqrt(ndx * ndx + kk * d2)
        t = (sq - ndx) / kk
        if sq > 0.0:
            gx, gy = (dx / sq - nu) / kk, dy / sq
        else:
            gx = gy = 0.0
        cx, sx = math.cos(x), math.sin(x)
        q = math.sqrt(b.k2 - (b.ba * sx) ** 2)
        rp = b.ba * cx + q
        drp = -b.ba * sx * (1.0 + b.ba * cx / q)
        der = -drp / nu - sg * (gx * (-a * s_) + gy * (a * c))
        return (b.r_a - rp) / nu - (self.cl[i] + t), der, math.sqrt(d2)


class _PolyFn:
    """tau(phi) - polygon detour time, per piece (one polygon edge each).

    For a target at angle u (detour frame) on edge k (between vertices k and k+1) the path
    is q0 -> V_j -> ... -> V_k -> W(u) -> q1, where W(u) is the point of edge k radially
    above q1 and the last leg drops radially onto the sensing circle (it approaches from
    outside). On the first edge (k = j - 1) the path is q0 -> W(u) -> q1. The time is
    continuous from edge to edge and exceeds the tangent-and-arc infimum by O(step^2 + margin).
    """

    __slots__ = ("_arr", "a_s", "b", "cl", "dl", "ml", "q0", "sign", "tan_h", "tel")

    def __init__(
        self, b: _Branch, sign: float, poly: _Polygon, q0: Point, k: list[int], const: list[float], direct: list[bool]
    ):
        self.b, self.sign, self.q0 = b, sign, q0
        self.a_s = poly.a_s
        self.tan_h = math.tan(poly.step / 2.0)
        step, n, eu = poly.step, poly.n, poly.edge_unit_l
        self.ml = [(kk + 0.5) * step for kk in k]
        self.tel = [eu[kk % n] for kk in k]
        self.cl, self.dl = const, direct
        self._arr: tuple[np.ndarray, ...] | None = None

    def vec(self, x: np.ndarray, pid: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        if self._arr is None:
            self._arr = (np.array(self.ml), np.array(self.tel), np.array(self.cl), np.array(self.dl, dtype=bool))
        m_a, te_a, const_a, direct_a = self._arr
        b, a, sg, nu, kk, a_s = self.b, self.b.a, self.sign, self.b.nu, self.b.kk, self.a_s
        u = sg * x
        xm = u - m_a[pid]
        cm = np.cos(xm)
        tm = np.tan(xm)
        rho = a_s / cm
        drho = rho * tm
        cu, su = np.cos(u), np.sin(u)
        h = np.sqrt(nu * nu * cu * cu + kk)
        g = (nu * cu + h) / kk
        dg = (-nu * su - nu * nu * su * cu / h) / kk
        t2 = (rho - a) * g
        dt2 = drho * g + (rho - a) * dg
        # along the edge from V_k
        t1 = te_a[pid] * a_s * (tm + self.tan_h)
        dt1 = te_a[pid] * a_s / (cm * cm)
        aux = np.full(x.shape, np.inf)
        dr = direct_a[pid]
        if dr.any():
            wx, wy = rho * cu, rho * su
            dx, dy = wx - self.q0[0], wy - self.q0[1]
            tq, gx, gy = _leg_time_grad(dx, dy, nu)
            dwx, dwy = drho * cu - rho * su, drho * su + rho * cu
            t1 = np.where(dr, tq, t1)
            dt1 = np.where(dr, gx * dwx + gy * dwy, dt1)
            aux = np.where(dr, np.hypot(dx, dy), aux)
        val = b.tau(x) - (const_a[pid] + t1 + t2)
        der = b.dtau(x) - sg * (dt1 + dt2)
        return val, der, aux

    def scalar(self, x: float, i: int) -> tuple[float, float, float]:
        b, a, sg, nu, kk, a_s = self.b, self.b.a, self.sign, self.b.nu, self.b.kk, self.a_s
        u = sg * x
        xm = u - self.ml[i]
        cm = math.cos(xm)
        tm = math.tan(xm)
        rho = a_s / cm
        drho = rho * tm
        cu, su = math.cos(u), math.sin(u)
        h = math.sqrt(nu * nu * cu * cu + kk)
        g = (nu * cu + h) / kk
        dg = (-nu * su - nu * nu * su * cu / h) / kk
        t2 = (rho - a) * g
        dt2 = drho * g + (rho - a) * dg
        aux = math.inf
        if self.dl[i]:
            wx, wy = rho * cu, rho * su
            dx, dy = wx - self.q0[0], wy - self.q0[1]
            ndx = nu * dx
            d2 = dx * dx + dy * dy
            sq = math.sqrt(ndx * ndx + kk * d2)
            t1 = (sq - ndx) / kk
            gx, gy = ((dx / sq - nu) / kk, dy / sq) if sq > 0 else (0.0, 0.0)
            dt1 = gx * (drho * cu - rho * su) + gy * (drho * su + rho * cu)
            aux = math.sqrt(d2)
        else:
            t1 = self.tel[i] * a_s * (tm + self.tan_h)
            dt1 = self.tel[i] * a_s / (cm * cm)
        cx, sx = math.cos(x), math.sin(x)
        q = math.sqrt(b.k2 - (b.ba * sx) ** 2)
        rp = b.ba * cx + q
        drp = -b.ba * sx * (1.0 + b.ba * cx / q)
        return (b.r_a - rp) / nu - (self.cl[i] + t1 + t2), -drp / nu - sg * (dt1 + dt2), aux


class _InfFn:
    """tau(phi) - (tangent leg + elliptic arc time): the infimum detour, one side."""

    __slots__ = ("b", "base", "c_t", "e_t", "psi0", "sign")

    def __init__(self, b: _Branch, sign: float, psi0: float, pt: float, base: float):
        self.b, self.sign, self.psi0, self.base = b, sign, psi0, base
        m = b.nu * b.nu
        self.e_t = float(ellipeinc(pt + math.pi / 2, m))
        self.c_t = math.cos(pt)

    def vec(self, x: np.ndarray, _pid: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        b, a, nu, sg = self.b, self.b.a, self.b.nu, self.sign
        m, kk = nu * nu, b.kk
        u = self.psi0 + np.mod(sg * x - self.psi0, TWO_PI)
        cu = np.cos(u)
        arc = a / kk * (ellipeinc(u + math.pi / 2, m) - self.e_t + nu * (self.c_t - cu))
        inv_s = (np.sqrt(1.0 - m * cu * cu) + nu * np.sin(u)) / kk
        der = b.dtau(x) - sg * a * inv_s
        return b.tau(x) - (self.base + arc), der, np.full(x.shape, np.inf)

    def scalar(self, x: float, i: int) -> tuple[float, float, float]:
        v, d, u = self.vec(np.array([x]), np.array([i]))
        return float(v[0]), float(d[0]), float(u[0])


class _NeverFn:
    def vec(self, x: np.ndarray, _pid: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return np.full(x.shape, -np.inf), np.zeros(x.shape), np.full(x.shape, np.inf)

    def scalar(self, x: float, i: int) -> tuple[float, float, float]:
        return -math.inf, 0.0, math.inf


_NEVER = _NeverFn()


class _Branch:
    """The upper branch (phi >= 0) of the surface, for a defender at relative position q0.

    The lower branch is this one with q0 reflected across the intruder's line.
    """

    def __init__(self, params: GameParams, r_a: float, q0: Point, cfg: PlannerConfig):
        self.p = params
        self.r_a = r_a
        self.q0 = q0
        self.cfg = cfg
        lo, hi, self.a, self.nu, self.lip, self.kk, self.ba, self.k2, self.c_tau, self.c_leg, self.c_lin, self.c_inf = (
            _branch_constants(params)
        )
        self.exists = r_a >= lo
        self.phi_lo = 0.0 if r_a >= hi else (geo.surface_phi(params, r_a) if self.exists else math.pi)
        self.rho0 = math.hypot(*q0)
        self.psi0 = math.atan2(q0[1], q0[0])
        self.omega = math.acos(min(1.0, self.a / self.rho0))

    def curv_leg(self, dmin: float) -> float:
        """|F''| bound for tau minus a leg time to the moving point a u(+-phi), |d| >= dmin."""
        return self.c_tau + self.c_leg / dmin + self.c_lin

    def curv_inf(self, _dmin: float) -> float:
        return self.c_inf

    def dtau(self, phi: np.ndarray) -> np.ndarray:
        return -geo.surface_radius_dphi(self.p, phi) / self.nu

    def eq8_margin(self, phi: float) -> float:
        """tau(phi) minus the straight (Eq. 8) reach time to the surface point at offset phi."""
        a = self.a
        leg = geo.relative_leg_time(a * math.cos(phi) - self.q0[0], a * math.sin(phi) - self.q0[1], self.nu)
        return self.tau_scalar(phi) - leg

    # tau(phi) and reach times ------------------------------------------------------------
    def tau(self, phi: np.ndarray) -> np.ndarray:
        return (self.r_a - geo.surface_radius(self.p, phi)) / self.nu

    def tau_scalar(self, phi: float) -> float:
        """tau at one offset, on Python floats (the scalar twin of `tau`)."""
        rp = self.ba * math.cos(phi) + math.sqrt(self.k2 - (self.ba * math.sin(phi)) ** 2)
        return (self.r_a - rp) / self.nu

    def pieces(self, kind: str, lo: float, hi: float) -> tuple[list[float], list[float], PieceFn]:
        """Pieces of [lo, hi] on which reach kind ``kind`` applies (sorted), and tau - T on them."""
        empty: tuple[list[float], list[float], PieceFn] = ([], [], _NEVER)
        if hi < lo:
            return empty
        if kind == "eq8":
            return [lo], [hi], _LegFn(self, 1.0, [self.q0[0]], [self.q0[1]], [0.0])
        vis, rest = _intervals_visible(self.psi0, self.omega, lo, hi)
        if kind == "straight":
            if not vis:
                return empty
            n = len(vis)
            st = _LegFn(self, 1.0, [self.q0[0]] * n, [self.q0[1]] * n, [0.0] * n)
            return [v[0] for v in vis], [v[1] for v in vis], st
        if not rest:
            return empty
        sign = 1.0 if kind.endswith("ccw") else -1.0
        q = self.q0 if sign > 0 else (self.q0[0], -self.q0[1])
        psi0 = math.atan2(q[1], q[0])
        if kind.startswith("inf"):
            omega = math.acos(min(1.0, self.a / self.rho0))
            pt = psi0 + omega
            tp = (self.a * math.cos(pt), self.a * math.sin(pt))
            base = geo.relative_leg_time(tp[0] - q[0], tp[1] - q[1], self.nu)
            return [r[0] for r in rest], [r[1] for r in rest], _InfFn(self, sign, psi0, pt, base)
        poly = _polygon(self.a, self.nu, self.cfg.detour_sides, self.cfg.detour_margin)
        j = _first_vertex(poly, q)
        if j is None:
            return empty
        vj = poly.vertex(j)
        base = geo.relative_leg_time(vj[0] - q[0], vj[1] - q[1], self.nu)
        step = poly.step
        psi_j = j * step
        b0 = j % poly.n
        prefix = poly.prefix_l
        p_b0 = prefix[b0]
        out: list[tuple[float, float, int, bool]] = []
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
                if sign > 0:
                    out.append((u0 - off, u1 - off, kk, direct))
                else:
                    out.append((-(u1 - off), -(u0 - off), kk, direct))
        if out and not any(e[3] for e in out):
            # every path first flies to a vertex at least min_k away, and tau(phi) <= tau(hi) (tau
            # grows with phi): when even that cannot be met, no piece can be (the far side, mostly)
            min_const = base + (prefix[b0 + max(min(e[2] for e in out) - j, 0)] - p_b0)
            if min_const > self.tau_scalar(hi) + _HOPELESS_MARGIN:
                return empty
        out.sort(key=lambda e: e[0])  # stable: equal starts keep their order
        ks = [e[2] for e in out]
        dl = [e[3] for e in out]
        const = [0.0 if d else base + (prefix[b0 + max(kk - j, 0)] - p_b0) for kk, d in zip(ks, dl, strict=True)]
        return [e[0] for e in out], [e[1] for e in out], _PolyFn(self, sign, poly, q, ks, const, dl)

    def first(self, kinds: tuple[str, ...], lo: float | None = None, hi: float = math.pi) -> tuple[float, str] | None:
        """Smallest feasible phi in [lo, hi] over the given reach kinds (earlier kind wins ties)."""
        best: tuple[float, str] | None = None
        best_rank = 0
        start = self.phi_lo if lo is None else max(lo, self.phi_lo)
        # the detour around the nearer side first: its answer caps the other side's search
        ccw_gap = (start - self.psi0) % TWO_PI
        order = sorted(kinds, key=lambda k: (k.endswith("-cw") == (ccw_gap <= math.pi)) if "-" in k else -1)
        for kind in order:
            rank = kinds.index(kind)
            cap = hi if best is None else best[0]
            lo_a, hi_a, f = self.pieces(kind, start, cap)
            if kind.startswith("inf"):
                r = first_nonnegative(lo_a, hi_a, f, self.lip, self.curv_inf)
            elif kind in ("eq8", "straight"):
                r = first_nonnegative(lo_a, hi_a, f, self.lip, self.curv_leg, self.a)
            else:
                # polygon pieces are narrow (one grid step): few first-pass samples each
                poly = _polygon(self.a, self.nu, self.cfg.detour_sides, self.cfg.detour_margin)
                c0 = self.c_tau + poly.curv
                c1 = poly.curv_direct

                def curv(dmin: float, c0: float = c0, c1: float = c1) -> float:
                    return c0 + c1 / dmin

                r = first_nonnegative(
                    lo_a, hi_a, f, self.lip, curv, 1.01 * poly.a_s / math.cos(poly.step / 2) ** 2, samples=4
                )
            if r is not None and (best is None or r[0] < best[0] or (r[0] == best[0] and rank < best_rank)):
                best, best_rank = (r[0], kind), rank
        return best

    # waypoints of the executed plan in this branch's frame -------------------------------
    def waypoints(self, phi: float, kind: str) -> list[Point]:
        q1 = (self.a * math.cos(phi), self.a * math.sin(phi))
        if kind in ("straight", "eq8"):
            return [self.q0, q1]
        sign = 1.0 if kind.endswith("ccw") else -1.0
        q = self.q0 if sign > 0 else (self.q0[0], -self.q0[1])
        poly = _polygon(self.a, self.nu, self.cfg.detour_sides, self.cfg.detour_margin)
        j = _first_vertex(poly, q)
        assert j is not None
        psi = sign * phi
        psi0 = math.atan2(q[1], q[0])
        u = psi0 + (psi - psi0) % TWO_PI
        q1 = (self.a * math.cos(psi), self.a * math.sin(psi))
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
        if sign < 0:
            pts = [(x, -y) for x, y in pts]
        return pts


_HOPELESS_MARGIN = 1e-9
"""A detour side is skipped only if its fastest vertex time beats tau by this much: far above
rounding, so the search it saves could not have found a point either."""

KINDS_SAFE = ("straight", "detour-ccw", "detour-cw")
KINDS_INF = ("straight", "inf-ccw", "inf-cw")


@lru_cache(maxsize=256)
def _radial_range(params: GameParams) -> tuple[float, float]:
    return params.surface_radial_range


@lru_cache(maxsize=256)
def _branch_constants(params: GameParams) -> tuple[float, ...]:
    """What every `_Branch` of one game needs, computed once per game (parameters are frozen)."""
    lo, hi = _radial_range(params)
    a, nu = params.sensing_radius, params.speed_ratio
    k = 1.0 - nu * nu
    c_tau = _tau_curvature(params)
    return (
        lo,
        hi,
        a,
        nu,
        _lipschitz(params),
        k,
        params.beta * a,
        (params.target_radius + params.gamma * a) ** 2,
        c_tau,
        a * a / k**1.5,
        a / (1.0 - nu),
        c_tau + a * (nu * nu / math.sqrt(k) + nu) / k,
    )


def reach_possible(params: GameParams, fr: _Frame) -> bool:
    """Cheap necessary condition for any surface engagement (straight reach or safe).

    A surface point at intruder radius r' lies within rho_A of x_A(tau) = r' u(theta_A),
    so it is reachable in time only if g(r') = |x_D - r' u| - rho_A - (r_A - r')/nu <= 0
    for some r' in [r_low, min(r_A, r_high)]. g is increasing in r' (its derivative is
    cos(angle) + 1/nu > 0), so the test is g(r_low) <= 0.
    """
    lo, _ = _radial_range(params)
    if fr.r_a < lo:
        return False
    # q0 is x_D - x_A in intruder-aligned axes; x_D - r_lo u = q0 + (r_A - r_lo, 0)
    dx = fr.q0[0] + (fr.r_a - lo)
    return math.hypot(dx, fr.q0[1]) - params.sensing_radius <= (fr.r_a - lo) / params.speed_ratio + 1e-12


_BREAK_IMAG = 1e-6
"""Roots of the quartic with |Im z| <= this (relative) count as real: spurious near-real
candidates only cost one evaluation each, while a real double root can come out of the
eigenvalue solver as a complex pair of imaginary part ~sqrt(eps)."""


def _eq8_breaks(params: GameParams, fr: _Frame) -> list[float] | None:
    """Offsets |phi| in [0, pi] where the Eq. (8) reach margin of either branch can vanish.

    From the real roots of `geometry.reach_quartic` (eigenvalues of the companion matrix,
    each Newton-polished on the quartic). Between two consecutive offsets the margin of a
    branch keeps its sign. None when the quartic is degenerate or a root that matters is too
    ill-conditioned to place a break to `_PHI_RES` (a near-double root, as on the intruder's
    line, or a root at an end of the surface): the caller then falls back to the certified search.
    """
    co = geo.reach_quartic(params, fr.r_a, fr.q0)
    lead = co[0]
    scale = max(abs(c) for c in co)
    if not (math.isfinite(scale) and abs(lead) > 1e-12 * scale):
        return None
    comp = np.array(
        [[-co[1] / lead, -co[2] / lead, -co[3] / lead, -co[4] / lead], [1.0, 0, 0, 0], [0, 1.0, 0, 0], [0, 0, 1.0, 0]]
    )
    lo, hi = _radial_range(params)
    a, be = params.sensing_radius, params.beta
    w = be * be * a * a - (params.target_radius + params.gamma * a) ** 2
    tba = 2.0 * be * a
    out: list[float] = []
    near_lo, near_hi = lo - 1e-4 * (1.0 + lo), hi + 1e-4 * (1.0 + hi)
    roots = _eigvals(comp)
    if any(z != z for z in roots):
        return None  # LAPACK did not converge
    for z in roots:
        r = r0 = z.real
        if abs(z.imag) > _BREAK_IMAG * max(1.0, abs(r)) or not near_lo <= r <= near_hi:
            continue  # complex, or far from every surface radius
        if z.imag != 0.0:
            return None  # a complex pair next to the real axis: a (near-)double root
        p = dp = d2p = 0.0
        for _ in range(4):
            p = dp = d2p = 0.0
            for c in co:
                d2p = d2p * r + dp
                dp = dp * r + p
                p = p * r + c
            if dp == 0.0:
                break
            step = p / dp
            r -= step
            if abs(step) <= 1e-15 * abs(r):
                break
        if r <= 0.0 or abs(r - r0) > 1e-6 * (1.0 + abs(r0)):
            return None  # Newton wandered: the root is too ill-conditioned to place a break
        c = (r * r + w) / (tba * r)
        if not (lo - 1e-6 <= r <= hi + 1e-6 and abs(c) <= 1.0 + 1e-6):
            continue  # not a surface point, even allowing for the root's error
        # how well the root fixes phi: |dr| solves |Q'| dr + |Q''| dr^2 = eps_q (d2p is Q''/2),
        # and acos amplifies dc by 1/sin(phi), which grows like 1/sqrt(dc) near |c| = 1
        eps_q = 1e-15 * sum(abs(cf) * abs(r) ** (4 - i) for i, cf in enumerate(co))
        dr = min(eps_q / abs(dp) if dp else math.inf, math.sqrt(eps_q / abs(d2p)) if d2p else math.inf)
        dc = abs(1.0 - w / (r * r)) / tba * dr
        sin_phi = math.sqrt(max(0.0, 1.0 - c * c))
        if dc / max(sin_phi, math.sqrt(dc)) > _PHI_RES:
            return None  # a (near-)double root or an end of the surface: too coarse a break
        out.append(math.acos(max(-1.0, min(1.0, c))))
    out.sort()
    return out


_PHI_RES = 1e-10
"""A break must be known to this (the certified search's resolution, ``h_min``); otherwise the
solver falls back to the certified search."""


def _eq8_first(b: _Branch, breaks: list[float], hi: float) -> float | None:
    """Smallest phi in [phi_lo, hi] of branch b within straight reach (Eq. 8), or None.

    The margin keeps its sign between consecutive break offsets, so one evaluation per
    interval (and one at each break, which catches touching roots) decides where it first
    becomes >= 0; Brent's method then polishes that sign change.
    """
    lo = b.phi_lo
    if hi < lo:
        return None
    g = b.eq8_margin
    if g(lo) >= 0.0:
        return lo
    left = prev = lo
    for x in [x for x in breaks if lo < x < hi] + [hi]:
        mid = 0.5 * (prev + x)
        if mid > left:
            if g(mid) >= 0.0:
                return polish_first(g, left, mid)
            left = mid
        if g(x) >= 0.0:
            return polish_first(g, left, x)
        left = prev = x
    return None


def _solve(
    params: GameParams, fr: _Frame, kinds: tuple[str, ...], cfg: PlannerConfig, eq8: str = "quartic"
) -> tuple[float, str, int] | None:
    """Earliest (phi >= 0, kind, branch) over both branches.

    The unconstrained Eq. (8) optimum phi_8 of each branch is solved first: no
    sensing-safe reach is faster than free reach, so nothing before phi_8 is
    feasible, and a branch without an Eq. (8) solution has no safe one either.
    ``eq8='quartic'`` finds phi_8 from the roots of `geometry.reach_quartic` (default);
    ``'certified'`` uses the general certified search (the reference it is tested against).
    """
    if not reach_possible(params, fr):
        return None
    breaks = _eq8_breaks(params, fr) if eq8 == "quartic" else None
    # each branch's Eq. (8) optimum first, then the safe search from the more promising one:
    # the other branch is searched only if its phi_8 can still beat (or tie) the best
    free: list[tuple[float, int, _Branch]] = []
    for branch in (1, -1):
        q0 = fr.q0 if branch > 0 else (fr.q0[0], -fr.q0[1])
        b = _Branch(params, fr.r_a, q0, cfg)
        if not b.exists:
            return None
        if breaks is not None:
            p8 = _eq8_first(b, breaks, math.pi)
        else:
            f8 = b.first(("eq8",))
            p8 = None if f8 is None else f8[0]
        if p8 is not None:
            free.append((p8, branch, b))
    free.sort(key=lambda e: (e[0], -e[1]))
    best: tuple[float, str, int] | None = None
    for phi8, branch, b in free:
        cap = math.pi if best is None else best[0]
        if phi8 > cap:
            continue
        if kinds == ("eq8",):
            r: tuple[float, str] | None = (phi8, "eq8")
        elif math.cos(phi8 - b.psi0) * b.rho0 >= b.a:
            # the Eq. (8) optimum is reached by a safe straight leg: nothing safe is earlier
            r = (phi8, "straight")
        else:
            r = b.first(kinds, lo=phi8, hi=cap)
        if r is not None and (best is None or r[0] < best[0] or (r[0] == best[0] and branch > 0)):
            best = (r[0], r[1], branch)
    return best


def _contact_engagement(params: GameParams, fr: _Frame, rule: str) -> Engagement | None:
    """The defender is already inside the sensing disc: the phase starts now."""
    out = geo.classify_contact(params, fr.x_a, fr.x_d)
    if out.outcome != "capture":
        return None
    leg = Leg(0.0, 0.0, fr.x_d[0], fr.x_d[1], fr.x_d[0], fr.x_d[1])
    phi = math.atan2(fr.q0[1], fr.q0[0])
    return Engagement(
        0.0, fr.x_d, fr.x_a, out.point, out.duration, (leg,), phi, "contact", rule, True, 0.0, out.outcome
    )


def _build(
    params: GameParams, fr: _Frame, phi: float, kind: str, branch: int, cfg: PlannerConfig, rule: str
) -> Engagement:
    b = _Branch(params, fr.r_a, fr.q0 if branch > 0 else (fr.q0[0], -fr.q0[1]), cfg)
    tau = float(b.tau(np.array([phi]))[0])
    pts = b.waypoints(phi, kind)
    if branch < 0:
        pts = [(x, -y) for x, y in pts]
    nu = params.speed_ratio
    times = [geo.relative_leg_time(q[0] - p[0], q[1] - p[1], nu) for p, q in itertools.pairwise(pts)]
    total = sum(times)
    scale = tau / total if total > 0.0 else 0.0
    legs: list[Leg] = []
    # ground position at time t of relative waypoint q: x_A(t) + R(theta_A) q
    va = (-nu * fr.cos_t, -nu * fr.sin_t)

    def ground(q: Point, tt: float) -> Point:
        off = fr.to_ground_offset(q)
        return (fr.x_a[0] + va[0] * tt + off[0], fr.x_a[1] + va[1] * tt + off[1])

    # leg times, then ground positions built backwards from the exact engagement point by
    # each leg's own small displacement: rounding then lands on the first (long) leg, not on
    # the short ones near the disc, where it would show as speeds above 1
    # times backwards from tau, each boundary rounded down until the leg after it lasts at least
    # its scaled minimum time: a short leg near the disc never gets a rounded-short duration
    # (which would read as a speed above 1); the first leg, the longest, absorbs the rounding
    n_legs = len(times)
    ts = [0.0] * (n_legs + 1)
    ts[n_legs] = tau
    for i in range(n_legs - 1, 0, -1):
        need = times[i] * scale
        t_i = ts[i + 1] - need
        while ts[i + 1] - t_i < need:
            t_i = math.nextafter(t_i, -math.inf)
        ts[i] = max(0.0, t_i)
    c, s = fr.cos_t, fr.sin_t
    offs = []  # ground offset of each leg's relative displacement
    for p, q in itertools.pairwise(pts):
        dx, dy = q[0] - p[0], q[1] - p[1]
        offs.append((c * dx - s * dy, s * dx + c * dy))
    ends = [ground(pts[-1], tau)]
    for i in range(len(times) - 1, 0, -1):
        off = offs[i]
        dt_i = ts[i + 1] - ts[i]
        e = ends[-1]
        ends.append((e[0] - off[0] - va[0] * dt_i, e[1] - off[1] - va[1] * dt_i))
    ends.reverse()  # ends[i] is where leg i ends
    start = fr.x_d
    for i in range(len(times)):
        dt_i = ts[i + 1] - ts[i]
        if dt_i > 0.0:
            off = offs[i]
            vel = (off[0] / dt_i + va[0], off[1] / dt_i + va[1])
        else:
            vel = (0.0, 0.0)
        legs.append(Leg(ts[i], ts[i + 1], start[0], start[1], ends[i][0], ends[i][1], vel[0], vel[1]))
        start = ends[i]
    x_int = (fr.x_a[0] + va[0] * tau, fr.x_a[1] + va[1] * tau)
    out = geo.classify_contact(params, x_int, start)
    method = {"straight": "straight", "eq8": "straight", "detour-ccw": "detour-ccw", "detour-cw": "detour-cw"}[kind]
    if kind == "eq8":
        # the solver's own visibility criterion (q0 . q1 >= rho_A^2), not a sampled replay
        q0b = fr.q0 if branch > 0 else (fr.q0[0], -fr.q0[1])
        a = params.sensing_radius
        safe = geo.straight_is_safe(q0b, (a * math.cos(phi), a * math.sin(phi)), a)
    else:
        safe = True
    signed_phi = phi * branch
    return Engagement(
        tau, start, x_int, out.point, out.duration, tuple(legs), signed_phi, method, rule, safe, math.nan, out.outcome
    )


def _plan_is_safe(params: GameParams, fr: _Frame, legs: tuple[Leg, ...], tau: float, tol: float = 1e-9) -> bool:
    """True iff the legs stay outside the intruder's sensing disc (by tol) before tau - tol."""
    nu = params.speed_ratio
    va = (-nu * fr.cos_t, -nu * fr.sin_t)
    a = params.sensing_radius
    for leg in legs:
        if leg.t1 <= leg.t0:
            continue
        ia = (fr.x_a[0] + va[0] * leg.t0, fr.x_a[1] + va[1] * leg.t0)
        v = leg.velocity
        rel_p = (leg.x0 - ia[0], leg.y0 - ia[1])
        rel_v = (v[0] - va[0], v[1] - va[1])
        t = geo.first_contact_time(rel_p, rel_v, a - tol, leg.t1 - leg.t0)
        if t is not None and leg.t0 + t < tau - tol:
            return False
    return True


# --------------------------------------------------------------------------------------
# public API
# --------------------------------------------------------------------------------------


def earliest_engagement(
    params: GameParams,
    defender_xy: Point,
    intruder_xy: Point,
    *,
    config: PlannerConfig = DEFAULT_PLANNER,
    with_infimum: bool = False,
) -> Engagement | None:
    """Earliest sensing-safe surface engagement of an intruder in its radial run, or None.

    The returned plan keeps the defender outside the intruder's sensing disc until
    ``tau`` and puts it on the disc's boundary exactly at ``tau``, at a surface
    point (capture on the capture circle). If the defender is already within the
    disc, the full-information phase starts now (``method='contact'``) and the
    engagement exists only if that configuration is a capture.
    ``with_infimum`` also solves the tangent-and-arc infimum problem (``tau_infimum``).
    """
    fr = _frame(defender_xy, intruder_xy)
    if math.hypot(*fr.q0) <= params.sensing_radius:
        return _contact_engagement(params, fr, "earliest")
    sol = _solve(params, fr, KINDS_SAFE, config)
    if sol is None:
        return None
    eng = _build(params, fr, sol[0], sol[1], sol[2], config, "earliest")
    if with_infimum:
        inf = _solve(params, fr, KINDS_INF, config)
        tau_inf = math.nan if inf is None else float(_Branch(params, fr.r_a, fr.q0, config).tau(np.array([inf[0]]))[0])
        eng = _replace(eng, tau_infimum=tau_inf)
    return eng


def infimum_tau(params: GameParams, defender_xy: Point, intruder_xy: Point) -> float | None:
    """tau of the tangent-and-arc infimum problem (a lower bound on the safe tau), or None."""
    fr = _frame(defender_xy, intruder_xy)
    if math.hypot(*fr.q0) <= params.sensing_radius:
        e = _contact_engagement(params, fr, "earliest")
        return None if e is None else 0.0
    sol = _solve(params, fr, KINDS_INF, DEFAULT_PLANNER)
    if sol is None:
        return None
    return float(_Branch(params, fr.r_a, fr.q0, DEFAULT_PLANNER).tau(np.array([sol[0]]))[0])


def eq8_engagement(params: GameParams, defender_xy: Point, intruder_xy: Point) -> Engagement | None:
    """The paper's Eq. (8) as written: earliest surface point within straight-line reach.

    The plan is one straight ground leg; ``sensing_safe`` says whether it really
    stays outside the sensing disc until tau (an ablation: the engine lets the
    physics decide what happens when it does not).
    """
    fr = _frame(defender_xy, intruder_xy)
    if math.hypot(*fr.q0) <= params.sensing_radius:
        return _contact_engagement(params, fr, "eq8")
    sol = _solve(params, fr, ("eq8",), DEFAULT_PLANNER)
    if sol is None:
        return None
    return _build(params, fr, sol[0], "eq8", sol[2], DEFAULT_PLANNER, "eq8")


def is_capturable_safe(
    params: GameParams, defender_xy: Point, intruder_xy: Point, *, config: PlannerConfig = DEFAULT_PLANNER
) -> bool:
    """Omega_cap with sensing safety: does a safe surface engagement exist?"""
    fr = _frame(defender_xy, intruder_xy)
    if math.hypot(*fr.q0) <= params.sensing_radius:
        return _contact_engagement(params, fr, "earliest") is not None
    return _solve(params, fr, KINDS_SAFE, config) is not None


def first_intruder_engagement(
    params: GameParams, defender_xy: Point, intruder_xy: Point, samples: int = 2049
) -> Engagement | None:
    """The paper's first-intruder rule: go to the closest engagement point, then wait.

    Minimises |p(tau) - x_D| over surface points the defender can reach by tau
    (straight, at speed 1), flies there and holds still until the intruder senses
    it. From the target centre the closest point is the frontal one, phi = pi, at
    radius r_T - rho_A/(1+nu) (|p|^2 = const + 2 alpha rho_A r' cos(phi) is smallest
    where r' is), giving tau = rho_T/nu - rho_A/(1+nu), capture on the capture
    circle at rho_T/nu + 2 gamma rho_A. ``sensing_safe`` reports whether the
    go-then-wait plan is sensed early.
    """
    from scipy.optimize import minimize_scalar

    fr = _frame(defender_xy, intruder_xy)
    if math.hypot(*fr.q0) <= params.sensing_radius:
        return _contact_engagement(params, fr, "first-intruder")
    best: tuple[float, float, int] | None = None  # (dist, phi, branch)
    for branch in (1, -1):
        q0 = fr.q0 if branch > 0 else (fr.q0[0], -fr.q0[1])
        b = _Branch(params, fr.r_a, q0, DEFAULT_PLANNER)
        if not b.exists:
            return None
        found = _closest_reachable(b, q0, samples, minimize_scalar)
        if found is not None and (best is None or found[0] < best[0] - 1e-15):
            best = (found[0], found[1], branch)
    if best is None:
        return None
    dmin, phi_b, branch = best
    b = _Branch(params, fr.r_a, fr.q0, DEFAULT_PLANNER)
    tau = float(b.tau(np.array([phi_b]))[0])
    signed = phi_b * branch
    _, xa, xd = geo.surface_point(params, fr.x_a, signed)
    legs = (
        Leg(0.0, dmin, fr.x_d[0], fr.x_d[1], xd[0], xd[1]),
        Leg(dmin, tau, xd[0], xd[1], xd[0], xd[1]),
    )
    out = geo.classify_contact(params, xa, xd)
    safe = _plan_is_safe(params, fr, legs, tau)
    return Engagement(
        tau, xd, xa, out.point, out.duration, legs, signed, "wait", "first-intruder", safe, math.nan, out.outcome
    )


def _closest_reachable(b: _Branch, q0: Point, samples: int, minimize_scalar: Any) -> tuple[float, float] | None:
    """(distance, phi) of the surface point of this branch closest to the defender among those
    it reaches by their tau at speed 1 (dense sample, refined by a bounded scalar search)."""
    a = b.a

    def dist(x: np.ndarray) -> np.ndarray:
        # ground-frame distance = |q1 + intruder displacement (-nu tau, 0) - q0|
        return np.hypot(a * np.cos(x) - b.nu * b.tau(x) - q0[0], a * np.sin(x) - q0[1])

    phi = np.linspace(b.phi_lo, math.pi, samples)
    d = dist(phi)
    feas = d <= b.tau(phi)
    if not feas.any():
        return None
    dd = np.where(feas, d, np.inf)
    i = int(np.argmin(dd))
    cand = [(float(dd[i]), float(phi[i]))]
    lo_, hi_ = float(phi[max(i - 1, 0)]), float(phi[min(i + 1, samples - 1)])
    if hi_ > lo_:
        res = minimize_scalar(
            lambda x: float(dist(np.array([x]))[0]), bounds=(lo_, hi_), method="bounded", options={"xatol": 1e-12}
        )
        x = float(res.x)
        if dist(np.array([x]))[0] <= b.tau(np.array([x]))[0]:
            cand.append((float(res.fun), x))
    return min(cand)


def min_total_time_engagement(
    params: GameParams, defender_xy: Point, intruder_xy: Point, *, config: PlannerConfig = DEFAULT_PLANNER
) -> Engagement | None:
    """The remark's variant: minimise tau + capture duration over safe surface points.

    On the surface tau and the capture duration depend on |phi| only, and tau is
    strictly increasing in |phi|. Whenever their sum is non-decreasing in |phi|
    (`total_time_is_monotone`, true on every admissible parameter set we tested),
    the earliest feasible point also minimises the sum, so this returns the earliest
    engagement, relabelled. Otherwise it raises.
    """
    if not total_time_is_monotone(params):
        raise NotImplementedError("tau + capture duration is not monotone in |phi| for these parameters")
    e = earliest_engagement(params, defender_xy, intruder_xy, config=config)
    return None if e is None else _replace(e, rule="min-total")


@lru_cache(maxsize=256)
def total_time_is_monotone(params: GameParams, samples: int = 20001) -> bool:
    """Is tau(phi) + t_cap(phi) non-decreasing in |phi| on [0, pi]? (both depend on |phi| only)

    Checked on a dense sample: the increments of tau = (r_A - r'(phi))/nu (r_A drops out)
    plus the capture duration of the surface engagement, sample to sample.
    """
    phi = np.linspace(0.0, math.pi, samples)
    a, be, nu = params.sensing_radius, params.beta, params.speed_ratio
    rp = geo.surface_radius(params, phi)
    theta_c = np.arctan2(-be * a * np.sin(phi), rp - be * a * np.cos(phi))
    tcap = params.alpha * a * np.sqrt(1 + nu * nu - 2 * nu * np.cos(phi - theta_c))
    total = -rp / nu + tcap
    return bool(np.all(np.diff(total) >= -1e-13))


def _replace(e: Engagement, **kw: object) -> Engagement:
    from dataclasses import replace

    return replace(e, **kw)  # type: ignore[arg-type]
