"""Straight-line reach of the surface (Eq. 8): the reach quartic, its real roots and the sign walk.

The paper's Eq. (8) asks that the surface point be within straight-line reach,
``|x_A(tau) + rho_A u(phi) - x_D| <= tau``. Every offset where that margin changes sign is a
root of `geometry.reach_quartic`, a quartic in the engagement radius r'. Its real roots
become break offsets; between two consecutive breaks the margin of a branch keeps its sign,
so a few evaluations decide where it first becomes >= 0 (`eq8_first`). When a root that
matters cannot be placed to `PHI_RES` the caller falls back to the certified search.
"""

from __future__ import annotations

import cmath
import math
import sys
from collections.abc import Callable
from enum import Enum

import numpy as np

from tdsim.model import geometry as geo
from tdsim.model import surface
from tdsim.model.geometry import Point
from tdsim.model.params import GameParams
from tdsim.model.rootfind import polish_first

try:  # numpy's own eigenvalue kernel, without np.linalg.eigvals's 30 us of argument checks
    from numpy.linalg import _umath_linalg

    def _eigvals(m: np.ndarray) -> list[complex]:
        """Eigenvalues of a finite real square matrix (NaN where LAPACK did not converge)."""
        with np.errstate(invalid="ignore"):
            return _umath_linalg.eigvals(m, signature="d->D").tolist()

    _eigvals(np.eye(2))
except Exception:  # pragma: no cover - a numpy without that private module

    def _eigvals(m: np.ndarray) -> list[complex]:
        try:
            return [complex(z) for z in np.linalg.eigvals(m).tolist()]
        except np.linalg.LinAlgError:
            return [complex(math.nan, 0.0)] * m.shape[0]


EPS = sys.float_info.epsilon

PHI_RES = 1e-10
"""A break must be known to this (the certified search's resolution, ``h_min``); otherwise the
solver falls back to the certified search."""

REAL_IMAG_ULPS = 16.0
"""c of the realness rule |Im z| <= c eps max(1, |z|) (see `classify_root`)."""

NEAR_REAL_IMAG = 1e-6
"""Roots with c eps max(1, |z|) < |Im z| <= this times max(1, |Re z|) are near-real pairs."""


_REAL_TOL = REAL_IMAG_ULPS * EPS


class RootClass(Enum):
    """What a computed root of the reach quartic is taken to be (`classify_root`)."""

    REAL = "real"
    """Real to rounding: a break candidate (polished by Newton, then checked for conditioning)."""
    NEAR_REAL = "near-real"
    """A complex pair next to the real axis: a perturbed (near-)double real root, whose break
    cannot be placed; the solver falls back to the certified search."""
    COMPLEX = "complex"
    """Far from the real axis: no sign change of the reach margin."""


def classify_root(z: complex) -> RootClass:
    """The realness rule for one computed root z of the reach quartic.

    REAL iff |Im z| <= c eps max(1, |z|) with c = `REAL_IMAG_ULPS` = 16: an imaginary part of a
    few ulps of the root's size is what rounding leaves on a simple real root (LAPACK's real
    Schur form returns real eigenvalues with Im exactly 0; a kernel in complex arithmetic
    leaves a few ulps). NEAR_REAL iff larger but |Im z| <= `NEAR_REAL_IMAG` max(1, |Re z|):
    a real double root perturbed by rounding (eps relative) splits by ~sqrt(eps) ~ 1.5e-8,
    into two real roots or a conjugate pair, so 1e-6 leaves a margin of 60. COMPLEX otherwise.

    Misclassification never changes which point is feasible, only how it is found: a spurious
    REAL root adds a break (one more evaluation of the sign walk), a NEAR_REAL one sends the
    solve to the certified search (the reference the quartic path is tested against). Only a
    true real root classified COMPLEX would lose a sign change, and that needs an imaginary
    part 60 times the largest a perturbed double root shows. Roots of multiplicity 3 or 4 split
    by eps^(1/3) ~ 6e-6 or eps^(1/4) ~ 1.2e-4 and can land in COMPLEX; the reach quartic has them
    only on a set of states of measure zero (on the intruder's line, Q = M^2, with M itself
    having a double root), where the margin touches zero without changing sign.
    """
    im = abs(z.imag)
    size = abs(z)
    if im <= _REAL_TOL * (size if size > 1.0 else 1.0):
        return RootClass.REAL
    re = abs(z.real)
    if im <= NEAR_REAL_IMAG * (re if re > 1.0 else 1.0):
        return RootClass.NEAR_REAL
    return RootClass.COMPLEX


def is_split_double(roots: list[complex], i: int) -> bool:
    """Does another root lie within 2 c eps max(1, |z|) of conj(z), z = roots[i]?

    Then z and that root are the two halves of a double real root split by rounding (a
    conjugate pair with an imaginary part of a few ulps, or two coincident real roots): REAL by
    `classify_root`, but not a simple root whose break Newton can place.
    """
    z = roots[i]
    size = abs(z)
    tol = 2.0 * _REAL_TOL * (size if size > 1.0 else 1.0)
    zc = z.conjugate()
    for j, w in enumerate(roots):  # noqa: SIM110 - a plain loop: this runs on every solve
        if j != i and abs(w - zc) <= tol:
            return True
    return False


def reach_possible(params: GameParams, r_a: float, q0: Point, r_low: float | None = None) -> bool:
    """Cheap necessary condition for any surface engagement (straight reach or safe).

    A surface point at intruder radius r' lies within rho_A of x_A(tau) = r' u(theta_A),
    so it is reachable in time only if g(r') = |x_D - r' u| - rho_A - (r_A - r')/nu <= 0
    for some r' in [r_low, min(r_A, r_high)]. g is increasing in r' (its derivative is
    cos(angle) + 1/nu > 0), so the test is g(r_low) <= 0. ``r_low``: the caller's copy of it.
    """
    lo = surface.radial_range(params)[0] if r_low is None else r_low
    if r_a < lo:
        return False
    # q0 is x_D - x_A in intruder-aligned axes; x_D - r_lo u = q0 + (r_A - r_lo, 0)
    dx = q0[0] + (r_a - lo)
    return math.hypot(dx, q0[1]) - params.sensing_radius <= (r_a - lo) / params.speed_ratio + 1e-12


def quartic_roots(co: list[float]) -> list[complex] | None:
    """The four roots of a quartic (coefficients highest first), as eigenvalues of its companion
    matrix; None when the quartic is degenerate (leading coefficient ~0) or LAPACK did not converge."""
    lead = co[0]
    scale = max(map(abs, co))
    if not (math.isfinite(scale) and abs(lead) > 1e-12 * scale):
        return None
    comp = np.array(
        [[-co[1] / lead, -co[2] / lead, -co[3] / lead, -co[4] / lead], [1.0, 0, 0, 0], [0, 1.0, 0, 0], [0, 0, 1.0, 0]]
    )
    roots = _eigvals(comp)
    if any(map(cmath.isnan, roots)):
        return None  # LAPACK did not converge
    return roots


def real_roots_in(
    co: list[float], roots: list[complex], lo: float, hi: float
) -> list[tuple[float, float, float]] | None:
    """The real roots of the quartic ``co`` with real part in [lo, hi], Newton-polished:
    (r, Q'(r), Q''(r)/2) each (see `root_radius`). Realness by `classify_root`; None if a root
    there is NEAR_REAL or a split double root (`is_split_double`), or Newton wanders from it
    (too ill-conditioned to place).
    """
    out: list[tuple[float, float, float]] = []
    for i, z in enumerate(roots):
        r = r0 = z.real
        if not lo <= r <= hi:
            continue  # far from every surface radius
        kind = classify_root(z)
        if kind is RootClass.COMPLEX:
            continue
        if kind is RootClass.NEAR_REAL or is_split_double(roots, i):
            return None  # a (near-)double root: no break can be placed
        p = dp = d2p = 0.0
        for _ in range(4):
            p = dp = d2p = 0.0
            for c in co:
                d2p = d2p * r + dp
                dp = dp * r + p
                p = p * r + c
            if dp == 0.0:
                break
            step = p / dp
            r -= step
            if abs(step) <= 1e-15 * abs(r):
                break
        if r <= 0.0 or abs(r - r0) > 1e-6 * (1.0 + abs(r0)):
            return None  # Newton wandered: the root is too ill-conditioned to place a break
        out.append((r, dp, d2p))
    return out


def root_radius(co: list[float], r: float, dp: float, d2p: float) -> float:
    """How far from r the true root may be: dr solving |Q'| dr + |Q''/2| dr^2 = eps_q, eps_q a
    rounding bound of Q at r (the smaller of the linear and the quadratic estimate)."""
    eps_q = 1e-15 * sum(abs(cf) * abs(r) ** (4 - i) for i, cf in enumerate(co))
    return min(eps_q / abs(dp) if dp else math.inf, math.sqrt(eps_q / abs(d2p)) if d2p else math.inf)


def eq8_breaks(
    params: GameParams, r_a: float, q0: Point, constants: surface.BranchConstants | None = None
) -> list[float] | None:
    """Offsets |phi| in [0, pi] where the Eq. (8) reach margin of either branch can vanish.

    From the real roots of `geometry.reach_quartic` (`quartic_roots`, `real_roots_in`).
    Between two consecutive offsets the margin of a branch keeps its sign. None when the
    quartic is degenerate or a root that matters is too ill-conditioned to place a break to
    `PHI_RES` (a near-double root, as on the intruder's line, or a root at an end of the
    surface): the caller then falls back to the certified search. ``constants``: the caller's
    `surface.branch_constants(params)`.
    """
    co = geo.reach_quartic(params, r_a, q0)
    roots = quartic_roots(co)
    if roots is None:
        return None
    c = surface.branch_constants(params) if constants is None else constants
    lo, hi = c.r_low, c.r_high
    a, be = params.sensing_radius, params.beta
    w = be * be * a * a - c.k_squared
    tba = 2.0 * be * a
    found = real_roots_in(co, roots, lo - 1e-4 * (1.0 + lo), hi + 1e-4 * (1.0 + hi))
    if found is None:
        return None
    out: list[float] = []
    for r, dp, d2p in found:
        cos_phi = (r * r + w) / (tba * r)
        if not (lo - 1e-6 <= r <= hi + 1e-6 and abs(cos_phi) <= 1.0 + 1e-6):
            continue  # not a surface point, even allowing for the root's error
        # how well the root fixes phi: acos amplifies dc by 1/sin(phi), which grows like
        # 1/sqrt(dc) near |cos phi| = 1
        dc = abs(1.0 - w / (r * r)) / tba * root_radius(co, r, dp, d2p)
        sin_phi = math.sqrt(max(0.0, 1.0 - cos_phi * cos_phi))
        if dc / max(sin_phi, math.sqrt(dc)) > PHI_RES:
            return None  # a (near-)double root or an end of the surface: too coarse a break
        out.append(math.acos(max(-1.0, min(1.0, cos_phi))))
    out.sort()
    return out


def eq8_first(margin: Callable[[float], float], lo: float, breaks: list[float], hi: float) -> float | None:
    """Smallest phi in [lo, hi] with margin(phi) >= 0 (Eq. 8 reach of one branch), or None.

    The margin keeps its sign between consecutive break offsets, so one evaluation per
    interval (and one at each break, which catches touching roots) decides where it first
    becomes >= 0; Brent's method then polishes that sign change.
    """
    if hi < lo:
        return None
    g = margin
    if g(lo) >= 0.0:
        return lo
    left = prev = lo
    for x in [x for x in breaks if lo < x < hi] + [hi]:
        mid = 0.5 * (prev + x)
        if mid > left:
            if g(mid) >= 0.0:
                return polish_first(g, left, mid)
            left = mid
        if g(x) >= 0.0:
            return polish_first(g, left, x)
        left = prev = x
    return None
