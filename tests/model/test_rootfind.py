"""The certified first-root search (tdsim.model.solver.search): it finds the *first* point where f >= 0,
not just a root. Run interpreted on synthetic functions (the search calls `pieces.evaluate` by its name);
the compiled path runs the same source (tests/model/test_solver_paths.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tdsim.model import jit
from tdsim.model.solver import brent, game, pieces, search


class Fn:
    """f(x) = sum of per-piece callables, with analytic derivative; aux = inf."""

    def __init__(self, f, df):  # type: ignore[no-untyped-def]
        self.f, self.df = f, df

    def evaluate(self, fn: int, x: float, i: int, *_rest: object) -> tuple[float, float, float]:
        """`pieces.evaluate`'s signature: the search calls it by its name."""
        v = self.f(np.array([x]), np.array([i]))
        d = self.df(np.array([x]), np.array([i]))
        return float(v[0]), float(d[0]), math.inf


def run(fn: Fn, lo: list[float], hi: list[float], lip: float, curv: float) -> tuple[float, int] | None:
    """`search.first_nonnegative` interpreted (the same source as the kernel) on ``fn``."""
    g = np.zeros(game.HEADER)
    g[game.LIPSCHITZ] = lip
    n = len(lo)
    args = (np.array(lo, dtype=float), np.array(hi, dtype=float), n, np.zeros((n, 4)), g, 0.0, 1.0, 0.0, 0.0)
    stack, state = np.empty((search.STACK, 8)), np.empty(brent.STATE_SIZE)
    with jit.solver_path(False):
        evaluate = pieces.evaluate
        pieces.evaluate = fn.evaluate  # restored inside the block (leaving it rebinds the kernels)
        try:
            status, x, piece = search.first_nonnegative(
                0, *args, np.array([curv, 0.0, 0.0]), 0.0, search.T_LEG, stack, state
            )
        finally:
            pieces.evaluate = evaluate
    assert status != search.FAILED
    return (float(x), int(piece)) if status == search.FOUND else None


def test_simple_root_to_machine_precision() -> None:
    fn = Fn(lambda x, p: x - 0.3, lambda x, p: np.ones_like(x))
    r = run(fn, [0.0], [1.0], 1.0, 0.0)
    assert r is not None and r[0] == pytest.approx(0.3, abs=1e-14) and r[1] == 0


def test_nonnegative_at_start_returns_start() -> None:
    fn = Fn(lambda x, p: 1.0 - x, lambda x, p: -np.ones_like(x))
    assert run(fn, [0.2], [1.0], 1.0, 0.0) == (0.2, 0)


def test_no_root_returns_none() -> None:
    fn = Fn(lambda x, p: -1.0 - x * x, lambda x, p: -2 * x)
    assert run(fn, [-1.0], [1.0], 2.0, 2.0) is None


def test_first_of_several_roots() -> None:
    # f = sin(20 x) - 0.99 has its first root near asin(0.99)/20, and many more after
    fn = Fn(lambda x, p: np.sin(20 * x) - 0.99, lambda x, p: 20 * np.cos(20 * x))
    r = run(fn, [0.0], [3.0], 20.0, 400.0)
    assert r is not None
    assert r[0] == pytest.approx(math.asin(0.99) / 20, abs=1e-12)


def test_narrow_sliver_between_samples_is_found() -> None:
    # a bump of half-width 1e-4 that reaches +1e-6 at x = 0.123456, then a later plain root
    c, w = 0.123456, 1e-4

    def f(x: np.ndarray, p: np.ndarray) -> np.ndarray:
        return 1e-6 - ((x - c) / w) ** 2 * 1e-6 * 2 + np.where(x > 0.9, 10 * (x - 0.9), 0.0) - 1e-6 * 0.5

    def df(x: np.ndarray, p: np.ndarray) -> np.ndarray:
        return -2 * (x - c) / w**2 * 1e-6 * 2 + np.where(x > 0.9, 10.0, 0.0)

    # |f''| <= 4e-6/w^2 = 400; |f'| <= 10 + 4e-6 * (1/w^2): on [0, 1] the bump term dominates
    lip = 10 + 4e-6 * 1.0 / w**2
    r = run(Fn(f, df), [0.0], [1.0], lip, 4e-6 / w**2)
    assert r is not None
    assert abs(r[0] - c) < w, r  # the sliver, not the later root at x > 0.9


def test_pieces_with_a_jump() -> None:
    # piece 0: negative throughout; piece 1 starts non-negative: the answer is its start
    fn = Fn(lambda x, p: np.where(p == 0, -1.0 + 0 * x, 0.5 - x), lambda x, p: np.where(p == 0, 0 * x, -1.0 + 0 * x))
    assert run(fn, [0.0, 0.4], [0.4, 1.0], 1.0, 0.0) == (0.4, 1)


@settings(max_examples=60, deadline=None)
@given(
    roots=st.lists(st.floats(0.01, 0.99), min_size=1, max_size=4, unique=True),
    scale=st.floats(0.5, 5.0),
)
def test_polynomial_first_root(roots: list[float], scale: float) -> None:
    """f = -scale * prod(x - r_i) * (-1)^n flipped so that f < 0 at 0: first root = min(roots)."""
    rs = sorted(roots)
    coeffs = np.poly(rs) * scale
    sign = -1.0 if np.polyval(coeffs, 0.0) > 0 else 1.0
    c = coeffs * sign
    dc = np.polyder(c)
    n = len(rs)
    lip = float(np.sum(np.abs(dc))) * 1.0 + 1e-9  # |f'| <= sum |coeffs| on [0, 1]
    curv = float(np.sum(np.abs(np.polyder(dc)))) if n > 1 else 0.0
    fn = Fn(lambda x, p: np.polyval(c, x), lambda x, p: np.polyval(dc, x))
    # skip double-ish roots that the resolution cannot separate
    if n > 1 and min(np.diff(rs)) < 1e-3:
        return
    r = run(fn, [0.0], [1.0], lip, curv)
    assert r is not None
    assert r[0] == pytest.approx(rs[0], abs=1e-9)
