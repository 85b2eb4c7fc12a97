"""Sensing-safe detours around the intruder's sensing disc, and their polygon plans.

In the intruder's co-moving frame the sensing disc |q| <= rho_A stands still. A surface point
rho_A u(phi) that the defender at q0 cannot see directly (q0 . q1 < rho_A^2, i.e. outside the
visible arc |phi - psi0| <= omega, cos(omega) = rho_A / |q0|) is reached by a detour:

* the infimum: a tangent leg and a slide along the circle (on the sensing boundary, never
  flown; `solver.pieces.INFIMUM`);
* the executed plan: a circumscribed polygon of straight relative legs just outside the disc,
  vertices on a fixed grid of ``detour_sides`` directions, inradius rho_A (1 + ``detour_margin``),
  entered at the polygon's tangent vertex from q0 and left by a radial drop onto the circle
  (`solver.pieces.POLYGON` is its time). Straight relative legs are straight ground legs at
  constant velocity, so every later sensing check stays a quadratic root.

This module holds the planner's configuration and the polygon (cached per game and configuration);
the layout of the detour's pieces and the plan's waypoints are `tdsim.model.solver.layout` and
`tdsim.model.solver.plan`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from tdsim.model.solver import formulas

HOPELESS_MARGIN = 1e-9
"""A detour side is skipped only if its fastest vertex time beats tau by this much times rho_A (in
the defender's time, speed 1): far above rounding, so the search it saves could not have found a
point either."""


@dataclass(frozen=True, slots=True)
class PlannerConfig:
    """How detours are executed.

    detour_sides: directions of the polygon grid around the sensing disc (even, >= 16).
    detour_margin: relative clearance of the polygon's edges outside the disc.
    """

    detour_sides: int = 256
    detour_margin: float = 1e-6

    def __post_init__(self) -> None:
        if self.detour_sides < 16 or self.detour_sides % 2:
            raise ValueError(f"detour_sides={self.detour_sides!r}: must be an even integer >= 16")
        if not 0.0 < self.detour_margin < 1e-2:
            raise ValueError(f"detour_margin={self.detour_margin!r}: must satisfy 0 < margin < 1e-2")


DEFAULT_PLANNER = PlannerConfig()


# --------------------------------------------------------------------------------------
# polygon grid around the disc (cached per (rho_A, nu, sides, margin))
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Polygon:
    """The circumscribed polygon: vertex k at angle k step, radius a_s / cos(step / 2); edge k is V_k -> V_k+1."""

    n: int
    step: float
    a_s: float  # the inradius rho_A (1 + margin)
    vx: np.ndarray
    vy: np.ndarray
    prefix: np.ndarray  # prefix sums of ccw edge times over 3n edges
    edge_unit: np.ndarray  # time per unit length along edge k (V_k -> V_k+1)
    curv: float  # bound on |T''| of the edge-and-drop path on one edge (`solver.pieces.POLYGON`)
    curv_direct: float  # |W'|^2 / k^1.5: the 1/|d| part for the first (direct) edge


@lru_cache(maxsize=64)
def polygon(a: float, nu: float, n: int, margin: float) -> Polygon:
    """The polygon around the disc of radius a, with its edge times and curvature bounds."""
    step = formulas.TWO_PI / n
    a_s = a * (1.0 + margin)
    rho_v = a_s / math.cos(step / 2.0)
    ang = np.arange(n) * step
    vx, vy = rho_v * np.cos(ang), rho_v * np.sin(ang)
    ex = np.roll(vx, -1) - vx
    ey = np.roll(vy, -1) - vy
    k = 1.0 - nu * nu
    edge = np.array([formulas.leg_terms(x, y, nu, k)[0] for x, y in zip(ex.tolist(), ey.tolist(), strict=True)])
    prefix = np.concatenate([[0.0], np.cumsum(np.tile(edge, 3))])
    edge_len = 2.0 * a_s * math.tan(step / 2.0)
    edge_unit = edge / edge_len
    # curvature bounds of the edge-and-drop path (x = u - m in [-step/2, step/2]):
    sec, tan = 1.0 / math.cos(step / 2.0), math.tan(step / 2.0)
    g0 = (nu + 1.0) / k
    g1 = (nu + nu * nu / math.sqrt(k)) / k
    g2 = (nu + nu * nu / math.sqrt(k) + nu**4 / k**1.5) / k
    rho2 = a_s * (sec * tan * tan + sec**3)
    t2 = rho2 * g0 + 2.0 * a_s * sec * tan * g1 + (a_s * sec - a) * g2
    t1_edge = float(np.max(edge_unit)) * 2.0 * a_s * tan * sec * sec
    w1 = a_s * sec * sec
    w2 = a_s * (sec**3 * (1.0 + tan * tan) + sec + 2.0 * sec * tan)
    t1_direct = w2 / (1.0 - nu)
    curv = t2 + max(t1_edge, t1_direct)
    return Polygon(n, step, a_s, vx, vy, prefix, edge_unit, curv, w1 * w1 / k**1.5)
