"""The executed plan of an answer (offset, kind, branch): its relative waypoints and its ground legs,
timed to end at tau (`build`: one kernel call per plan).

Legs: relative leg times, scaled to end at tau; boundaries stepped down with ``nextafter`` until each leg
after them lasts at least its scaled minimum time (a short leg near the disc never gets a rounded-short
duration, which would read as a speed above 1; the first leg, the longest, absorbs the rounding);
ground end points built backwards from the engagement point by each leg's own displacement (rounding
then lands on the first, long leg); velocities from the displacements. A row is (t0, t1, x0, y0, x1,
y1, vx, vy): the fields of `tdsim.model.engagement.Leg`.
"""

from __future__ import annotations

import math

import numpy as np

from tdsim.model.jit import kernel
from tdsim.model.solver import formulas, layout, solve
from tdsim.model.solver.formulas import TWO_PI
from tdsim.model.solver.game import A_S, BETA_RHO, HEADER, K_SQUARED, NU, RHO_A, SIDES, STEP

T0, T1, X0, Y0, X1, Y1, VX, VY = range(8)
"""Columns of a plan row."""


@kernel
def plan_tau(g: np.ndarray, r_a: float, phi: float) -> float:
    """tau(phi) of the plan (the surface radius with its square a product, as numpy's arrays round it)."""
    return (r_a - formulas.radius_by_product(g[BETA_RHO], g[K_SQUARED], phi)) / g[NU]


@kernel
def waypoints(g: np.ndarray, qx: float, qy: float, rho0: float, phi: float, kind: int) -> np.ndarray:
    """Relative waypoints (rows x, y) of the plan of ``kind`` to offset phi, in the frame of the branch
    whose defender is (qx, qy): the straight leg q -> rho_A u(phi), or the detour q -> V_j ... V_k -> W(u)
    -> rho_A u(phi) (the first edge, target before the tangent vertex, flown straight from q to W(u);
    W(u) left out when it coincides with the last vertex)."""
    a = g[RHO_A]
    if kind == solve.EQ8 or kind == solve.STRAIGHT:
        out = np.empty((2, 2))
        out[0, 0], out[0, 1], out[1, 0], out[1, 1] = qx, qy, a * math.cos(phi), a * math.sin(phi)
        return out
    sign = 1.0 if kind == solve.DETOUR_CCW else -1.0
    dqy = qy if sign > 0 else -qy  # the detour frame: the clockwise side reflected
    n, step = int(g[SIDES]), g[STEP]
    _found, j = layout.first_vertex(g, qx, dqy, rho0)  # found: the solve laid this detour out
    psi = sign * phi
    psi0 = math.atan2(dqy, qx)
    u = psi0 + (psi - psi0) % TWO_PI
    if u < j * step:
        k = j - 1
        count = 1
    else:
        k = max(j, math.floor(u / step))
        count = 1 + (k + 1 - j)
    out = np.empty((count + 2, 2))
    out[0, 0], out[0, 1] = qx, dqy
    for p in range(1, count):
        v = (j + p - 1) % n
        out[p, 0], out[p, 1] = g[HEADER + v], g[HEADER + n + v]
    rho = g[A_S] / math.cos(u - (k + 0.5) * step)
    wx, wy = rho * math.cos(psi), rho * math.sin(psi)
    dx, dy = wx - out[count - 1, 0], wy - out[count - 1, 1]
    if math.sqrt(dx * dx + dy * dy) > 1e-15 * a:  # relative to rho_A: W(u) on the last vertex
        out[count, 0], out[count, 1] = wx, wy
        count += 1
    out[count, 0], out[count, 1] = a * math.cos(psi), a * math.sin(psi)
    count += 1
    if sign < 0:
        for p in range(count):
            out[p, 1] = -out[p, 1]
    return out[:count]


@kernel
def legs(
    pts: np.ndarray, tau: float, nu: float, cos_t: float, sin_t: float, xa_x: float, xa_y: float, xd_x: float,
    xd_y: float,
) -> np.ndarray:  # fmt: skip
    """Rows of the legs through the relative waypoints ``pts`` (m, 2) from the defender at (xd_x, xd_y),
    for an intruder at (xa_x, xa_y) moving along -(cos_t, sin_t) at speed nu."""
    n = pts.shape[0] - 1
    times = np.empty(n)
    total = 0.0
    for i in range(n):
        times[i] = formulas.relative_leg_time(pts[i + 1, 0] - pts[i, 0], pts[i + 1, 1] - pts[i, 1], nu)
        total = total + times[i]  # left to right
    scale = tau / total if total > 0.0 else 0.0
    va_x, va_y = -nu * cos_t, -nu * sin_t
    ts = np.zeros(n + 1)
    ts[n] = tau
    for i in range(n - 1, 0, -1):
        need = times[i] * scale
        t_i = ts[i + 1] - need
        while ts[i + 1] - t_i < need:
            t_i = np.nextafter(t_i, -math.inf)
        ts[i] = t_i if t_i > 0.0 else 0.0
    off_x, off_y = np.empty(n), np.empty(n)  # ground offset of each leg's relative displacement
    for i in range(n):
        dx, dy = pts[i + 1, 0] - pts[i, 0], pts[i + 1, 1] - pts[i, 1]
        off_x[i], off_y[i] = cos_t * dx - sin_t * dy, sin_t * dx + cos_t * dy
    end_x, end_y = np.empty(n), np.empty(n)
    qx, qy = pts[n, 0], pts[n, 1]
    gx, gy = cos_t * qx - sin_t * qy, sin_t * qx + cos_t * qy  # x_A(tau) + R(theta_A) q
    end_x[n - 1], end_y[n - 1] = xa_x + va_x * tau + gx, xa_y + va_y * tau + gy
    for i in range(n - 1, 0, -1):
        dt_i = ts[i + 1] - ts[i]
        end_x[i - 1] = end_x[i] - off_x[i] - va_x * dt_i
        end_y[i - 1] = end_y[i] - off_y[i] - va_y * dt_i
    out = np.empty((n, 8))
    sx, sy = xd_x, xd_y
    for i in range(n):
        dt_i = ts[i + 1] - ts[i]
        if dt_i > 0.0:
            vx, vy = off_x[i] / dt_i + va_x, off_y[i] / dt_i + va_y
        else:
            vx, vy = 0.0, 0.0
        out[i, T0], out[i, T1], out[i, X0], out[i, Y0] = ts[i], ts[i + 1], sx, sy
        out[i, X1], out[i, Y1], out[i, VX], out[i, VY] = end_x[i], end_y[i], vx, vy
        sx, sy = end_x[i], end_y[i]
    return out


@kernel
def build(
    g: np.ndarray, r_a: float, cos_t: float, sin_t: float, xa_x: float, xa_y: float, xd_x: float, xd_y: float,
    qx: float, qy: float, rho0: float, phi: float, kind: int, branch: int, out: np.ndarray,
) -> tuple[float, int]:  # fmt: skip
    """The plan of `solve.solve`'s answer (phi, kind, branch): (tau, legs), the legs' rows written to the
    first rows of ``out`` (`plan_rows` of them at least); (tau, -1) if they do not fit. A kernel of its own,
    not part of the solve's: numba optimises every kernel with all it calls, so a kernel that solved and
    planned would compile the whole solve a second time (about 10 s more on a first run)."""
    qyb = qy if branch > 0 else -qy
    tau = plan_tau(g, r_a, phi)
    pts = waypoints(g, qx, qyb, rho0, phi, kind)
    if branch < 0:
        for p in range(pts.shape[0]):
            pts[p, 1] = -pts[p, 1]
    rows = legs(pts, tau, g[NU], cos_t, sin_t, xa_x, xa_y, xd_x, xd_y)
    n = rows.shape[0]
    if n > out.shape[0]:
        return tau, -1
    for i in range(n):
        for c in range(8):
            out[i, c] = rows[i, c]
    return tau, n


def plan_rows(g: np.ndarray) -> int:
    """Rows enough for any plan of the game: a detour passes fewer than SIDES + 2 vertices."""
    return int(g[SIDES]) + 8
