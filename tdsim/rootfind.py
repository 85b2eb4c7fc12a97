"""Certified search for the first point where a piecewise-Lipschitz function becomes >= 0.

The engagement solver must return the *earliest* feasible engagement, so a root
finder that returns "a" root is not enough. Given a function that is L-Lipschitz
on each of a list of pieces, `first_nonnegative` proves intervals root-free with
the Lipschitz bound (on [x0, x1] with f(x0), f(x1) < 0, f < 0 throughout when
|f(x0)| + |f(x1)| > L (x1 - x0)), subdivides what it cannot prove, and polishes
the first sign change with Brent's method. No sample decides an answer: a
sample only ever proves absence or brackets a root.

Resolution: intervals narrower than ``h_min`` that can be neither proved
root-free nor bracketed are skipped; on them f < L h_min / 2 everywhere, so what
can be missed is a sliver where f exceeds 0 by less than that (about 1e-10 with
the defaults: a plan that would be feasible by less than 1e-10 time units).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy.optimize import brentq

PieceFn = Callable[[np.ndarray, np.ndarray], np.ndarray]
"""f(x, piece) -> values: x and piece (int index) are arrays of equal shape."""


def first_nonnegative(
    lo: np.ndarray,
    hi: np.ndarray,
    f: PieceFn,
    lipschitz: float,
    *,
    samples: int = 5,
    split: int = 8,
    h_min: float = 1e-10,
    xtol: float = 1e-14,
) -> tuple[float, int] | None:
    """Smallest x (and its piece) in the union of [lo[i], hi[i]] with f(x, i) >= 0, or None.

    Pieces must be sorted by lo and disjoint except for shared endpoints; f must
    be ``lipschitz``-Lipschitz in x on each piece (it may jump between pieces).
    """
    n = len(lo)
    if n == 0:
        return None
    t = np.linspace(0.0, 1.0, samples)
    xs = lo[:, None] + (hi - lo)[:, None] * t[None, :]
    pid = np.broadcast_to(np.arange(n)[:, None], xs.shape)
    ys = f(xs.ravel(), pid.ravel()).reshape(xs.shape)
    h = (hi - lo) / (samples - 1)
    y0, y1 = ys[:, :-1], ys[:, 1:]
    proved = (y0 < 0.0) & (y1 < 0.0) & (-(y0 + y1) > lipschitz * h[:, None])
    open_pairs = np.flatnonzero(~proved.ravel())
    m = samples - 1
    for flat in open_pairs:
        i, k = divmod(int(flat), m)
        r = _first_in_pair(
            f, i, float(xs[i, k]), float(xs[i, k + 1]), float(ys[i, k]), float(ys[i, k + 1]),
            lipschitz, split, h_min, xtol,
        )
        if r is not None:
            return r, i
    return None


def _first_in_pair(
    f: PieceFn,
    piece: int,
    x0: float,
    x1: float,
    y0: float,
    y1: float,
    lip: float,
    split: int,
    h_min: float,
    xtol: float,
) -> float | None:
    stack = [(x0, x1, y0, y1)]
    while stack:
        a, b, ya, yb = stack.pop()
        if ya >= 0.0:
            return a
        w = b - a
        if yb >= 0.0:
            if w <= h_min:
                return _polish(f, piece, a, b, xtol)
        elif -(ya + yb) > lip * w or w <= h_min:
            continue  # proved root-free, or below resolution
        inner = np.linspace(a, b, split + 1)[1:-1]
        yi = f(inner, np.full(inner.shape, piece))
        px = [a, *inner.tolist(), b]
        py = [ya, *yi.tolist(), yb]
        for j in range(len(px) - 2, -1, -1):
            stack.append((px[j], px[j + 1], py[j], py[j + 1]))
    return None


def _polish(f: PieceFn, piece: int, x0: float, x1: float, xtol: float) -> float:
    pa = np.array([piece])

    def g(x: float) -> float:
        return float(f(np.array([x]), pa)[0])

    root = float(brentq(g, x0, x1, xtol=xtol, rtol=4 * float(np.finfo(float).eps)))
    # brentq's root may sit a rounding step left of the sign change; step right until
    # f >= 0 so the caller's feasibility promise holds (x1 itself always qualifies).
    for k in range(4):
        x = min(x1, root + k * xtol)
        if g(x) >= 0.0:
            return x
    return x1
