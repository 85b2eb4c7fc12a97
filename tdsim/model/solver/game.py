"""One game and planner as one float array: what every solver kernel reads (`game_array`).

The array is computed once per (game, planner) in Python (cached) from `surface.branch_constants` and
`detour.polygon`: the scalars first (the slots below), then the polygon's tables.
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
    """Everything the kernels need of one game and planner, as one read-only float array."""
    c = surface.branch_constants(params)
    poly = detour.polygon_for(c, cfg)
    head = np.zeros(HEADER)
    head[[R_LOW, R_HIGH, RHO_A, NU, LIPSCHITZ, ONE_MINUS_NU2, BETA_RHO, K_SQUARED]] = [
        c.r_low,
        c.r_high,
        c.rho_a,
        c.nu,
        c.lipschitz,
        c.one_minus_nu2,
        c.beta_rho,
        c.k_squared,
    ]
    head[[TAU_CURV, LEG_CURV, LINEAR_CURV]] = [c.tau_curvature, c.leg_curvature, c.linear_curvature]
    head[SIDES], head[STEP], head[A_S] = poly.n, poly.step, poly.a_s
    head[TAN_HALF_STEP] = math.tan(poly.step / 2.0)
    head[POLY_CURV0] = c.tau_curvature + poly.curv
    head[POLY_CURV1] = poly.curv_direct
    head[POLY_AUX_SLOPE] = 1.01 * poly.a_s / math.cos(poly.step / 2) ** 2
    head[BETA] = params.beta
    head[K] = params.target_radius + params.gamma * params.sensing_radius
    head[INF_CURV] = c.infimum_curvature
    head[ELLIPTIC_M] = c.nu * c.nu
    out = np.concatenate([head, poly.vx, poly.vy, poly.prefix, poly.edge_unit]).astype(float)
    out.setflags(write=False)
    return out
