"""One branch of the engagement surface: where each reach kind applies, and its first feasible offset.

The upper branch (phi >= 0) of the surface for a defender at relative position q0 (in the
intruder-aligned co-moving frame); the lower branch is the same object with q0 reflected
across the intruder's line. For every reach kind (`pieces.Kind`) the branch lays out the
pieces of offsets where that kind applies (visible offsets: straight; the others: a detour
on either side) and finds the smallest feasible offset with the certified search
`rootfind.first_nonnegative` (never a grid).
"""

from __future__ import annotations

import math

import numpy as np

from tdsim.model import detour, surface
from tdsim.model import geometry as geo
from tdsim.model.detour import PlannerConfig
from tdsim.model.geometry import Point
from tdsim.model.params import GameParams
from tdsim.model.pieces import NO_PIECES, Family, InfimumPieces, Kind, LegPieces
from tdsim.model.rootfind import PieceFn, first_nonnegative
from tdsim.model.surface import BranchConstants, radius_scalar

TWO_PI = 2.0 * math.pi


class Branch:
    """The upper branch (phi >= 0) of the surface, for a defender at relative position q0."""

    def __init__(
        self, params: GameParams, r_a: float, q0: Point, cfg: PlannerConfig, constants: BranchConstants | None = None
    ):
        """``constants``: `surface.branch_constants(params)` when the caller holds it (saves a cache lookup)."""
        c = surface.branch_constants(params) if constants is None else constants
        self.c = c
        self.r_a = r_a
        self.q0 = q0
        self.cfg = cfg
        self.a, self.nu, self.lip = c.rho_a, c.nu, c.lipschitz
        self.beta_rho, self.k_squared = c.beta_rho, c.k_squared
        self.exists = r_a >= c.r_low
        self.phi_lo = 0.0 if r_a >= c.r_high else (geo.surface_phi(params, r_a) if self.exists else math.pi)
        self.rho0 = math.hypot(*q0)
        self.psi0 = math.atan2(q0[1], q0[0])
        self.omega = math.acos(min(1.0, self.a / self.rho0))

    def curv_leg(self, dmin: float) -> float:
        """|F''| bound for tau minus a leg time to the moving point a u(+-phi), |d| >= dmin."""
        c = self.c
        return c.tau_curvature + c.leg_curvature / dmin + c.linear_curvature

    def curv_inf(self, _dmin: float) -> float:
        return self.c.infimum_curvature

    # tau(phi) and reach times ------------------------------------------------------------
    def tau(self, phi: np.ndarray) -> np.ndarray:
        return surface.tau(self.c, self.r_a, phi)

    def tau_scalar(self, phi: float) -> float:
        """tau at one offset, on Python floats (`surface.tau` with ``math``)."""
        return surface.tau(self.c, self.r_a, phi, math)

    def eq8_margin(self, phi: float) -> float:
        """tau(phi) minus the straight (Eq. 8) reach time to the surface point at offset phi.

        The hottest scalar of the Eq. (8) sign walk: r'(phi) from `surface.radius_scalar` with the
        constants held on the branch, tau = (r_A - r') / nu as in `surface.tau` (same operations).
        """
        a, nu = self.a, self.nu
        leg = geo.relative_leg_time(a * math.cos(phi) - self.q0[0], a * math.sin(phi) - self.q0[1], nu)
        return (self.r_a - radius_scalar(self.beta_rho, self.k_squared, phi)) / nu - leg

    def detour_start(self, kind: Kind) -> tuple[float, Point]:
        """(sign, q): the detour frame of a side; the clockwise side reflects q0."""
        sign = 1.0 if kind.side > 0 else -1.0
        return sign, (self.q0 if sign > 0 else (self.q0[0], -self.q0[1]))

    def pieces(self, kind: Kind, lo: float, hi: float) -> tuple[list[float], list[float], PieceFn]:
        """Pieces of [lo, hi] on which reach kind ``kind`` applies (sorted), and tau - T on them."""
        empty: tuple[list[float], list[float], PieceFn] = ([], [], NO_PIECES)
        if hi < lo:
            return empty
        c = self.c
        if kind is Kind.EQ8:
            return [lo], [hi], LegPieces(c, self.r_a, 1.0, [self.q0[0]], [self.q0[1]], [0.0])
        vis, rest = detour.intervals_visible(self.psi0, self.omega, lo, hi)
        if kind is Kind.STRAIGHT:
            if not vis:
                return empty
            n = len(vis)
            st = LegPieces(c, self.r_a, 1.0, [self.q0[0]] * n, [self.q0[1]] * n, [0.0] * n)
            return [v[0] for v in vis], [v[1] for v in vis], st
        if not rest:
            return empty
        sign, q = self.detour_start(kind)
        if kind.family is Family.INFIMUM:
            psi0 = math.atan2(q[1], q[0])
            omega = math.acos(min(1.0, self.a / self.rho0))
            pt = psi0 + omega
            tp = (self.a * math.cos(pt), self.a * math.sin(pt))
            base = geo.relative_leg_time(tp[0] - q[0], tp[1] - q[1], self.nu)
            return [r[0] for r in rest], [r[1] for r in rest], InfimumPieces(c, self.r_a, sign, psi0, pt, base)
        return detour.polygon_pieces(c, self.r_a, self.cfg, q, sign, rest, hi, self.tau_scalar)

    def first(self, kinds: tuple[Kind, ...], lo: float | None = None, hi: float = math.pi) -> tuple[float, Kind] | None:
        """Smallest feasible phi in [lo, hi] over the given reach kinds (earlier kind wins ties)."""
        best: tuple[float, Kind] | None = None
        best_rank = 0
        start = self.phi_lo if lo is None else max(lo, self.phi_lo)
        # the detour around the nearer side first: its answer caps the other side's search
        ccw_gap = (start - self.psi0) % TWO_PI
        order = sorted(kinds, key=lambda k: ((k.side < 0) == (ccw_gap <= math.pi)) if k.side else -1)
        for kind in order:
            rank = kinds.index(kind)
            cap = hi if best is None else best[0]
            lo_a, hi_a, f = self.pieces(kind, start, cap)
            family = kind.family
            if family is Family.INFIMUM:
                r = first_nonnegative(lo_a, hi_a, f, self.lip, self.curv_inf)
            elif family is Family.LEG:
                r = first_nonnegative(lo_a, hi_a, f, self.lip, self.curv_leg, self.a)
            else:
                # polygon pieces are narrow (one grid step): few first-pass samples each
                poly = detour.polygon_for(self.c, self.cfg)
                c0 = self.c.tau_curvature + poly.curv
                c1 = poly.curv_direct

                def curv(dmin: float, c0: float = c0, c1: float = c1) -> float:
                    return c0 + c1 / dmin

                r = first_nonnegative(
                    lo_a, hi_a, f, self.lip, curv, 1.01 * poly.a_s / math.cos(poly.step / 2) ** 2, samples=4
                )
            if r is not None and (best is None or r[0] < best[0] or (r[0] == best[0] and rank < best_rank)):
                best, best_rank = (r[0], kind), rank
        return best

    def waypoints(self, phi: float, kind: Kind) -> list[Point]:
        """Relative waypoints of the executed plan of ``kind`` to offset phi, in this branch's frame."""
        if kind.family is Family.LEG:
            return [self.q0, (self.a * math.cos(phi), self.a * math.sin(phi))]
        sign, q = self.detour_start(kind)
        pts = detour.polygon_waypoints(self.c, self.cfg, q, sign, phi)
        if sign < 0:
            pts = [(x, -y) for x, y in pts]
        return pts
