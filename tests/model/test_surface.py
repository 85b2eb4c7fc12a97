"""The engagement surface r'(phi) and its bounds (tdsim.model.surface), as the solver's game array holds them.

References are independent: r' as the positive root of the Eq. (4) quadratic solved by
numpy.roots, Eq. (4) itself in its sin^2(phi/2) form, derivatives by finite differences.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings

from tdsim.model import geometry as geo
from tdsim.model import surface
from tdsim.model.detour import DEFAULT_PLANNER
from tdsim.model.params import PAPER_PARAMS, GameParams
from tdsim.model.solver import formulas, game
from tests.support.strategies import admissible_params, angles


def coeffs(p: GameParams) -> tuple[float, float, float]:
    """(beta rho_A, K = r_T + gamma rho_A, rho_A) from the Apollonius coefficients of Eq. (3)."""
    nu, a = p.speed_ratio, p.sensing_radius
    alpha = 1.0 / (1.0 - nu * nu)
    return nu * nu * alpha * a, p.target_radius + nu * alpha * a, a


def radius_by_formula(p: GameParams, phi: np.ndarray) -> np.ndarray:
    """The same root by the quadratic formula, b + sqrt(b^2 - beta^2 rho_A^2 + K^2), b = beta rho_A cos(phi)."""
    ba, k, _ = coeffs(p)
    b = ba * np.cos(phi)
    return b + np.sqrt(b * b - ba * ba + k * k)


def radius_by_roots(p: GameParams, phi: float) -> float:
    """Positive root of r^2 - 2 beta rho_A cos(phi) r + beta^2 rho_A^2 - K^2 = 0 (numpy.roots)."""
    ba, k, _ = coeffs(p)
    roots = np.roots([1.0, -2.0 * ba * math.cos(phi), ba * ba - k * k])
    return float(max(roots.real))


@given(admissible_params(), angles())
@settings(max_examples=200, deadline=None)
def test_radius_is_the_positive_root_of_eq4(p: GameParams, phi: float) -> None:
    ba, k, _a = coeffs(p)
    terms = surface.shape_terms(p)
    r = float(surface.radius(*terms, phi))
    assert r == pytest.approx(radius_by_roots(p, phi), rel=1e-12)
    # Eq. (4): sin^2(phi/2) = (K^2 - (r - beta rho_A)^2) / (4 beta rho_A r)
    assert math.sin(phi / 2.0) ** 2 == pytest.approx((k * k - (r - ba) ** 2) / (4.0 * ba * r), abs=1e-10)
    # the scalar (math) and vector (numpy) evaluations of the one formula agree to rounding
    assert surface.radius(*terms, phi, math) == pytest.approx(r, rel=4e-16)
    assert float(surface.radius(*terms, np.array([phi]))[0]) == pytest.approx(r, rel=4e-16)


@given(admissible_params(), angles())
@settings(max_examples=200, deadline=None)
def test_slope_matches_finite_difference(p: GameParams, phi: float) -> None:
    terms = surface.shape_terms(p)
    h = 1e-6
    fd = (radius_by_roots(p, phi + h) - radius_by_roots(p, phi - h)) / (2.0 * h)
    for xp in (math, np):
        value, slope = surface.radius_and_slope(*terms, phi, xp)
        assert value == surface.radius(*terms, phi, xp)  # the same operations: bit-identical
        assert float(slope) == pytest.approx(fd, abs=1e-7 * (1.0 + abs(fd)))


@given(admissible_params())
@settings(max_examples=50, deadline=None)
def test_geometry_evaluates_the_one_formula(p: GameParams) -> None:
    phi = np.linspace(-math.pi, math.pi, 101)
    terms = surface.shape_terms(p)
    assert np.array_equal(geo.surface_radius(p, phi), surface.radius(*terms, phi))
    r_a, nu = p.spawn_radius, p.speed_ratio
    assert np.array_equal(geo.surface_tau(p, r_a, phi), (r_a - surface.radius(*terms, phi)) / nu)
    # the solver's scalar kernels: the same formula, the square through pow (Python's float ** 2) or a
    # product (numpy's arrays)
    for x in phi.tolist():
        assert formulas.radius(*terms, x) == surface.radius(*terms, x, math)
        assert formulas.radius_by_product(*terms, x) == surface.radius(*terms, np.array([x]))[0]
        tau, slope = formulas.tau_and_slope(*terms, nu, r_a, x)
        assert tau == (r_a - surface.radius(*terms, x, math)) / nu
        assert slope == -surface.radius_and_slope(*terms, x, math)[1] / nu


@given(admissible_params())
@settings(max_examples=30, deadline=None)
def test_game_constants(p: GameParams) -> None:
    g = game.game_array(p, DEFAULT_PLANNER)
    ba, k, a = coeffs(p)
    nu = p.speed_ratio
    assert (g[game.R_LOW], g[game.R_HIGH]) == p.surface_radial_range
    assert g[game.RHO_A] == a and g[game.NU] == nu
    assert g[game.BETA_RHO] == pytest.approx(ba, rel=1e-15)
    assert g[game.K_SQUARED] == pytest.approx(k * k, rel=1e-15)
    assert g[game.ONE_MINUS_NU2] == 1.0 - nu * nu
    assert g[game.LIPSCHITZ] == surface.lipschitz(p)
    # the surface's ends: r'(0) = r_high, r'(pi) = r_low
    assert radius_by_roots(p, 0.0) == pytest.approx(g[game.R_HIGH], rel=1e-12)
    assert radius_by_roots(p, math.pi) == pytest.approx(g[game.R_LOW], rel=1e-12)
    # the bounds bound what they claim, measured on an independent fine sample
    phi = np.linspace(0.0, math.pi, 2001)
    r = radius_by_formula(p, phi)
    h = phi[1] - phi[0]
    d1 = np.gradient(r, h)
    d2 = np.diff(r, 2) / (h * h)
    assert np.max(np.abs(d1)) / nu <= g[game.LIPSCHITZ]
    assert np.max(np.abs(d2)) / nu <= g[game.TAU_CURV] * (1.0 + 1e-6)
    assert g[game.INF_CURV] >= g[game.TAU_CURV] == surface.tau_curvature(p)


def test_paper_surface_ends() -> None:
    terms = surface.shape_terms(PAPER_PARAMS)
    assert float(surface.radius(*terms, 0.0)) == pytest.approx(7.0, rel=1e-15)
    assert float(surface.radius(*terms, math.pi, math)) == pytest.approx(4.0 + 3.0 / 7.0, rel=1e-15)
