"""The ported Brent's method (tdsim.model.solver.brent) against scipy's brentq, to the last bit."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq as scipy_brentq

from tdsim.model.solver import brent


def _functions(rng: np.random.Generator) -> list[tuple[str, object, float, float]]:
    """Bracketed test functions of several shapes: smooth, flat, steep, kinked, discontinuous."""
    out = []
    for _ in range(50):
        r = rng.uniform(-3.0, 3.0, 3)
        s = rng.uniform(0.1, 5.0)
        lo, hi = float(r[0] - rng.uniform(0.01, 4.0)), float(r[0] + rng.uniform(0.01, 4.0))
        c = float(r[0])
        out += [
            ("cubic", lambda x, r=r: (x - r[0]) * ((x - r[1]) ** 2 + 0.1) * (1.0 + 0.0 * r[2]), lo, hi),
            ("tanh", lambda x, c=c, s=s: math.tanh(s * (x - c)) - 1e-3 * s, lo - 1.0, hi + 1.0),
            ("exp", lambda x, c=c, s=s: math.exp(s * (x - c)) - 1.0, lo, hi),
            ("flat", lambda x, c=c: (x - c) ** 5, lo, hi),
            ("kink", lambda x, c=c, s=s: abs(x - c - 0.3) * s - 0.3 * s, lo, hi + 0.3),
            ("step", lambda x, c=c: -1.0 if x < c else 2.0, lo, hi),
            ("trig", lambda x, c=c, s=s: math.sin(x - c) + 1e-9 * s, -1.0 + c, 1.0 + c),
            ("tiny", lambda x, c=c: 1e-300 * (x - c), lo, hi),
        ]
    return out


TOLERANCES = [(2e-12, brent.DEFAULT_RTOL), (1e-14, brent.DEFAULT_RTOL), (1e-6, 1e-10), (1e-300, brent.DEFAULT_RTOL)]


def test_port_matches_scipy_to_the_last_bit() -> None:
    rng = np.random.default_rng(7)
    checked = 0
    for name, f, lo, hi in _functions(rng):
        if (f(lo) < 0.0) == (f(hi) < 0.0) or f(lo) == 0.0 or f(hi) == 0.0:
            continue
        for xtol, rtol in TOLERANCES:
            for a, b in ((lo, hi), (hi, lo)):
                want, info = scipy_brentq(f, a, b, xtol=xtol, rtol=rtol, full_output=True, disp=False)
                got, calls, status = brent.brentq(f, a, b, xtol, rtol)
                assert (status == brent.CONVERGED) == info.converged, name
                assert got == want, (name, a, b, xtol, got, want)  # bit for bit
                assert calls == info.function_calls, name
                checked += 1
    assert checked > 1200


def test_exact_zero_at_an_end_and_sign_errors() -> None:
    assert brent.brentq(lambda x: x - 1.0, 1.0, 3.0) == (1.0, 2, brent.CONVERGED)
    assert brent.brentq(lambda x: x - 3.0, 1.0, 3.0) == (3.0, 2, brent.CONVERGED)
    assert brent.brentq(lambda x: x * x + 1.0, -1.0, 1.0)[2] == brent.SIGN_ERROR
    with pytest.raises(ValueError):
        scipy_brentq(lambda x: x * x + 1.0, -1.0, 1.0)


def test_iteration_limit_reported_like_scipy() -> None:
    f = lambda x: x**3 - 2.0 * x - 5.0  # noqa: E731
    want = scipy_brentq(f, 2.0, 3.0, xtol=1e-300, rtol=brent.DEFAULT_RTOL, maxiter=3, full_output=True, disp=False)
    got, calls, status = brent.brentq(f, 2.0, 3.0, 1e-300, brent.DEFAULT_RTOL, maxiter=3)
    assert status == brent.NOT_CONVERGED and not want[1].converged
    assert got == want[0] and calls == want[1].function_calls
