"""The engagement surface r'(phi) (inverse of Eq. 4) and the bounds of its derivatives.

This module is the one place where the surface radius is written out:

    r'(phi) = beta rho_A cos(phi) + Q(phi),   Q(phi) = sqrt((r_T + gamma rho_A)^2 - beta^2 rho_A^2 sin^2(phi)),
    d r'/d phi = -beta rho_A sin(phi) (1 + beta rho_A cos(phi) / Q(phi)),

with the Lipschitz and curvature bounds of the certified search (`lipschitz`, `tau_curvature`;
`tdsim.model.solver.game` holds them with the game's other constants). These are the array
evaluations (`geometry.surface_radius`, the bounds, the figures); the solver's kernels evaluate the
same formulas on scalars in `tdsim.model.solver.formulas`.

`radius` and `radius_and_slope` take the numeric module ``xp`` (``math`` for one Python float,
``numpy`` for arrays). Python's ``float ** 2`` calls the C library's ``pow`` (within an ulp of the
product, not always equal to it), while numpy squares arrays by multiplication; the solver's kernels
use either rounding where the golden data pin it (`solver.formulas`).

Layer: imports only `params` (geometry imports this module, not the other way round).
"""

from __future__ import annotations

import math
from functools import lru_cache
from types import ModuleType
from typing import TypeVar, cast

import numpy as np

from tdsim.model.params import GameParams

FloatOrArray = TypeVar("FloatOrArray", float, np.ndarray)
"""Closed forms that accept a float or a numpy array return the same kind."""


def shape_terms(params: GameParams) -> tuple[float, float]:
    """(beta rho_A, (r_T + gamma rho_A)^2): the two numbers r'(phi) depends on.

    K^2 is the correctly rounded product k * k for every path (the solver's scalar path used
    ``k ** 2``, the C library's pow, before the solver was split; the two agree on every
    parameter set of the golden set and the harness, and differ in the last bit for about one
    k in 1200).
    """
    a = params.sensing_radius
    k = params.target_radius + params.gamma * a
    return params.beta * a, k * k


def radius(beta_rho: float, k_squared: float, phi: FloatOrArray, xp: ModuleType = np) -> FloatOrArray:
    """r'(phi) = beta rho_A cos(phi) + sqrt(K^2 - (beta rho_A sin(phi))^2), K = r_T + gamma rho_A.

    The positive root of r'^2 - 2 beta rho_A cos(phi) r' + beta^2 rho_A^2 - K^2 = 0 (Eq. 4 with
    2 sin^2(phi/2) = 1 - cos(phi)); strictly decreasing in |phi| on [0, pi]. ``xp`` is ``math``
    (phi a float) or ``numpy`` (phi a float or an array).
    """
    return cast(FloatOrArray, beta_rho * xp.cos(phi) + xp.sqrt(k_squared - (beta_rho * xp.sin(phi)) ** 2))


def radius_and_slope(
    beta_rho: float, k_squared: float, phi: FloatOrArray, xp: ModuleType = np
) -> tuple[FloatOrArray, FloatOrArray]:
    """(r'(phi), d r'/d phi) with d r'/d phi = -beta rho_A sin(phi) (1 + beta rho_A cos(phi) / Q).

    Same operations, in the same order, as `radius` for the value.
    """
    c, s = xp.cos(phi), xp.sin(phi)
    bs = beta_rho * s
    q = xp.sqrt(k_squared - bs**2)
    return beta_rho * c + q, -bs * (1.0 + beta_rho * c / q)


@lru_cache(maxsize=256)
def tau_curvature(params: GameParams) -> float:
    """|tau''(phi)| = |d^2 r'/d phi^2| / nu over [0, pi], estimated with a 25% margin.

    Not a proof: the closed-form d r'/d phi is differenced on 8001 points and the maximum
    enlarged by 25%. The function is smooth and slowly varying on that scale (its third
    derivative is bounded by the same constants), so the margin dwarfs the sampling error;
    a closed-form bound would make the second-order certificate of the solver fully rigorous.
    """
    phi = np.linspace(0.0, math.pi, 8001)
    d1 = radius_and_slope(*shape_terms(params), phi)[1]
    d2 = np.gradient(d1, phi)
    return 1.25 * float(np.max(np.abs(d2))) / params.speed_ratio


def lipschitz(params: GameParams) -> float:
    """Lipschitz bound in phi of tau(phi) - T(phi) for every reach time T of the solver: |f'| <= |tau'| + |T'|,
    |d r'/d phi| <= beta rho_A (1 + beta rho_A / Q_min), |T'| <= rho_A / (1 - nu)."""
    a, be, nu = params.sensing_radius, params.beta, params.speed_ratio
    big_k = params.target_radius + params.gamma * a
    qmin = math.sqrt(big_k * big_k - (be * a) ** 2)
    return (be * a / nu) * (1.0 + be * a / qmin) + a / (1.0 - nu)
