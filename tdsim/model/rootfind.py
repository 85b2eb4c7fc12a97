"""Certified search for the first point where a piecewise-smooth function becomes >= 0.

The engagement solver must return the *earliest* feasible engagement, so a root
finder that returns "a" root is not enough. `first_nonnegative` works on pieces
where f is smooth, with two certificates that need no sample to "decide":

* first order (Lipschitz L): on [x0, x1] with f(x0), f(x1) < 0, f < 0 throughout
  when |f(x0)| + |f(x1)| > L (x1 - x0);
* second order (|f''| <= K on the interval): f(x0 + t) <= f(x0) + f'(x0) t + K t^2/2
  from the left end and likewise from the right, which proves an interval
  root-free even next to a root; and if f' > K h at both ends of a bracket of
  half-width h, f is strictly increasing on it, so its sign change is the only
  root and Brent's method finds it.

Intervals that neither certificate settles are subdivided. Resolution: an
interval narrower than ``h_min`` that is still unsettled is skipped; there
f < L h_min / 2, so what can be missed is a sliver where f exceeds 0 by less than
that (with the engagement solver's L, about 3e-10 time units on the paper's parameters,
proportional to 1/(1-nu) in general).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Protocol

import numpy as np
from scipy.optimize import brentq


class PieceFn(Protocol):
    """f.vec(x, piece) -> (value, derivative, aux) arrays shaped like x; f.scalar(x, i) the same
    for one point (fast path for refinement). ``aux`` feeds the curvature bound (the
    engagement solver passes the distance that bounds f'')."""

    def vec(self, x: np.ndarray, piece: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]: ...

    def scalar(self, x: float, piece: int) -> tuple[float, float, float]: ...


CurvFn = Callable[[float], float]
"""curvature(aux_min) -> bound on |f''| over an interval whose aux values are >= aux_min."""

_TS: dict[int, np.ndarray] = {}


def _linspace01(n: int) -> np.ndarray:
    t = _TS.get(n)
    if t is None:
        t = _TS[n] = np.linspace(0.0, 1.0, n)
    return t


def first_nonnegative(
    lo: Sequence[float] | np.ndarray,
    hi: Sequence[float] | np.ndarray,
    f: PieceFn,
    lipschitz: float,
    curvature: CurvFn,
    aux_slope: float = 0.0,
    *,
    samples: int = 17,
    split: int = 6,
    h_min: float = 1e-10,
    xtol: float = 1e-14,
    head: int = 2,
) -> tuple[float, int] | None:
    """Smallest x (and its piece) in the union of [lo[i], hi[i]] with f(x, i) >= 0, or None.

    Pieces must be sorted by lo and disjoint except for shared endpoints; on each
    piece f must be ``lipschitz``-Lipschitz and |f''| <= curvature(min aux) where
    aux changes at most ``aux_slope`` per unit of x (it may jump between pieces).
    """
    n = len(lo)
    if n == 0:
        return None
    ctx = (f, lipschitz, curvature, aux_slope, split, h_min, xtol)
    # The first pieces are sampled point by point: the answer usually lies in them, and for a
    # handful of points numpy's per-call overhead costs more than the evaluations.
    n_head = min(n, head)
    m = samples - 1
    tl = _linspace01(samples).tolist()
    for i in range(n_head):
        a, w = float(lo[i]), float(hi[i] - lo[i])
        hh = w / m
        prev = (a, *f.scalar(a, i))
        for k in range(1, samples):
            x = a + w * tl[k]
            cur = (x, *f.scalar(x, i))
            if not (prev[1] < 0.0 and cur[1] < 0.0 and -(prev[1] + cur[1]) > lipschitz * hh):
                r = _first_in_pair(i, prev, cur, ctx)
                if r is not None:
                    return r, i
            prev = cur
    if n_head == n:
        return None
    lo, hi = np.asarray(lo[n_head:], dtype=float), np.asarray(hi[n_head:], dtype=float)
    t = _linspace01(samples)
    xs = lo[:, None] + (hi - lo)[:, None] * t[None, :]
    pid = np.broadcast_to(np.arange(n_head, n)[:, None], xs.shape)
    ys, ds, aux = (v.reshape(xs.shape) for v in f.vec(xs.ravel(), pid.ravel()))
    h = (hi - lo) / m
    y0, y1 = ys[:, :-1], ys[:, 1:]
    proved = (y0 < 0.0) & (y1 < 0.0) & (-(y0 + y1) > lipschitz * h[:, None])
    open_pairs = np.flatnonzero(~proved.ravel())
    for flat in open_pairs:
        i, k = divmod(int(flat), m)
        a0 = (float(xs[i, k]), float(ys[i, k]), float(ds[i, k]), float(aux[i, k]))
        a1 = (float(xs[i, k + 1]), float(ys[i, k + 1]), float(ds[i, k + 1]), float(aux[i, k + 1]))
        r = _first_in_pair(n_head + i, a0, a1, ctx)
        if r is not None:
            return r, n_head + i
    return None


Sample = tuple[float, float, float, float]  # x, f, f', aux


def _first_in_pair(piece: int, s0: Sample, s1: Sample, ctx: tuple) -> float | None:
    f, lip, curv, aux_slope, split, h_min, xtol = ctx
    stack = [(s0, s1)]
    while stack:
        p0, p1 = stack.pop()
        x0, y0, d0, u0 = p0
        x1, y1, d1, u1 = p1
        if y0 >= 0.0:
            return x0
        w = x1 - x0
        hh = 0.5 * w
        umin = min(u0, u1) - aux_slope * hh
        k2 = curv(umin) if umin > 0.0 else np.inf
        if y1 >= 0.0:
            # a sign change: unique if f is increasing on the whole bracket
            if (d0 > k2 * hh and d1 > k2 * hh) or w <= h_min:
                return _polish(f, piece, x0, x1, xtol)
        else:
            if -(y0 + y1) > lip * w:
                continue  # first-order certificate
            # written so that a NaN anywhere makes the comparison false: nothing is proved by accident
            if y0 + d0 * hh + 0.5 * k2 * hh * hh < 0.0 and y1 - d1 * hh + 0.5 * k2 * hh * hh < 0.0:
                continue  # second-order certificate (y0, y1 < 0 already)
            if w <= h_min:
                continue  # below resolution
        pts = [p0]
        for fr in _frac(split):
            x = x0 + w * fr
            y, slope, aux = f.scalar(x, piece)
            pts.append((x, y, slope, aux))
        pts.append(p1)
        for j in range(len(pts) - 2, -1, -1):
            stack.append((pts[j], pts[j + 1]))
    return None


_FRAC: dict[int, list[float]] = {}


def _frac(split: int) -> list[float]:
    """Interior fractions 1/split, ..., (split-1)/split (cached)."""
    fr = _FRAC.get(split)
    if fr is None:
        fr = _FRAC[split] = [i / split for i in range(1, split)]
    return fr


def _polish(f: PieceFn, piece: int, x0: float, x1: float, xtol: float) -> float:
    return polish_first(lambda x: f.scalar(x, piece)[0], x0, x1, xtol)


def polish_first(g: Callable[[float], float], x0: float, x1: float, xtol: float = 1e-14) -> float:
    """The sign change of g in a bracket [x0, x1] with g(x0) < 0 <= g(x1), returned as a point
    where g >= 0 (Brent's method, then stepped right past rounding). The caller guarantees the
    bracket holds exactly one sign change."""
    if g(x0) >= 0.0:
        return x0
    if g(x1) < 0.0:
        # the vectorised and scalar evaluations disagree by rounding at the bracket's end:
        # the sign change is there, to within one rounding step
        return x1
    root = float(brentq(g, x0, x1, xtol=xtol, rtol=4 * float(np.finfo(float).eps)))
    # brentq's root may sit a rounding step left of the sign change; step right until
    # g >= 0 so the caller's feasibility promise holds (x1 itself always qualifies).
    for k in range(4):
        x = min(x1, root + k * xtol)
        if g(x) >= 0.0:
            return x
    return x1
