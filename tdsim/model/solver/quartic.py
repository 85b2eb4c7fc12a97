"""Straight-line reach of the surface (Eq. 8): the reach quartic, its real roots and the sign walk.

The paper's Eq. (8) asks that the surface point be within straight-line reach,
``|x_A(tau) + rho_A u(phi) - x_D| <= tau``. Every offset where that margin changes sign is a root of a
quartic in the engagement radius r' (`coefficients`, derived in `geometry.reach_quartic`). Its real
roots become break offsets (`breaks`); between two consecutive breaks the margin of a branch keeps
its sign, so a few evaluations decide where it first becomes >= 0 (`eq8_first`). When a root that
matters cannot be placed to `PHI_RES` the solve falls back to the certified search.

The roots are the eigenvalues of the companion matrix (`lapack.eigenvalues`: numpy's own ``dgeev``),
each then classified by the realness rule of `classify` and Newton-polished:

* REAL iff |Im z| <= c eps max(1, |z|), c = `REAL_IMAG_ULPS` = 16: what rounding leaves on a simple
  real root (LAPACK's real Schur form returns real eigenvalues with Im exactly 0);
* NEAR_REAL iff larger but |Im z| <= `NEAR_REAL_IMAG` max(1, |Re z|): a real double root perturbed by
  rounding (eps relative) splits by ~sqrt(eps) ~ 1.5e-8, into two real roots or a conjugate pair, so
  1e-6 leaves a margin of 60; its break cannot be placed (the certified search answers);
* COMPLEX otherwise: no sign change of the margin.

Misclassification never changes which point is feasible, only how it is found: a spurious REAL root
adds a break (one more evaluation of the walk), a NEAR_REAL one sends the solve to the certified
search (the reference the quartic path is tested against). Only a true real root classified COMPLEX
would lose a sign change, and that needs an imaginary part 60 times the largest a perturbed double
root shows. Roots of multiplicity 3 or 4 split by eps^(1/3) ~ 6e-6 or eps^(1/4) ~ 1.2e-4 and can land
in COMPLEX; the reach quartic has them only on a set of states of measure zero (on the intruder's
line, Q = M^2, with M itself having a double root), where the margin touches zero without changing sign.
"""

from __future__ import annotations

import math
import sys

import numpy as np

from tdsim.model.jit import kernel, libm_pow
from tdsim.model.solver import lapack, pieces, search
from tdsim.model.solver.game import BETA, K_SQUARED, NU, R_HIGH, R_LOW, RHO_A

EPS = sys.float_info.epsilon

PHI_RES = 1e-10
"""A break must be known to this (the certified search's resolution, `search.H_MIN`); otherwise the
solve falls back to the certified search."""

REAL_IMAG_ULPS = 16.0
"""c of the realness rule |Im z| <= c eps max(1, |z|)."""
NEAR_REAL_IMAG = 1e-6
"""Roots with c eps max(1, |z|) < |Im z| <= this times max(1, |Re z|) are near-real pairs."""
REAL_TOL = REAL_IMAG_ULPS * EPS

REAL, NEAR_REAL, COMPLEX = 0, 1, 2
"""Classes of a computed root (`classify`)."""
DEGENERATE = -1
"""`breaks`'s count when no break list can be given (the caller runs the certified search)."""


@kernel
def coefficients(g: np.ndarray, r_a: float, qx: float, qy: float, out: np.ndarray) -> None:
    """The reach quartic Q(r') of a defender at (qx, qy) relative to the intruder now at radius r_a
    (intruder-aligned axes), highest degree first, into ``out`` (see `geometry.reach_quartic`)."""
    a, be, nu = g[RHO_A], g[BETA], g[NU]
    x, y = r_a + qx, qy
    w = be * be * a * a - g[K_SQUARED]
    inv_n2 = 1.0 / (nu * nu)
    ib = 1.0 / be
    # r (p1 r + p0) + (r - X)(r^2 + w)/beta with the r^3 terms cancelled
    m2 = -2.0 * x + 2.0 * r_a * inv_n2 - x * ib
    m1 = x * x + a * a + y * y - r_a * r_a * inv_n2 + w * ib
    m0 = -x * w * ib
    y2, ib2 = y * y, ib * ib
    out[0] = m2 * m2 + y2 * ib2
    out[1] = 2.0 * m2 * m1
    out[2] = m1 * m1 + 2.0 * m2 * m0 + y2 * (2.0 * w * ib2 - 4.0 * a * a)
    out[3] = 2.0 * m1 * m0
    out[4] = m0 * m0 + y2 * w * w * ib2


@kernel
def roots(co: np.ndarray, wr: np.ndarray, wi: np.ndarray) -> bool:
    """The four roots wr + i wi of the quartic ``co`` (companion-matrix eigenvalues); False when the
    quartic is degenerate (leading coefficient ~0 of the largest) or LAPACK did not converge."""
    lead = co[0]
    scale = max(abs(co[0]), abs(co[1]), abs(co[2]), abs(co[3]), abs(co[4]))
    if not (math.isfinite(scale) and abs(lead) > 1e-12 * scale):
        return False
    matrix = np.zeros(16)  # column-major: first row -co[1:]/lead, ones below the diagonal
    for c in range(4):
        matrix[4 * c] = -co[c + 1] / lead
    matrix[1], matrix[6], matrix[11] = 1.0, 1.0, 1.0
    return lapack.eigenvalues(matrix, 4, wr, wi) == 0


@kernel
def classify(re: float, im: float) -> int:
    """REAL, NEAR_REAL or COMPLEX: the realness rule for one computed root re + i im (module docstring)."""
    size = math.sqrt(re * re + im * im)  # |z| the same way on both paths (it only meets a tolerance)
    mag = abs(im)
    if mag <= REAL_TOL * (size if size > 1.0 else 1.0):
        return REAL
    ab = abs(re)
    if mag <= NEAR_REAL_IMAG * (ab if ab > 1.0 else 1.0):
        return NEAR_REAL
    return COMPLEX


@kernel
def is_split_double(wr: np.ndarray, wi: np.ndarray, i: int) -> bool:
    """Does another root lie within 2 c eps max(1, |z|) of conj(z), z = root i? Then z and that root are
    the halves of a double real root split by rounding: REAL by `classify`, but no simple root."""
    size = math.sqrt(wr[i] * wr[i] + wi[i] * wi[i])
    tol = 2.0 * REAL_TOL * (size if size > 1.0 else 1.0)
    for j in range(4):
        dx, dy = wr[j] - wr[i], wi[j] + wi[i]
        if j != i and math.sqrt(dx * dx + dy * dy) <= tol:
            return True
    return False


@kernel
def real_roots(co: np.ndarray, wr: np.ndarray, wi: np.ndarray, lo: float, hi: float, out: np.ndarray) -> int:
    """The real roots of the quartic ``co`` (computed roots wr + i wi) with real part in [lo, hi],
    Newton-polished, into the rows of out: (r, Q'(r), Q''(r)/2) each (see `root_radius`); returns their
    count, or `DEGENERATE` if a root there is NEAR_REAL or a split double root (`is_split_double`), or
    Newton wanders from it (too ill-conditioned to place). Realness by `classify`."""
    count = 0
    for i in range(4):
        r = r0 = wr[i]
        if not lo <= r <= hi:
            continue  # far from every surface radius
        kind = classify(wr[i], wi[i])
        if kind == COMPLEX:
            continue
        if kind == NEAR_REAL or is_split_double(wr, wi, i):
            return DEGENERATE  # a (near-)double root: no break can be placed
        p = dp = d2p = 0.0
        for _ in range(4):  # Newton, with Q' and Q''/2 by Horner
            p = dp = d2p = 0.0
            for c in range(5):
                d2p = d2p * r + dp
                dp = dp * r + p
                p = p * r + co[c]
            if dp == 0.0:
                break
            step = p / dp
            r -= step
            if abs(step) <= 1e-15 * abs(r):
                break
        if r <= 0.0 or abs(r - r0) > 1e-6 * (1.0 + abs(r0)):
            return DEGENERATE  # Newton wandered: the root is too ill-conditioned to place a break
        out[count, 0], out[count, 1], out[count, 2] = r, dp, d2p
        count += 1
    return count


@kernel
def root_radius(co: np.ndarray, r: float, dp: float, d2p: float) -> float:
    """How far from r the true root may be: dr solving |Q'| dr + |Q''/2| dr^2 = eps_q, eps_q a rounding
    bound of Q at r (the smaller of the linear and the quadratic estimate)."""
    eps_q = 0.0
    for c in range(5):
        eps_q += abs(co[c]) * libm_pow(abs(r), 4.0 - c)
    eps_q *= 1e-15
    return min(eps_q / abs(dp) if dp else math.inf, math.sqrt(eps_q / abs(d2p)) if d2p else math.inf)


@kernel
def breaks(g: np.ndarray, r_a: float, qx: float, qy: float, out: np.ndarray) -> int:
    """Offsets |phi| in [0, pi] where the Eq. (8) margin of either branch can vanish, sorted, into out;
    returns their count, or `DEGENERATE` when the quartic is degenerate or a root that matters is too
    ill-conditioned to place a break to `PHI_RES` (a near-double root, as on the intruder's line, or a
    root at an end of the surface): the caller then runs the certified search."""
    co = np.empty(5)
    wr, wi = np.empty(4), np.empty(4)
    coefficients(g, r_a, qx, qy, co)
    if not roots(co, wr, wi):
        return DEGENERATE
    lo, hi = g[R_LOW], g[R_HIGH]
    a, be = g[RHO_A], g[BETA]
    w = be * be * a * a - g[K_SQUARED]
    tba = 2.0 * be * a
    found = np.empty((4, 3))
    n_found = real_roots(co, wr, wi, lo - 1e-4 * (a + lo), hi + 1e-4 * (a + hi), found)  # rho_A: the unit
    if n_found == DEGENERATE:
        return DEGENERATE
    count = 0
    for i in range(n_found):
        r, dp, d2p = found[i, 0], found[i, 1], found[i, 2]
        cos_phi = (r * r + w) / (tba * r)
        if not (lo - 1e-6 * a <= r <= hi + 1e-6 * a and abs(cos_phi) <= 1.0 + 1e-6):
            continue  # not a surface point, even allowing for the root's error
        # how well the root fixes phi: acos amplifies dc by 1/sin(phi), which grows like 1/sqrt(dc)
        # near |cos phi| = 1
        dc = abs(1.0 - w / (r * r)) / tba * root_radius(co, r, dp, d2p)
        sin_phi = math.sqrt(max(0.0, 1.0 - cos_phi * cos_phi))
        if dc / max(sin_phi, math.sqrt(dc)) > PHI_RES:
            return DEGENERATE
        phi = math.acos(max(-1.0, min(1.0, cos_phi)))
        k = count  # insertion: at most four
        while k > 0 and out[k - 1] > phi:
            out[k] = out[k - 1]
            k -= 1
        out[k] = phi
        count += 1
    return count


@kernel
def eq8_first(
    g: np.ndarray, r_a: float, qx: float, qy: float, lo: float, cuts: np.ndarray, nb: int, state: np.ndarray
) -> tuple[int, float]:
    """Smallest phi in [lo, pi] with the Eq. (8) margin of the branch whose defender is (qx, qy) >= 0:
    (status, phi). The margin keeps its sign between consecutive cuts (the first nb of ``cuts``), so one
    evaluation per interval (and one at each cut, which catches touching roots) decides where it first
    becomes >= 0; Brent's method then polishes that sign change."""
    hi = math.pi
    table = np.empty((0, 4))
    fn, piece = np.int64(pieces.MARGIN), np.int64(0)  # runtime values: one compilation serves every code
    if hi < lo:
        return search.NONE, 0.0
    if pieces.evaluate(fn, lo, piece, table, g, r_a, 1.0, qx, qy)[0] >= 0.0:
        return search.FOUND, lo
    left = prev = lo
    for j in range(nb + 1):
        x = cuts[j] if j < nb else hi
        if j < nb and not (lo < x < hi):
            continue
        mid = 0.5 * (prev + x)
        if mid > left:
            if pieces.evaluate(fn, mid, piece, table, g, r_a, 1.0, qx, qy)[0] >= 0.0:
                return search.polish(fn, piece, table, g, r_a, 1.0, qx, qy, left, mid, state)
            left = mid
        if pieces.evaluate(fn, x, piece, table, g, r_a, 1.0, qx, qy)[0] >= 0.0:
            return search.polish(fn, piece, table, g, r_a, 1.0, qx, qy, left, x, state)
        left = prev = x
    return search.NONE, 0.0
