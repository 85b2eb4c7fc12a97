"""Where each reach kind applies on a branch: the visible offsets and the detours' pieces.

In the intruder's co-moving frame the sensing disc |q| <= rho_A stands still. A surface point
rho_A u(phi) that the defender at q0 sees directly (q0 . q1 >= rho_A^2: inside the visible arc
|phi - psi0| <= omega, cos(omega) = rho_A / |q0|) is reached by a straight leg; the others by a detour
on either side (`tdsim.model.detour` describes the polygon). Angles here are in a branch's detour
frame: the clockwise detour is the counter-clockwise one of the defender reflected across the
intruder's line. Every function fills caller-owned arrays and returns a count.
"""

from __future__ import annotations

import math

import numpy as np

from tdsim.model.detour import HOPELESS_MARGIN
from tdsim.model.jit import kernel
from tdsim.model.solver import elliptic, formulas
from tdsim.model.solver.formulas import HALF_PI, TWO_PI
from tdsim.model.solver.game import A_S, BETA_RHO, ELLIPTIC_M, HEADER, K_SQUARED, NU, RHO_A, SIDES, STEP


@kernel
def visible(psi0: float, omega: float, lo: float, hi: float, vis: np.ndarray, rest: np.ndarray) -> tuple[int, int]:
    """Split [lo, hi] into the parts inside (vis) and outside (rest) the arc |psi - psi0| <= omega (mod 2 pi):
    rows (start, end), sorted; returns their counts."""
    nv = 0
    for s in (-TWO_PI, 0.0, TWO_PI):
        a0, a1 = max(lo, psi0 - omega + s), min(hi, psi0 + omega + s)
        if a0 <= a1:
            vis[nv, 0], vis[nv, 1] = a0, a1
            nv += 1
    for p in range(1, nv):  # sort by (start, end): at most three rows
        q = p
        while q > 0 and (vis[q, 0] < vis[q - 1, 0] or (vis[q, 0] == vis[q - 1, 0] and vis[q, 1] < vis[q - 1, 1])):
            t0, t1 = vis[q, 0], vis[q, 1]
            vis[q, 0], vis[q, 1] = vis[q - 1, 0], vis[q - 1, 1]
            vis[q - 1, 0], vis[q - 1, 1] = t0, t1
            q -= 1
    nr = 0
    cur = lo
    for p in range(nv):
        a0, a1 = vis[p, 0], vis[p, 1]
        if a0 > cur:
            rest[nr, 0], rest[nr, 1] = cur, a0
            nr += 1
        cur = max(cur, a1)
    if cur < hi:
        rest[nr, 0], rest[nr, 1] = cur, hi
        nr += 1
    return nv, nr


@kernel
def segment_clearance(px: float, py: float, qx: float, qy: float) -> float:
    """Least distance from the origin to the segment p-q."""
    dx, dy = qx - px, qy - py
    d2 = dx * dx + dy * dy
    if d2 == 0.0:
        return math.sqrt(px * px + py * py)
    s = min(1.0, max(0.0, -(px * dx + py * dy) / d2))
    x, y = px + s * dx, py + s * dy
    return math.sqrt(x * x + y * y)


@kernel
def first_vertex(g: np.ndarray, qx: float, qy: float, rho0: float) -> tuple[bool, int]:
    """(found, j): the polygon vertex the counter-clockwise detour flies to first (its tangent vertex from q)."""
    n = int(g[SIDES])
    step, a_s, a = g[STEP], g[A_S], g[RHO_A]
    psi0 = math.atan2(qy, qx)
    omega_s = math.acos(min(1.0, a_s / rho0))
    j = int(np.rint((psi0 + omega_s) / step))  # Python's round: half to even
    for jj in (j, j - 1, j - 2, j - 3):
        k = jj % n
        if segment_clearance(qx, qy, g[HEADER + k], g[HEADER + n + k]) > a:
            return True, jj
    return False, 0


@kernel
def polygon_pieces(
    g: np.ndarray,
    r_a: float,
    qx: float,
    qy: float,
    rho0: float,
    sign: float,
    rest: np.ndarray,
    nr: int,
    hi: float,
    lo_out: np.ndarray,
    hi_out: np.ndarray,
    table: np.ndarray,
) -> int:
    """The polygon detour's pieces (one edge each) over the offsets ``rest`` (nr rows), on the side ``sign``
    (q: the defender in that side's frame), sorted by start, with their table rows for `pieces.POLYGON`
    (mid-angle, time per unit length, constant, direct); returns their count, 0 for none, -1 when a
    table would overflow. A side whose nearest vertex cannot be reached by tau(hi) (by `HOPELESS_MARGIN`)
    has no feasible piece and is skipped."""
    n = int(g[SIDES])
    step = g[STEP]
    prefix0 = HEADER + 2 * n
    edge0 = HEADER + 5 * n + 1
    psi0 = math.atan2(qy, qx)
    found, j = first_vertex(g, qx, qy, rho0)
    if not found:
        return 0
    kj = j % n
    base = formulas.relative_leg_time(g[HEADER + kj] - qx, g[HEADER + n + kj] - qy, g[NU])
    psi_j = j * step
    b0 = j % n
    p_b0 = g[prefix0 + b0]
    count = 0
    any_direct = False
    min_k = 0
    have_k = False
    ks = np.empty(table.shape[0], dtype=np.int64)
    for r in range(nr):
        a0, a1 = rest[r, 0], rest[r, 1]
        # target angle psi = sign*phi in the detour frame, unwrapped past the detour's start
        if sign > 0:
            pa, pb = sign * a0, sign * a1
        else:
            pa, pb = sign * a1, sign * a0
        ua = psi0 + (pa - psi0) % TWO_PI
        ub = ua + (pb - pa)  # no wrap inside an invisible interval
        off = ua - pa  # u = psi + off
        first = ua < psi_j  # the first edge, flown straight from q
        k_lo = max(j, math.floor(ua / step))
        k_hi = max(j, math.floor(ub / step)) if ub >= psi_j else k_lo - 1
        for kk in range(k_lo - 1 if first else k_lo, k_hi + 1):
            if first and kk == k_lo - 1:
                u0, u1, edge, direct = ua, min(ub, psi_j), j - 1, True
            else:
                u0, u1, edge, direct = max(ua, kk * step), min(ub, (kk + 1) * step), kk, False
                if not u1 >= u0:
                    continue
            if count >= table.shape[0]:
                return -1
            any_direct = any_direct or direct
            min_k = edge if not have_k else min(min_k, edge)
            have_k = True
            if sign > 0:
                lo_out[count], hi_out[count] = u0 - off, u1 - off
            else:
                lo_out[count], hi_out[count] = -(u1 - off), -(u0 - off)
            ks[count] = edge
            table[count, 3] = 1.0 if direct else 0.0
            count += 1
    if count and not any_direct:
        # every path first flies to a vertex at least min_k away, and tau(phi) <= tau(hi) (tau grows
        # with phi): when even that cannot be met, no piece can be (the far side, mostly)
        idx = b0 + max(min_k - j, 0)
        if idx >= 3 * n + 1:
            return -1
        min_const = base + (g[prefix0 + idx] - p_b0)
        if min_const > (r_a - formulas.radius(g[BETA_RHO], g[K_SQUARED], hi)) / g[NU] + HOPELESS_MARGIN * g[RHO_A]:
            return 0
    for p in range(1, count):  # stable insertion sort by start
        q = p
        while q > 0 and lo_out[q] < lo_out[q - 1]:
            lo_out[q], lo_out[q - 1] = lo_out[q - 1], lo_out[q]
            hi_out[q], hi_out[q - 1] = hi_out[q - 1], hi_out[q]
            ks[q], ks[q - 1] = ks[q - 1], ks[q]
            table[q, 3], table[q - 1, 3] = table[q - 1, 3], table[q, 3]
            q -= 1
    for p in range(count):
        kk = ks[p]
        table[p, 0] = (kk + 0.5) * step
        table[p, 1] = g[edge0 + kk % n]
        if table[p, 3] != 0.0:
            table[p, 2] = 0.0
        else:
            idx = b0 + max(kk - j, 0)
            if idx >= 3 * n + 1:
                return -1
            table[p, 2] = base + (g[prefix0 + idx] - p_b0)
    return count


@kernel
def infimum_pieces(
    g: np.ndarray, qx: float, qy: float, rho0: float, rest: np.ndarray, nr: int,
    lo_out: np.ndarray, hi_out: np.ndarray, table: np.ndarray,
) -> int:  # fmt: skip
    """The tangent-and-arc infimum's pieces over the offsets ``rest`` on one side (q in its frame), with
    their table rows for `pieces.INFIMUM`; returns their count."""
    a = g[RHO_A]
    psi0 = math.atan2(qy, qx)
    omega = math.acos(min(1.0, a / rho0))
    pt = psi0 + omega
    base = formulas.relative_leg_time(a * math.cos(pt) - qx, a * math.sin(pt) - qy, g[NU])
    e_t = elliptic.ellipeinc(pt + HALF_PI, g[ELLIPTIC_M])
    for p in range(nr):
        lo_out[p], hi_out[p] = rest[p, 0], rest[p, 1]
        table[p, 0], table[p, 1], table[p, 2], table[p, 3] = psi0, e_t, base, math.cos(pt)
    return nr
