"""One solve in one kernel call: the reach test, the quartic's breaks, both branches' Eq. (8) optima and
the sensing-safe search from the more promising branch.

No sensing-safe reach is faster than free reach, so nothing before a branch's Eq. (8) optimum phi_8 is
feasible, and a branch without one has no safe engagement either. Where phi_8 is reached by a safe
straight leg (q0 . q1 >= rho_A^2) it is the answer; otherwise the branch's kinds are searched from
phi_8: the straight leg on the visible offsets, the detour on either side (the nearer side first: its
answer caps the other's search). The other branch is searched only if its phi_8 can still beat (or
tie) the best. Ties go to the earlier kind, then to the upper branch.
"""

from __future__ import annotations

import math

import numpy as np

from tdsim.model.jit import kernel, libm_pow
from tdsim.model.solver import brent, layout, pieces, quartic, search
from tdsim.model.solver.formulas import TWO_PI
from tdsim.model.solver.game import (
    BETA,
    INF_CURV,
    LEG_CURV,
    LINEAR_CURV,
    NU,
    POLY_AUX_SLOPE,
    POLY_CURV0,
    POLY_CURV1,
    R_HIGH,
    R_LOW,
    RHO_A,
    SIDES,
    TAU_CURV,
    K,
)

NONE, FOUND, FAILED = search.NONE, search.FOUND, search.FAILED

EQ8, STRAIGHT, DETOUR_CCW, DETOUR_CW, INF_CCW, INF_CW = range(6)
"""Kind codes of an answer (the order of `tdsim.model.engagement.Kind`)."""
SAFE, EQ8_ONLY, INFIMUM = 0, 1, 2
"""Modes: the executed sensing-safe plans (straight, polygon detours), Eq. (8) as written (straight reach,
sensing ignored), the tangent-and-arc infimum (straight, tangent and arc: a bound, never flown)."""

REACH_RTOL = 1e-12
"""Slack of `reach_possible`, relative to rho_A (far above rounding of a time of the game)."""


@kernel
def reach_possible(g: np.ndarray, r_a: float, qx: float, qy: float) -> bool:
    """Cheap necessary condition for any surface engagement: a surface point at intruder radius r' lies
    within rho_A of x_A(tau) = r' u(theta_A), so it is reachable in time only if
    g(r') = |x_D - r' u| - rho_A - (r_A - r')/nu <= 0 for some r' in [r_low, min(r_A, r_high)]; g is
    increasing in r' (its derivative is cos(angle) + 1/nu > 0), so the test is g(r_low) <= 0 (to
    `REACH_RTOL` of rho_A: a necessary test only, so its slack never grants what the search refuses)."""
    lo = g[R_LOW]
    if r_a < lo:
        return False
    dx = qx + (r_a - lo)  # x_D - r_lo u = q0 + (r_A - r_lo, 0) in intruder-aligned axes
    return math.sqrt(dx * dx + qy * qy) - g[RHO_A] <= (r_a - lo) / g[NU] + REACH_RTOL * g[RHO_A]


@kernel
def lowest_offset(g: np.ndarray, r_a: float) -> float:
    """The least offset |phi| whose surface point the intruder still reaches (tau >= 0): 0 above the
    surface, else Eq. (4) solved at r_A, sin^2(phi/2) = (K^2 - (r - beta rho_A)^2) / (4 beta rho_A r)."""
    if r_a >= g[R_HIGH]:
        return 0.0
    a, be = g[RHO_A], g[BETA]
    s2 = (libm_pow(g[K], 2.0) - libm_pow(r_a - be * a, 2.0)) / (4.0 * be * a * r_a)
    return 2.0 * math.asin(math.sqrt(min(1.0, max(0.0, s2))))


@kernel
def curvatures(g: np.ndarray, fn: pieces.Code) -> np.ndarray:
    """(A, B, C) of the curvature bound (A + B / d) + C of function code fn."""
    out = np.zeros(3)
    if fn == pieces.POLYGON:
        out[0], out[1] = g[POLY_CURV0], g[POLY_CURV1]
    elif fn == pieces.INFIMUM:
        out[0] = g[INF_CURV]
    else:
        out[0], out[1], out[2] = g[TAU_CURV], g[LEG_CURV], g[LINEAR_CURV]
    return out


@kernel
def branch_first(
    g: np.ndarray, r_a: float, qx: float, qy: float, rho0: float, phi_lo: float, lo: float, hi: float, infimum: bool
) -> tuple[int, float, int]:
    """Smallest feasible offset in [max(lo, phi_lo), hi] of the branch whose defender is (qx, qy), over
    the straight leg and both detours (polygon, or the infimum's tangent and arc): (status, phi, kind)."""
    a = g[RHO_A]
    psi0 = math.atan2(qy, qx)
    omega = math.acos(min(1.0, a / rho0))
    start = max(lo, phi_lo)
    ccw, cw = (INF_CCW, INF_CW) if infimum else (DETOUR_CCW, DETOUR_CW)
    order = (STRAIGHT, ccw, cw) if (start - psi0) % TWO_PI <= math.pi else (STRAIGHT, cw, ccw)
    rows = int(g[SIDES]) + 64
    lo_p, hi_p, table = np.empty(rows), np.empty(rows), np.zeros((rows, 4))
    vis, rest = np.empty((3, 2)), np.empty((4, 2))
    stack, state = np.empty((search.STACK, 8)), np.empty(brent.STATE_SIZE)
    leg = np.int64(pieces.LEG)
    detour = np.int64(pieces.INFIMUM if infimum else pieces.POLYGON)
    curv_leg, curv_detour = curvatures(g, leg), curvatures(g, detour)
    have = False
    best, best_kind = 0.0, -1
    for kind in order:
        cap = best if have else hi
        if cap < start:
            continue
        nv, nr = layout.visible(psi0, omega, start, cap, vis, rest)
        if kind == STRAIGHT:
            if nv == 0:
                continue
            for p in range(nv):
                lo_p[p], hi_p[p] = vis[p, 0], vis[p, 1]
                table[p, 0], table[p, 1], table[p, 2] = qx, qy, 0.0
            status, r, _ = search.first_nonnegative(
                leg, lo_p, hi_p, nv, table, g, r_a, 1.0, qx, qy, curv_leg, a, search.T_LEG, stack, state
            )
        else:
            if nr == 0:
                continue
            sign = 1.0 if kind == ccw else -1.0
            dqy = qy if sign > 0 else -qy
            if infimum:
                count = layout.infimum_pieces(g, qx, dqy, rho0, rest, nr, lo_p, hi_p, table)
                slope, ts = 0.0, search.T_LEG
            else:
                count = layout.polygon_pieces(g, r_a, qx, dqy, rho0, sign, rest, nr, cap, lo_p, hi_p, table)
                slope, ts = g[POLY_AUX_SLOPE], search.T_POLYGON
            if count < 0:
                return FAILED, 0.0, -1
            if count == 0:
                continue
            status, r, _ = search.first_nonnegative(
                detour, lo_p, hi_p, count, table, g, r_a, sign, qx, dqy, curv_detour, slope, ts, stack, state
            )
        if status == FAILED:
            return FAILED, 0.0, -1
        if status == FOUND and (not have or r < best or (r == best and kind < best_kind)):
            have, best, best_kind = True, r, kind
    return (FOUND, best, best_kind) if have else (NONE, 0.0, -1)


@kernel
def solve(
    g: np.ndarray, r_a: float, qx: float, qy: float, rho0: float, mode: int, certified: bool
) -> tuple[int, float, int, int]:
    """The earliest engagement of a defender at (qx, qy) relative to an intruder now at radius r_a
    (intruder-aligned axes, rho0 = |q|, outside the sensing disc): (status, phi >= 0, kind, branch +1/-1).

    mode: `SAFE`, `EQ8_ONLY` or `INFIMUM`. certified: find each branch's Eq. (8) optimum by the certified
    search instead of the quartic's breaks (the reference the quartic path is tested against)."""
    if not reach_possible(g, r_a, qx, qy):
        return NONE, 0.0, -1, 0
    a = g[RHO_A]
    phi_lo = lowest_offset(g, r_a)
    cuts = np.empty(4)
    nb = -1 if certified else quartic.breaks(g, r_a, qx, qy, cuts)
    state = np.empty(brent.STATE_SIZE)
    stack = np.empty((search.STACK, 8))
    p8 = np.empty(2)
    found = np.zeros(2, dtype=np.bool_)
    one, one_hi = np.empty(1), np.empty(1)
    table = np.zeros((1, 4))
    leg = np.int64(pieces.LEG)
    curv_leg = curvatures(g, leg)
    for b in range(2):
        qyb = qy if b == 0 else -qy
        if nb >= 0:
            status, r = quartic.eq8_first(g, r_a, qx, qyb, phi_lo, cuts, nb, state)
        elif phi_lo <= math.pi:
            one[0], one_hi[0] = phi_lo, math.pi
            table[0, 0], table[0, 1], table[0, 2] = qx, qyb, 0.0
            status, r, _ = search.first_nonnegative(
                leg, one, one_hi, np.int64(1), table, g, r_a, 1.0, qx, qyb, curv_leg, a, search.T_LEG, stack, state
            )
        else:
            status, r = NONE, 0.0
        if status == FAILED:
            return FAILED, 0.0, -1, 0
        found[b], p8[b] = status == FOUND, r
    order = (1, 0) if (found[0] and found[1] and p8[1] < p8[0]) else (0, 1)
    have = False
    best, best_kind, best_branch = 0.0, -1, 0
    for b in order:
        if not found[b]:
            continue
        branch = 1 if b == 0 else -1
        qyb = qy if b == 0 else -qy
        phi8 = p8[b]
        cap = best if have else math.pi
        if phi8 > cap:
            continue
        if mode == EQ8_ONLY:
            status, r, kind = FOUND, phi8, EQ8
        elif math.cos(phi8 - math.atan2(qyb, qx)) * rho0 >= a:
            status, r, kind = FOUND, phi8, STRAIGHT  # a safe straight leg reaches phi_8: nothing safe is earlier
        else:
            status, r, kind = branch_first(g, r_a, qx, qyb, rho0, phi_lo, phi8, cap, mode == INFIMUM)
        if status == FAILED:
            return FAILED, 0.0, -1, 0
        if status == FOUND and (not have or r < best or (r == best and branch > 0)):
            have, best, best_kind, best_branch = True, r, kind, branch
    return (FOUND, best, best_kind, best_branch) if have else (NONE, 0.0, -1, 0)


@kernel
def solve_or_tie(
    g: np.ndarray, r_a: float, qx: float, qy: float, rho0: float, mode: int, certified: bool, shift: float
) -> tuple[int, float, int, int]:
    """`solve`; when nothing is feasible, a tie to rounding counts: solved again with the intruder ``shift``
    farther out on its ray (``shift`` = nu x `tolerances.tie_time`: that much more time for the defender,
    which stays where it is). Every engagement found without the second solve is unchanged, and a "not
    capturable" answer is still one kernel call."""
    status, phi, code, branch = solve(g, r_a, qx, qy, rho0, mode, certified)
    if status == NONE and shift > 0.0:
        qx_t = qx - shift
        return solve(g, r_a + shift, qx_t, qy, math.hypot(qx_t, qy), mode, certified)
    return status, phi, code, branch
