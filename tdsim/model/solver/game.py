"""One game and planner as one float array: what every solver kernel reads (`game_array`).

The array is computed once per (game, planner) in Python (cached): the scalars first (the slots below:
the surface's radial range and shape, the certified search's Lipschitz and curvature bounds, the
polygon's layout), then the polygon's tables (`detour.polygon`).
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from tdsim.model import detour, surface
from tdsim.model.detour import PlannerConfig
from tdsim.model.params import GameParams

R_LOW, R_HIGH, RHO_A, NU, LIPSCHITZ, ONE_MINUS_NU2, BETA_RHO, K_SQUARED = range(8)
TAU_CURV, LEG_CURV, LINEAR_CURV, SIDES, STEP, A_S, TAN_HALF_STEP, POLY_CURV0, POLY_CURV1, POLY_AUX_SLOPE = range(8, 18)
BETA, K, INF_CURV, ELLIPTIC_M = range(18, 22)
HEADER = 24
"""Slots before the tables: vertex x (n), vertex y (n), prefix sums of edge times (3n + 1), time per unit
length of each edge (n)."""


@lru_cache(maxsize=64)
def game_array(params: GameParams, cfg: PlannerConfig) -> np.ndarray:
    """Everything the kernels need of one game and planner, as one read-only float array.

    The curvature slots bound |f''| of tau(phi) minus a reach time, for the second-order certificate of
    `search.first_nonnegative`: TAU_CURV |tau''| (`surface.tau_curvature`), LEG_CURV rho_A^2 / (1 - nu^2)^1.5
    (the 1/|d| part of a straight leg's curvature to a u(phi)), LINEAR_CURV rho_A / (1 - nu) (its
    distance-free part), INF_CURV the tangent-and-arc infimum's.
    """
    lo, hi = params.surface_radial_range
    a, nu = params.sensing_radius, params.speed_ratio
    k = 1.0 - nu * nu
    c_tau = surface.tau_curvature(params)
    poly = detour.polygon(a, nu, cfg.detour_sides, cfg.detour_margin)
    head = np.zeros(HEADER)
    head[R_LOW], head[R_HIGH], head[RHO_A], head[NU] = lo, hi, a, nu
    head[LIPSCHITZ], head[ONE_MINUS_NU2] = surface.lipschitz(params), k
    head[BETA_RHO], head[K_SQUARED] = surface.shape_terms(params)
    head[TAU_CURV], head[LEG_CURV], head[LINEAR_CURV] = c_tau, a * a / k**1.5, a / (1.0 - nu)
    head[SIDES], head[STEP], head[A_S] = poly.n, poly.step, poly.a_s
    head[TAN_HALF_STEP] = math.tan(poly.step / 2.0)
    head[POLY_CURV0] = c_tau + poly.curv
    head[POLY_CURV1] = poly.curv_direct
    head[POLY_AUX_SLOPE] = 1.01 * poly.a_s / math.cos(poly.step / 2) ** 2
    head[BETA] = params.beta
    head[K] = params.target_radius + params.gamma * params.sensing_radius
    head[INF_CURV] = c_tau + a * (nu * nu / math.sqrt(k) + nu) / k
    head[ELLIPTIC_M] = nu * nu
    out = np.concatenate([head, poly.vx, poly.vy, poly.prefix, poly.edge_unit]).astype(float)
    out.setflags(write=False)
    return out
