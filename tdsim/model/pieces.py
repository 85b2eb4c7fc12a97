"""Reach kinds and the piece functions f(phi) = tau(phi) - T(phi) the certified search walks.

For one branch of the surface (phi >= 0; the lower branch is the upper one with q0 reflected),
a reach kind says how the defender gets to the surface point rho_A u(phi) of the intruder's
co-moving frame, and T(phi) is the least time it needs that way. The point is feasible iff
f(phi) = tau(phi) - T(phi) >= 0. Each piece family implements `rootfind.PieceFn`:

* `LegPieces`: one straight relative leg from a fixed point (the defender's start for
  'eq8' and 'straight'; a fixed vertex in general), T = const + leg time;
* `PolygonPieces`: the executed detour, polygon edges then a radial drop onto the circle;
* `InfimumPieces`: tangent leg plus the elliptic arc time (the infimum, not flown).

The formulas are written once, in helpers that take the numeric module ``xp`` (``math`` for
one float, ``numpy`` for arrays): r'(phi) and tau (`surface`), the relative-leg time and its
gradient, the polygon's edge point and radial drop. The vectorised first pass (``vec``) and the
scalar refinement (``scalar``) of each family call the same helpers; what each method still
writes itself is the assembly of value and derivative from them (the same operations in the
same order), the choice of a piece's path (``numpy.where`` against ``if``), and the distance
reported as ``aux`` (``numpy.hypot`` in ``vec``, the square root of the |d|^2 already at hand
in ``scalar``; it only feeds the curvature bound, and the golden set pins both roundings).
The two evaluations are not bit-identical (see `surface` for why) and need not be:
`rootfind.polish_first` tolerates the difference.
"""

from __future__ import annotations

import math
from enum import Enum, StrEnum
from types import ModuleType
from typing import TYPE_CHECKING, TypeVar

import numpy as np
from scipy.special import ellipeinc

from tdsim.model import surface
from tdsim.model.surface import BranchConstants

if TYPE_CHECKING:
    from tdsim.model.detour import Polygon

TWO_PI = 2.0 * math.pi
F = TypeVar("F", float, np.ndarray)
Triple = tuple[np.ndarray, np.ndarray, np.ndarray]


class Family(Enum):
    """Which piece functions a reach kind uses."""

    LEG = "leg"
    POLYGON = "polygon"
    INFIMUM = "infimum"


class Kind(StrEnum):
    """Reach kinds. Values are the solver's historical strings (a Kind compares equal to them).

    Each kind carries its dispatch data as plain attributes (read on every solve):
    ``family`` (which piece functions), ``side`` (+1 detour counter-clockwise around the disc,
    -1 clockwise, 0 none) and ``method`` (the public `Engagement.method` of its plan; '' for
    the infimum kinds, which are bounds, never flown).
    """

    family: Family
    side: int
    method: str

    def __new__(cls, value: str, family: Family, side: int, method: str) -> Kind:
        obj = str.__new__(cls, value)
        obj._value_ = value
        obj.family, obj.side, obj.method = family, side, method
        return obj

    EQ8 = ("eq8", Family.LEG, 0, "straight")
    """The paper's Eq. (8): a straight leg, sensing ignored (its plan is a 'straight' one)."""
    STRAIGHT = ("straight", Family.LEG, 0, "straight")
    """A straight leg that reaches the disc from outside (q0 . q1 >= rho_A^2)."""
    DETOUR_CCW = ("detour-ccw", Family.POLYGON, 1, "detour-ccw")
    DETOUR_CW = ("detour-cw", Family.POLYGON, -1, "detour-cw")
    """The polygon detour around the disc, counter-clockwise or clockwise."""
    INF_CCW = ("inf-ccw", Family.INFIMUM, 1, "")
    INF_CW = ("inf-cw", Family.INFIMUM, -1, "")
    """The tangent-and-arc infimum of the detour (a bound, never flown)."""


KINDS_SAFE = (Kind.STRAIGHT, Kind.DETOUR_CCW, Kind.DETOUR_CW)
"""The executed sensing-safe plans, in tie-breaking order."""
KINDS_INF = (Kind.STRAIGHT, Kind.INF_CCW, Kind.INF_CW)
"""The infimum problem: straight where visible, tangent and arc otherwise."""


# --------------------------------------------------------------------------------------
# shared formulas (float with xp=math, arrays with xp=numpy)
# --------------------------------------------------------------------------------------


def leg_time_terms(dx: F, dy: F, nu: float, one_minus_nu2: float, xp: ModuleType = np) -> tuple[F, F, F]:
    """(T, s, |d|^2) of a relative leg d: T = (s - nu dx) / (1 - nu^2), s = sqrt(nu^2 dx^2 + (1 - nu^2)|d|^2).

    The unrationalised form of `geometry.relative_leg_time` (differentiable everywhere the
    solver needs it; see `geometry.relative_leg_time_array` for its precision).
    """
    ndx = nu * dx
    d2 = dx * dx + dy * dy
    s = xp.sqrt(ndx * ndx + one_minus_nu2 * d2)
    return (s - ndx) / one_minus_nu2, s, d2


def leg_time_gradient(dx: F, dy: F, s: F, nu: float, one_minus_nu2: float) -> tuple[F, F]:
    """(dT/d dx, dT/d dy) = ((dx/s - nu) / (1 - nu^2), dy/s) (since nu^2 + (1 - nu^2) = 1); s > 0."""
    return (dx / s - nu) / one_minus_nu2, dy / s


def leg_time_grad(dx: np.ndarray, dy: np.ndarray, nu: float) -> Triple:
    """Vectorised leg time and its gradient; NaN gradient where d = 0."""
    k = 1.0 - nu * nu
    t, s, _ = leg_time_terms(dx, dy, nu, k)
    with np.errstate(divide="ignore", invalid="ignore"):
        gx, gy = leg_time_gradient(dx, dy, s, nu, k)
    return t, gx, gy


def _edge_and_drop(
    u: F, mid: F, a: float, a_s: float, nu: float, kk: float, xp: ModuleType
) -> tuple[F, F, F, F, F, F, F, F]:
    """Edge point and radial drop at target angle u on the edge with mid-angle ``mid``.

    W(u) = rho(u) u(u), rho = a_s / cos(u - mid), lies on the edge; the drop W(u) -> a u(u) takes
    (rho - a) g(u), g(u) the least time per unit length along -u(u) (relative top speed 1/g).
    Returns (cos(u - mid), tan(u - mid), rho, rho', cos u, sin u, drop time, its derivative).
    """
    xm = u - mid
    cm = xp.cos(xm)
    tm = xp.tan(xm)
    rho = a_s / cm
    drho = rho * tm
    cu, su = xp.cos(u), xp.sin(u)
    h = xp.sqrt(nu * nu * cu * cu + kk)
    g = (nu * cu + h) / kk
    dg = (-nu * su - nu * nu * su * cu / h) / kk
    return cm, tm, rho, drho, cu, su, (rho - a) * g, drho * g + (rho - a) * dg


# --------------------------------------------------------------------------------------
# piece families
# --------------------------------------------------------------------------------------


class LegPieces:
    """tau(phi) - (const + leg time from a fixed point p to a u(sign*phi)), per piece.

    Covers the straight reach (p = q0) and, in general, a leg from any fixed point.
    """

    __slots__ = ("_arr", "c", "cl", "pxl", "pyl", "r_a", "sign")

    def __init__(
        self, c: BranchConstants, r_a: float, sign: float, px: list[float], py: list[float], const: list[float]
    ):
        self.c, self.r_a, self.sign = c, r_a, sign
        self.pxl, self.pyl, self.cl = px, py, const
        self._arr: Triple | None = None

    def vec(self, x: np.ndarray, pid: np.ndarray) -> Triple:
        if self._arr is None:
            self._arr = (np.array(self.pxl), np.array(self.pyl), np.array(self.cl))
        px, py, const = self._arr
        c, sg = self.c, self.sign
        a = c.rho_a
        psi = sg * x
        cs, sn = np.cos(psi), np.sin(psi)
        dx, dy = a * cs - px[pid], a * sn - py[pid]
        t, gx, gy = leg_time_grad(dx, dy, c.nu)
        tau, dtau = surface.tau_and_slope(c, self.r_a, x)
        der = dtau - sg * (gx * (-a * sn) + gy * (a * cs))
        return tau - (const[pid] + t), der, np.hypot(dx, dy)

    def scalar(self, x: float, i: int) -> tuple[float, float, float]:
        c, sg = self.c, self.sign
        a, nu, kk = c.rho_a, c.nu, c.one_minus_nu2
        psi = sg * x
        cs, sn = math.cos(psi), math.sin(psi)
        dx, dy = a * cs - self.pxl[i], a * sn - self.pyl[i]
        t, sq, d2 = leg_time_terms(dx, dy, nu, kk, math)
        gx, gy = leg_time_gradient(dx, dy, sq, nu, kk) if sq > 0.0 else (0.0, 0.0)
        tau, dtau = surface.tau_and_slope(c, self.r_a, x, math)
        der = dtau - sg * (gx * (-a * sn) + gy * (a * cs))
        return tau - (self.cl[i] + t), der, math.sqrt(d2)


class PolygonPieces:
    """tau(phi) - polygon detour time, per piece (one polygon edge each).

    For a target at angle u (detour frame) on edge k (between vertices k and k+1) the path
    is q0 -> V_j -> ... -> V_k -> W(u) -> q1, where W(u) is the point of edge k radially
    above q1 and the last leg drops radially onto the sensing circle (it approaches from
    outside). On the first edge (k = j - 1) the path is q0 -> W(u) -> q1 (``direct``). The
    time is continuous from edge to edge and exceeds the tangent-and-arc infimum by
    O(step^2 + margin).
    """

    __slots__ = ("_arr", "a_s", "c", "cl", "dl", "ml", "q0", "r_a", "sign", "tan_h", "tel")

    def __init__(
        self,
        c: BranchConstants,
        r_a: float,
        sign: float,
        poly: Polygon,
        q0: tuple[float, float],
        k: list[int],
        const: list[float],
        direct: list[bool],
    ):
        self.c, self.r_a, self.sign, self.q0 = c, r_a, sign, q0
        self.a_s = poly.a_s
        self.tan_h = math.tan(poly.step / 2.0)
        step, n, eu = poly.step, poly.n, poly.edge_unit_l
        self.ml = [(kk + 0.5) * step for kk in k]
        self.tel = [eu[kk % n] for kk in k]
        self.cl, self.dl = const, direct
        self._arr: tuple[np.ndarray, ...] | None = None

    def vec(self, x: np.ndarray, pid: np.ndarray) -> Triple:
        if self._arr is None:
            self._arr = (np.array(self.ml), np.array(self.tel), np.array(self.cl), np.array(self.dl, dtype=bool))
        m_a, te_a, const_a, direct_a = self._arr
        c, sg, a_s = self.c, self.sign, self.a_s
        nu, kk = c.nu, c.one_minus_nu2
        u = sg * x
        cm, tm, rho, drho, cu, su, t2, dt2 = _edge_and_drop(u, m_a[pid], c.rho_a, a_s, nu, kk, np)
        # along the edge from V_k
        t1 = te_a[pid] * a_s * (tm + self.tan_h)
        dt1 = te_a[pid] * a_s / (cm * cm)
        aux = np.full(x.shape, np.inf)
        dr = direct_a[pid]
        if dr.any():
            dx, dy = rho * cu - self.q0[0], rho * su - self.q0[1]
            tq, gx, gy = leg_time_grad(dx, dy, nu)
            dwx, dwy = drho * cu - rho * su, drho * su + rho * cu
            t1 = np.where(dr, tq, t1)
            dt1 = np.where(dr, gx * dwx + gy * dwy, dt1)
            aux = np.where(dr, np.hypot(dx, dy), aux)
        tau, dtau = surface.tau_and_slope(c, self.r_a, x)
        return tau - (const_a[pid] + t1 + t2), dtau - sg * (dt1 + dt2), aux

    def scalar(self, x: float, i: int) -> tuple[float, float, float]:
        c, sg, a_s = self.c, self.sign, self.a_s
        nu, kk = c.nu, c.one_minus_nu2
        u = sg * x
        cm, tm, rho, drho, cu, su, t2, dt2 = _edge_and_drop(u, self.ml[i], c.rho_a, a_s, nu, kk, math)
        aux = math.inf
        if self.dl[i]:
            dx, dy = rho * cu - self.q0[0], rho * su - self.q0[1]
            t1, sq, d2 = leg_time_terms(dx, dy, nu, kk, math)
            gx, gy = leg_time_gradient(dx, dy, sq, nu, kk) if sq > 0 else (0.0, 0.0)
            dt1 = gx * (drho * cu - rho * su) + gy * (drho * su + rho * cu)
            aux = math.sqrt(d2)
        else:
            t1 = self.tel[i] * a_s * (tm + self.tan_h)
            dt1 = self.tel[i] * a_s / (cm * cm)
        tau, dtau = surface.tau_and_slope(c, self.r_a, x, math)
        return tau - (self.cl[i] + t1 + t2), dtau - sg * (dt1 + dt2), aux


class InfimumPieces:
    """tau(phi) - (tangent leg + elliptic arc time): the infimum detour, one side."""

    __slots__ = ("base", "c", "c_t", "e_t", "psi0", "r_a", "sign")

    def __init__(self, c: BranchConstants, r_a: float, sign: float, psi0: float, pt: float, base: float):
        self.c, self.r_a, self.sign, self.psi0, self.base = c, r_a, sign, psi0, base
        m = c.nu * c.nu
        self.e_t = float(ellipeinc(pt + math.pi / 2, m))
        self.c_t = math.cos(pt)

    def vec(self, x: np.ndarray, _pid: np.ndarray) -> Triple:
        c, sg = self.c, self.sign
        a, nu, kk = c.rho_a, c.nu, c.one_minus_nu2
        m = nu * nu
        u = self.psi0 + np.mod(sg * x - self.psi0, TWO_PI)
        cu = np.cos(u)
        arc = a / kk * (ellipeinc(u + math.pi / 2, m) - self.e_t + nu * (self.c_t - cu))
        inv_s = (np.sqrt(1.0 - m * cu * cu) + nu * np.sin(u)) / kk
        tau, dtau = surface.tau_and_slope(c, self.r_a, x)
        return tau - (self.base + arc), dtau - sg * a * inv_s, np.full(x.shape, np.inf)

    def scalar(self, x: float, i: int) -> tuple[float, float, float]:
        v, d, u = self.vec(np.array([x]), np.array([i]))
        return float(v[0]), float(d[0]), float(u[0])


class NoPieces:
    """The empty piece set (never feasible)."""

    def vec(self, x: np.ndarray, _pid: np.ndarray) -> Triple:
        return np.full(x.shape, -np.inf), np.zeros(x.shape), np.full(x.shape, np.inf)

    def scalar(self, x: float, i: int) -> tuple[float, float, float]:
        return -math.inf, 0.0, math.inf


NO_PIECES = NoPieces()
