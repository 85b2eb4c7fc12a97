"""The formulas every piece of the solver evaluates, as kernels on scalars.

* r'(phi) = beta rho_A cos(phi) + Q(phi), Q = sqrt(K^2 - (beta rho_A sin phi)^2), K = r_T + gamma rho_A
  (the surface, inverse of Eq. 4; `tdsim.model.surface` documents it and evaluates it on arrays);
* tau(phi) = (r_A - r'(phi)) / nu and its slope;
* the least time of a straight relative leg d in the intruder's co-moving frame,
  T = (s - nu d_x) / (1 - nu^2), s = sqrt(nu^2 d_x^2 + (1 - nu^2) |d|^2), with its gradient.

Squares in the search go through the C library's ``pow`` (`jit.libm_pow`, what Python's ``x ** 2``
calls); ``square='product'`` variants multiply, as numpy's ``x ** 2`` on arrays does: the plan's tau is
computed that way (the golden data pin both roundings).
"""

from __future__ import annotations

import math

from tdsim.model import geometry
from tdsim.model.jit import kernel, libm_pow

TWO_PI, HALF_PI = 2.0 * math.pi, 0.5 * math.pi


@kernel
def radius(beta_rho: float, k_squared: float, phi: float) -> float:
    """r'(phi), the square through ``pow``."""
    return beta_rho * math.cos(phi) + math.sqrt(k_squared - libm_pow(beta_rho * math.sin(phi), 2.0))


@kernel
def radius_by_product(beta_rho: float, k_squared: float, phi: float) -> float:
    """r'(phi), the square a product (numpy's rounding of ``x ** 2`` on arrays)."""
    bs = beta_rho * math.sin(phi)
    return beta_rho * math.cos(phi) + math.sqrt(k_squared - bs * bs)


@kernel
def tau_and_slope(beta_rho: float, k_squared: float, nu: float, r_a: float, phi: float) -> tuple[float, float]:
    """(tau(phi), tau'(phi)) with d r'/d phi = -beta rho_A sin(phi) (1 + beta rho_A cos(phi) / Q)."""
    c, s = math.cos(phi), math.sin(phi)
    bs = beta_rho * s
    q = math.sqrt(k_squared - libm_pow(bs, 2.0))
    rp, drp = beta_rho * c + q, -bs * (1.0 + beta_rho * c / q)
    return (r_a - rp) / nu, -drp / nu


# written once, in geometry (the public closed form); the kernel is that function compiled
relative_leg_time = kernel(geometry.relative_leg_time)


@kernel
def leg_terms(dx: float, dy: float, nu: float, kk: float) -> tuple[float, float, float, float, float]:
    """(T, s, |d|^2, dT/dx, dT/dy) of a relative leg, unrationalised; the gradient is zero where s = 0.

    kk = 1 - nu^2; dT/dx = (dx / s - nu) / kk, dT/dy = dy / s (since nu^2 + kk = 1)."""
    ndx = nu * dx
    d2 = dx * dx + dy * dy
    s = math.sqrt(ndx * ndx + kk * d2)
    t = (s - ndx) / kk
    if s > 0.0:
        return t, s, d2, (dx / s - nu) / kk, dy / s
    return t, s, d2, 0.0, 0.0
