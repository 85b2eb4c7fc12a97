"""tau(phi) minus a reach time, per piece: the functions f(phi) = tau(phi) - T(phi) the search walks.

For one branch of the surface (phi >= 0; the lower branch is the upper one with the defender reflected
across the intruder's line) a reach kind says how the defender gets to the surface point rho_A u(phi)
of the intruder's co-moving frame, and T(phi) is the least time it needs that way; the point is
feasible iff f(phi) >= 0. `evaluate` returns (f, f', aux) of one function code on one piece (a row of
a table), aux being the distance that bounds f'' (`search`):

* `MARGIN`: Eq. (8)'s margin, tau minus the straight leg from the defender (the sign walk's function);
* `LEG`: tau minus (constant + a straight relative leg from the table row's point);
* `POLYGON`: tau minus the executed detour: polygon edges from the tangent vertex, then a radial drop
  onto the circle (row: edge mid-angle, time per unit length, constant, direct flag; on the first
  edge, ``direct``, the path is q0 -> W(u) -> q1);
* `INFIMUM`: tau minus (tangent leg + the slide along the circle), the infimum, never flown (row: the
  defender's angle psi0, E(pt + pi/2 | nu^2) at the tangent angle pt, the tangent leg's time, cos pt).
"""

from __future__ import annotations

import math

import numpy as np

from tdsim.model.jit import kernel
from tdsim.model.solver import formulas
from tdsim.model.solver.elliptic import ellipeinc
from tdsim.model.solver.formulas import HALF_PI, TWO_PI
from tdsim.model.solver.game import A_S, BETA_RHO, ELLIPTIC_M, K_SQUARED, NU, ONE_MINUS_NU2, RHO_A, TAN_HALF_STEP

Code = int | np.int64
"""A function, piece or count argument: passed as np.int64 inside kernels where a literal would make numba
compile one specialisation per value (one signature per kernel, `tdsim.model.jit`)."""

MARGIN, LEG, POLYGON, INFIMUM = 0, 1, 2, 3
"""Function codes (integers, so that one compiled kernel serves them all)."""


@kernel
def evaluate(
    fn: Code, x: float, i: Code, table: np.ndarray, g: np.ndarray, r_a: float, sign: float, qx: float, qy: float
) -> tuple[float, float, float]:
    """(f, f', aux) of function ``fn`` at offset x on piece i (table row i); MARGIN returns (margin, 0, 0).

    (qx, qy): the defender in the branch's (detour) frame; sign: +1, or -1 for the clockwise detour."""
    a, nu, kk = g[RHO_A], g[NU], g[ONE_MINUS_NU2]
    if fn == MARGIN:
        leg = formulas.relative_leg_time(a * math.cos(x) - qx, a * math.sin(x) - qy, nu)
        return (r_a - formulas.radius(g[BETA_RHO], g[K_SQUARED], x)) / nu - leg, 0.0, 0.0
    tau, dtau = formulas.tau_and_slope(g[BETA_RHO], g[K_SQUARED], nu, r_a, x)
    if fn == LEG:
        psi = sign * x
        cs, sn = math.cos(psi), math.sin(psi)
        dx, dy = a * cs - table[i, 0], a * sn - table[i, 1]
        t, _s, d2, gx, gy = formulas.leg_terms(dx, dy, nu, kk)
        der = dtau - sign * (gx * (-a * sn) + gy * (a * cs))
        return tau - (table[i, 2] + t), der, math.sqrt(d2)
    if fn == INFIMUM:
        # the slide from the tangent angle pt to u: a / kk (E(u + pi/2 | m) - E(pt + pi/2 | m) + nu (cos pt - cos u))
        m = g[ELLIPTIC_M]
        psi0 = table[i, 0]
        u = psi0 + (sign * x - psi0) % TWO_PI
        cu = math.cos(u)
        arc = a / kk * (ellipeinc(u + HALF_PI, m) - table[i, 1] + nu * (table[i, 3] - cu))
        inv_s = (math.sqrt(1.0 - m * cu * cu) + nu * math.sin(u)) / kk
        return tau - (table[i, 2] + arc), dtau - sign * a * inv_s, math.inf
    # POLYGON: W(u) = rho(u) u(u) on the edge (rho = a_s / cos(u - mid)), then the radial drop (rho - a) g(u)
    a_s = g[A_S]
    u = sign * x
    xm = u - table[i, 0]
    cm = math.cos(xm)
    tm = math.tan(xm)
    rho = a_s / cm
    drho = rho * tm
    cu, su = math.cos(u), math.sin(u)
    h = math.sqrt(nu * nu * cu * cu + kk)
    gg = (nu * cu + h) / kk
    dg = (-nu * su - nu * nu * su * cu / h) / kk
    t2, dt2 = (rho - a) * gg, drho * gg + (rho - a) * dg
    aux = math.inf
    if table[i, 3] != 0.0:
        dx, dy = rho * cu - qx, rho * su - qy
        t1, _s, d2, gx, gy = formulas.leg_terms(dx, dy, nu, kk)
        dt1 = gx * (drho * cu - rho * su) + gy * (drho * su + rho * cu)
        aux = math.sqrt(d2)
    else:
        tel = table[i, 1]
        t1 = tel * a_s * (tm + g[TAN_HALF_STEP])
        dt1 = tel * a_s / (cm * cm)
    return tau - (table[i, 2] + t1 + t2), dtau - sign * (dt1 + dt2), aux
