"""The Eq. (8) reach quartic's real-root decision (tdsim.model.solver.quartic).

Quartics are built from known roots (numpy.poly), so the expected decision is known without
tdsim's code: simple real roots are break candidates placed to rounding; a real double root
(which the eigenvalue solver splits into a pair of imaginary part ~sqrt(eps)), a near-real
complex pair and a rounding-level split pair send the solve to the certified search; roots far
from the real axis are no break.
"""

from __future__ import annotations

import math
import sys

import numpy as np
import pytest

from tdsim.model import engagement as eng
from tdsim.model import geometry as geo
from tdsim.model.params import GameParams
from tdsim.model.solver import game, quartic

EPS = sys.float_info.epsilon
C = quartic.REAL_IMAG_ULPS


class RootClass:
    REAL, NEAR_REAL, COMPLEX = quartic.REAL, quartic.NEAR_REAL, quartic.COMPLEX


def classify_root(z: complex) -> int:
    return int(quartic.classify(z.real, z.imag))


class reach:
    @staticmethod
    def _parts(roots: list[complex]) -> tuple[np.ndarray, np.ndarray]:
        return np.array([z.real for z in roots]), np.array([z.imag for z in roots])

    @staticmethod
    def is_split_double(roots: list[complex], i: int) -> bool:
        return bool(quartic.is_split_double(*reach._parts(roots), i))

    @staticmethod
    def quartic_roots(co: list[float]) -> list[complex] | None:
        wr, wi = np.empty(4), np.empty(4)
        if not quartic.roots(np.array(co, dtype=float), wr, wi):
            return None
        return [complex(x, y) for x, y in zip(wr.tolist(), wi.tolist(), strict=True)]

    @staticmethod
    def real_roots_in(
        co: list[float], roots: list[complex], lo: float, hi: float
    ) -> list[tuple[float, float, float]] | None:
        out = np.empty((4, 3))
        n = quartic.real_roots(np.array(co, dtype=float), *reach._parts(roots), float(lo), float(hi), out)
        return None if n == quartic.DEGENERATE else [tuple(row) for row in out[:n].tolist()]  # type: ignore[misc]

    @staticmethod
    def root_radius(co: list[float], r: float, dp: float, d2p: float) -> float:
        return float(quartic.root_radius(np.array(co, dtype=float), r, dp, d2p))

    @staticmethod
    def eq8_breaks(p: GameParams, r_a: float, q0: tuple[float, float]) -> list[float] | None:
        out = np.empty(4)
        n = quartic.breaks(game.game_array(p, eng.DEFAULT_PLANNER), r_a, float(q0[0]), float(q0[1]), out)
        return None if n == quartic.DEGENERATE else out[:n].tolist()


def poly_from_roots(roots: list[complex]) -> list[float]:
    co = np.poly(roots)
    assert np.all(np.abs(np.imag(co)) <= 1e-12)
    return [float(c) for c in np.real(co)]


# --------------------------------------------------------------------------------------
# the rule itself
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize("re", [0.25, 3.0, 40.0])
def test_classify_root_thresholds(re: float) -> None:
    scale = max(1.0, re)
    assert classify_root(complex(re, 0.0)) is RootClass.REAL
    assert classify_root(complex(re, -0.5 * C * EPS * scale)) is RootClass.REAL
    # |z| >= |Re z|, so c eps max(1, |z|) at Im = c eps max(1, Re) is still inside the band
    assert classify_root(complex(re, C * EPS * scale)) is RootClass.REAL
    assert classify_root(complex(re, 2.0 * C * EPS * scale)) is RootClass.NEAR_REAL
    assert classify_root(complex(re, 1e-8 * scale)) is RootClass.NEAR_REAL  # a split double root
    assert classify_root(complex(re, -0.99e-6 * scale)) is RootClass.NEAR_REAL
    assert classify_root(complex(re, 1.01e-6 * scale)) is RootClass.COMPLEX
    assert classify_root(complex(re, 0.3)) is RootClass.COMPLEX


def test_split_double_detects_rounding_level_pairs() -> None:
    tiny = 1e-24  # REAL by the rule, but the two halves of one double root
    roots = [complex(2.0, tiny), complex(2.0, -tiny), complex(5.0, 0.0), complex(-1.0, 0.0)]
    assert all(classify_root(z) is RootClass.REAL for z in roots)
    assert reach.is_split_double(roots, 0) and reach.is_split_double(roots, 1)
    assert not reach.is_split_double(roots, 2) and not reach.is_split_double(roots, 3)
    co = poly_from_roots([2.0, 2.0, 5.0, -1.0])
    assert reach.real_roots_in(co, roots, 1.0, 3.0) is None
    # coincident real roots, as the eigenvalue solver returns them on the intruder's line
    same = [complex(5.0, 0.0), complex(5.0, 0.0), complex(0.0, 0.0), complex(0.0, 0.0)]
    assert reach.is_split_double(same, 0)
    assert reach.real_roots_in(poly_from_roots([5.0, 5.0, 0.0, 0.0]), same, 4.0, 6.0) is None
    # outside the window nothing is decided
    found = reach.real_roots_in(co, roots, 3.0, 6.0)
    assert found is not None and len(found) == 1 and found[0][0] == pytest.approx(5.0, rel=1e-14)


# --------------------------------------------------------------------------------------
# quartics with known roots, through the eigenvalue solver
# --------------------------------------------------------------------------------------


def test_simple_real_roots_are_placed_to_rounding() -> None:
    true = [1.0, 2.0, 3.0, 4.0]
    co = poly_from_roots(true)
    roots = reach.quartic_roots(co)
    assert roots is not None
    assert [classify_root(z) for z in roots] == [RootClass.REAL] * 4
    found = reach.real_roots_in(co, roots, 0.0, 10.0)
    assert found is not None and len(found) == 4
    for (r, dp, d2p), t in zip(sorted(found), true, strict=True):
        dr = reach.root_radius(co, r, dp, d2p)
        assert abs(r - t) <= dr  # the stated radius holds the true root
        assert dr <= 1e-12  # well conditioned: known to rounding of Q


def test_real_double_root_goes_to_the_certified_search() -> None:
    co = poly_from_roots([2.0, 2.0, 5.0, -1.0])
    roots = reach.quartic_roots(co)
    assert roots is not None
    near = [z for z in roots if abs(z.real - 2.0) < 1e-3]
    assert len(near) == 2
    # whatever the solver makes of it (here a pair of imaginary part ~sqrt(eps)), no break is placed
    assert all(classify_root(z) is not RootClass.COMPLEX for z in near)
    assert reach.real_roots_in(co, roots, 1.5, 2.5) is None
    # the simple roots alone are still placed
    found = reach.real_roots_in(co, roots, 4.0, 6.0)
    assert found is not None and [round(r, 12) for r, _, _ in found] == [5.0]


def test_near_real_complex_pair_goes_to_the_certified_search() -> None:
    co = poly_from_roots([2.0 + 1e-7j, 2.0 - 1e-7j, 5.0, -1.0])
    roots = reach.quartic_roots(co)
    assert roots is not None
    assert [classify_root(z) for z in roots if abs(z.real - 2.0) < 1e-3] == [RootClass.NEAR_REAL] * 2
    assert reach.real_roots_in(co, roots, 1.5, 2.5) is None


def test_complex_pair_is_no_break() -> None:
    co = poly_from_roots([2.0 + 1e-3j, 2.0 - 1e-3j, 5.0, -1.0])
    roots = reach.quartic_roots(co)
    assert roots is not None
    assert reach.real_roots_in(co, roots, 1.5, 2.5) == []


def test_two_close_simple_roots_are_flagged_ill_conditioned() -> None:
    """Two real roots 1e-9 apart come out real (about 1e-7 apart): each is a break candidate, but
    its conditioning estimate dr is ~1e-7, far too coarse for `eq8_breaks` to place a break."""
    co = poly_from_roots([2.0, 2.0 + 1e-9, 5.0, -1.0])
    roots = reach.quartic_roots(co)
    assert roots is not None
    found = reach.real_roots_in(co, roots, 1.5, 2.5)
    assert found is None or all(reach.root_radius(co, *f) >= 1e-9 for f in found)


def test_degenerate_quartic_has_no_roots() -> None:
    assert reach.quartic_roots([0.0, 1.0, 2.0, 3.0, 4.0]) is None
    assert reach.quartic_roots([math.nan, 1.0, 2.0, 3.0, 4.0]) is None


# --------------------------------------------------------------------------------------
# in the game
# --------------------------------------------------------------------------------------


def test_intruder_line_double_roots_fall_back() -> None:
    """Defender at the centre, intruder on the x axis: q0_y = 0, the quartic is M^2 (every root
    double). Its roots near the surface are not placed, and the certified search answers."""
    p = GameParams(
        target_radius=3.0, sensing_radius=0.125, tsr_width=0.9375, speed_ratio=0.3125, check_assumption=False
    )  # (2b) tight: the degenerate tie
    xa = (3.9375, 0.0)
    fr = eng._frame((0.0, 0.0), xa)
    assert fr.q0[1] == 0.0
    co = geo.reach_quartic(p, fr.r_a, fr.q0)
    near = [z for z in np.roots(co) if abs(z.real - 3.03) < 0.01]
    assert len(near) == 2 and abs(near[0] - near[1]) < 1e-6  # one double root, split by rounding
    assert reach.eq8_breaks(p, fr.r_a, fr.q0) is None
    a = eng._solve(p, fr, (eng.Kind.EQ8,), eng.DEFAULT_PLANNER, eq8="quartic")
    b = eng._solve(p, fr, (eng.Kind.EQ8,), eng.DEFAULT_PLANNER, eq8="certified")
    assert a == b


def test_off_line_breaks_are_surface_offsets() -> None:
    """Off the line the breaks exist and each is a zero of the Eq. (8) margin on one branch,
    computed independently: |p(phi) - x_D| - tau(phi) with p from the surface (Eq. 4)."""
    p = GameParams(target_radius=4.0, sensing_radius=1.0, tsr_width=5.0, speed_ratio=0.75)
    xa, xd = (8.0, 0.0), (7.0, 2.5)
    fr = eng._frame(xd, xa)
    breaks = reach.eq8_breaks(p, fr.r_a, fr.q0)
    assert breaks
    nu, a = p.speed_ratio, p.sensing_radius
    al = 1.0 / (1.0 - nu * nu)
    be, ga = nu * nu * al, nu * al
    k = p.target_radius + ga * a
    for phi in breaks:
        rp = be * a * math.cos(phi) + math.sqrt(k * k - (be * a * math.sin(phi)) ** 2)
        tau = (fr.r_a - rp) / nu
        gaps = [math.hypot(rp + a * math.cos(phi) - xd[0], s * a * math.sin(phi) - xd[1]) - tau for s in (1, -1)]
        assert min(abs(g) for g in gaps) <= 1e-9
