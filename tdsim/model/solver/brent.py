"""Brent's method (scipy's ``brentq``), ported line by line for the compiled kernels.

scipy's ``brentq`` cannot be called from numba code, and the solver's answers must not move
when they switch paths, so this is the same algorithm as scipy's C routine
(``scipy/optimize/Zeros/brentq.c``), with the same operations in the same order: on the same
function and bracket it evaluates the same points and returns the same float (the tests
compare the two to the last bit on many functions).

It is written in reverse communication, so that a kernel can run it on any function without
passing functions around (numba cannot cache a kernel that takes one): `brent_start` takes
the bracket and its two function values and returns the first point to evaluate; each
`brent_next` takes the value there and returns the next point, until the state's
``STATUS`` is no longer `RUNNING`::

    x = brent_start(state, a, f(a), b, f(b), xtol, rtol, np.int64(maxiter))  # int64: one signature
    while state[STATUS] == RUNNING:
        x = brent_next(state, f(x))
    # CONVERGED: x is the root; SIGN_ERROR: f(a), f(b) same sign; NOT_CONVERGED: maxiter used up

`brentq` runs that loop on a Python callable (the tests' bridge to scipy).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from tdsim.model.jit import kernel

RUNNING, CONVERGED, SIGN_ERROR, NOT_CONVERGED = 0.0, 1.0, 2.0, 3.0
"""Values of ``state[STATUS]``."""

XPRE, XCUR, XBLK, FPRE, FCUR, FBLK, SPRE, SCUR, XTOL, RTOL, ITERATIONS, MAXITER, STATUS = range(13)
STATE_SIZE = 13
"""Slots of the state array (float64): scipy's local variables, the tolerances, the counters."""

DEFAULT_RTOL = 4.0 * float(np.finfo(float).eps)
"""scipy's default (and smallest allowed) relative tolerance."""


@kernel
def brent_start(
    state: np.ndarray, xa: float, fa: float, xb: float, fb: float, xtol: float, rtol: float, maxiter: int | np.int64
) -> float:
    """Begin on the bracket [xa, xb] with fa = f(xa), fb = f(xb); returns the first point to evaluate.

    Pass maxiter as an int64 (``np.int64(100)`` inside a kernel, not ``100``, a distinct literal type):
    one signature for every caller (see `tdsim.model.jit`)."""
    state[XPRE], state[XCUR], state[FPRE], state[FCUR] = xa, xb, fa, fb
    state[XBLK] = state[FBLK] = state[SPRE] = state[SCUR] = 0.0
    state[XTOL], state[RTOL], state[MAXITER], state[ITERATIONS] = xtol, rtol, maxiter, 0.0
    if fa == 0.0:
        state[STATUS] = CONVERGED
        return xa
    if fb == 0.0:
        state[STATUS] = CONVERGED
        return xb
    if math.copysign(1.0, fa) == math.copysign(1.0, fb):  # signbit(fpre) == signbit(fcur)
        state[STATUS] = SIGN_ERROR
        return 0.0
    state[STATUS] = RUNNING
    return _iterate(state)


@kernel
def brent_next(state: np.ndarray, fx: float) -> float:
    """Take f at the point last returned; returns the next point to evaluate (or the answer)."""
    state[FCUR] = fx
    return _iterate(state)


@kernel
def _iterate(state: np.ndarray) -> float:
    """One pass of scipy's loop body, from the top to the next function evaluation."""
    if state[ITERATIONS] >= state[MAXITER]:
        state[STATUS] = NOT_CONVERGED
        return state[XCUR]
    state[ITERATIONS] += 1.0
    xpre, xcur, xblk = state[XPRE], state[XCUR], state[XBLK]
    fpre, fcur, fblk = state[FPRE], state[FCUR], state[FBLK]
    spre, scur = state[SPRE], state[SCUR]
    xtol, rtol = state[XTOL], state[RTOL]
    if fpre != 0.0 and fcur != 0.0 and math.copysign(1.0, fpre) != math.copysign(1.0, fcur):
        xblk = xpre
        fblk = fpre
        spre = scur = xcur - xpre
    if abs(fblk) < abs(fcur):
        xpre = xcur
        xcur = xblk
        xblk = xpre
        fpre = fcur
        fcur = fblk
        fblk = fpre
    delta = (xtol + rtol * abs(xcur)) / 2.0
    sbis = (xblk - xcur) / 2.0
    if fcur == 0.0 or abs(sbis) < delta:
        state[XPRE], state[XCUR], state[XBLK] = xpre, xcur, xblk
        state[FPRE], state[FCUR], state[FBLK] = fpre, fcur, fblk
        state[STATUS] = CONVERGED
        return xcur
    if abs(spre) > delta and abs(fcur) < abs(fpre):
        if xpre == xblk:
            stry = -fcur * (xcur - xpre) / (fcur - fpre)  # interpolate
        else:
            dpre = (fpre - fcur) / (xpre - xcur)  # extrapolate
            dblk = (fblk - fcur) / (xblk - xcur)
            stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre))
        if 2.0 * abs(stry) < min(abs(spre), 3.0 * abs(sbis) - delta):
            spre = scur  # good short step
            scur = stry
        else:
            spre = sbis  # bisect
            scur = sbis
    else:
        spre = sbis  # bisect
        scur = sbis
    xpre = xcur
    fpre = fcur
    if abs(scur) > delta:
        xcur += scur
    else:
        xcur += delta if sbis > 0.0 else -delta
    state[XPRE], state[XCUR], state[XBLK] = xpre, xcur, xblk
    state[FPRE], state[FCUR], state[FBLK] = fpre, fcur, fblk
    state[SPRE], state[SCUR] = spre, scur
    return xcur


def brentq(
    f: Callable[[float], float],
    a: float,
    b: float,
    xtol: float = 2e-12,
    rtol: float = DEFAULT_RTOL,
    maxiter: int = 100,
) -> tuple[float, int, float]:
    """(root, function calls, status) of the port on a Python callable, with scipy's defaults."""
    state = np.zeros(STATE_SIZE)
    calls = 2
    # plain floats and an int64: the one signature the solve kernel compiles (see jit.warm)
    a, b, xtol, rtol = float(a), float(b), float(xtol), float(rtol)
    x = brent_start(state, a, float(f(a)), b, float(f(b)), xtol, rtol, np.int64(maxiter))
    while state[STATUS] == RUNNING:
        x = brent_next(state, float(f(x)))
        calls += 1
    return float(x), calls, float(state[STATUS])
