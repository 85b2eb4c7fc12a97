"""Certified search for the first point where a piecewise-smooth function becomes >= 0.

The solver must return the *earliest* feasible engagement, so a root finder that returns "a" root is
not enough. `first_nonnegative` works on pieces where f (a function code of `pieces.evaluate`) is
smooth, with two certificates that need no sample to "decide":

* first order (Lipschitz L): on [x0, x1] with f(x0), f(x1) < 0, f < 0 throughout when
  |f(x0)| + |f(x1)| > L (x1 - x0);
* second order (|f''| <= K on the interval): f(x0 + t) <= f(x0) + f'(x0) t + K t^2/2 from the left
  end and likewise from the right, which proves an interval root-free even next to a root; and if
  f' > K h at both ends of a bracket of half-width h, f is strictly increasing on it, so its sign
  change is the only root and Brent's method finds it (`polish`).

K comes from a curvature bound (A + B / d) + C, d the least distance (aux) over the interval, aux
changing at most ``aux_slope`` per unit of x. Intervals that neither certificate settles are
subdivided. Resolution: an interval narrower than `H_MIN` that is still unsettled is skipped; there
f < L H_MIN / 2, so what can be missed is a sliver where f exceeds 0 by less than that (with the
solver's L, about 3e-10 time units on the paper's parameters, proportional to 1/(1-nu) in general).
"""

from __future__ import annotations

import math

import numpy as np

from tdsim.model.jit import kernel
from tdsim.model.solver import brent, pieces
from tdsim.model.solver.game import LIPSCHITZ
from tdsim.model.solver.pieces import Code
from tdsim.model.tolerances import SEARCH_RESOLUTION

NONE, FOUND, FAILED = 0, 1, -1
"""Statuses: no point, a point, the search could not finish (Brent met a NaN or did not converge, the
subdivision stack or a piece table overflowed): the caller raises."""

SPLIT, XTOL = 6, 1e-14
"""Subintervals per split, Brent's absolute tolerance (offsets are angles: no unit)."""
H_MIN = SEARCH_RESOLUTION
"""The resolution in the offset phi (`tolerances.SEARCH_RESOLUTION`)."""
STACK = 256
"""Depth of the subdivision stack (a bracket of width pi reaches H_MIN after 14 splits: 71 entries)."""

FRACTIONS = np.array([i / SPLIT for i in range(1, SPLIT)])
T_LEG, T_POLYGON = np.linspace(0.0, 1.0, 17), np.linspace(0.0, 1.0, 4)
"""First-pass sample fractions of a piece: straight-leg and infimum pieces, polygon pieces."""


@kernel
def polish(
    fn: Code,
    i: Code,
    table: np.ndarray,
    g: np.ndarray,
    r_a: float,
    sign: float,
    qx: float,
    qy: float,
    x0: float,
    x1: float,
    state: np.ndarray,
) -> tuple[int, float]:
    """The sign change of f in a bracket [x0, x1] with f(x0) < 0 <= f(x1), as a point where f >= 0:
    Brent's method, then stepped right past rounding (x1 itself always qualifies). (status, point)."""
    g0 = pieces.evaluate(fn, x0, i, table, g, r_a, sign, qx, qy)[0]
    if g0 >= 0.0:
        return FOUND, x0
    g1 = pieces.evaluate(fn, x1, i, table, g, r_a, sign, qx, qy)[0]
    if g1 < 0.0:
        return FOUND, x1  # rounding at the bracket's end: the sign change is there, to within a step
    if g0 != g0 or g1 != g1:
        return FAILED, 0.0
    x = brent.brent_start(state, x0, g0, x1, g1, XTOL, brent.DEFAULT_RTOL, np.int64(100))  # int64: one signature
    while state[brent.STATUS] == brent.RUNNING:
        fx = pieces.evaluate(fn, x, i, table, g, r_a, sign, qx, qy)[0]
        if fx != fx:
            return FAILED, 0.0
        x = brent.brent_next(state, fx)
    if state[brent.STATUS] != brent.CONVERGED:
        return FAILED, 0.0
    root = x
    for k in range(4):  # Brent's root may sit a rounding step left of the sign change
        x = min(x1, root + k * XTOL)
        if pieces.evaluate(fn, x, i, table, g, r_a, sign, qx, qy)[0] >= 0.0:
            return FOUND, x
    return FOUND, x1


@kernel
def first_in_pair(
    fn: Code,
    i: Code,
    table: np.ndarray,
    g: np.ndarray,
    r_a: float,
    sign: float,
    qx: float,
    qy: float,
    s0: np.ndarray,
    s1: np.ndarray,
    curv: np.ndarray,
    aux_slope: float,
    stack: np.ndarray,
    state: np.ndarray,
) -> tuple[int, float]:
    """First point with f >= 0 between samples s0, s1 (x, f, f', aux) of piece i: (status, point)."""
    lip = g[LIPSCHITZ]
    for c in range(4):
        stack[0, c] = s0[c]
        stack[0, 4 + c] = s1[c]
    top = 1
    pts = np.empty((SPLIT + 1, 4))
    while top > 0:
        top -= 1
        x0, y0, d0, u0 = stack[top, 0], stack[top, 1], stack[top, 2], stack[top, 3]
        x1, y1, d1, u1 = stack[top, 4], stack[top, 5], stack[top, 6], stack[top, 7]
        if y0 >= 0.0:
            return FOUND, x0
        w = x1 - x0
        hh = 0.5 * w
        umin = min(u0, u1) - aux_slope * hh
        k2 = (curv[0] + curv[1] / umin) + curv[2] if umin > 0.0 else math.inf
        if y1 >= 0.0:
            # a sign change: unique if f is increasing on the whole bracket
            if (d0 > k2 * hh and d1 > k2 * hh) or w <= H_MIN:
                return polish(fn, i, table, g, r_a, sign, qx, qy, x0, x1, state)
        else:
            if -(y0 + y1) > lip * w:
                continue  # first-order certificate
            # written so that a NaN anywhere makes the comparison false: nothing is proved by accident
            if y0 + d0 * hh + 0.5 * k2 * hh * hh < 0.0 and y1 - d1 * hh + 0.5 * k2 * hh * hh < 0.0:
                continue  # second-order certificate
            if w <= H_MIN:
                continue  # below resolution
        pts[0, 0], pts[0, 1], pts[0, 2], pts[0, 3] = x0, y0, d0, u0
        for j in range(SPLIT - 1):
            x = x0 + w * FRACTIONS[j]
            v, d, u = pieces.evaluate(fn, x, i, table, g, r_a, sign, qx, qy)
            pts[j + 1, 0], pts[j + 1, 1], pts[j + 1, 2], pts[j + 1, 3] = x, v, d, u
        pts[SPLIT, 0], pts[SPLIT, 1], pts[SPLIT, 2], pts[SPLIT, 3] = x1, y1, d1, u1
        if top + SPLIT > stack.shape[0]:
            return FAILED, 0.0
        for j in range(SPLIT - 1, -1, -1):
            for c in range(4):
                stack[top, c] = pts[j, c]
                stack[top, 4 + c] = pts[j + 1, c]
            top += 1
    return NONE, 0.0


@kernel
def first_nonnegative(
    fn: Code,
    lo: np.ndarray,
    hi: np.ndarray,
    n: Code,
    table: np.ndarray,
    g: np.ndarray,
    r_a: float,
    sign: float,
    qx: float,
    qy: float,
    curv: np.ndarray,
    aux_slope: float,
    ts: np.ndarray,
    stack: np.ndarray,
    state: np.ndarray,
) -> tuple[int, float, int]:
    """Smallest x in the union of [lo[p], hi[p]] (p < n, sorted, disjoint but for shared ends) with
    f(x, p) >= 0: (status, x, p). Each piece is sampled first at the fractions ``ts`` (0 to 1; `T_LEG`
    or `T_POLYGON`, polygon pieces being narrow)."""
    lip = g[LIPSCHITZ]
    m = ts.shape[0] - 1
    prev = np.empty(4)
    cur = np.empty(4)
    for i in range(n):
        a, w = lo[i], hi[i] - lo[i]
        hh = w / m
        v, d, u = pieces.evaluate(fn, a, i, table, g, r_a, sign, qx, qy)
        prev[0], prev[1], prev[2], prev[3] = a, v, d, u
        for k in range(1, m + 1):
            x = a + w * ts[k]
            v, d, u = pieces.evaluate(fn, x, i, table, g, r_a, sign, qx, qy)
            cur[0], cur[1], cur[2], cur[3] = x, v, d, u
            if not (prev[1] < 0.0 and cur[1] < 0.0 and -(prev[1] + cur[1]) > lip * hh):
                status, r = first_in_pair(fn, i, table, g, r_a, sign, qx, qy, prev, cur, curv, aux_slope, stack, state)
                if status != NONE:
                    return status, r, i
            for c in range(4):
                prev[c] = cur[c]
    return NONE, 0.0, 0
