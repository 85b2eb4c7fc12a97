"""The incomplete elliptic integral of the second kind E(phi | m) as a kernel (Carlson's forms).

scipy's ``ellipeinc`` cannot be called from compiled code. For |phi| <= pi/2,
E(phi | m) = s R_F(c^2, 1 - m s^2, 1) - (m / 3) s^3 R_D(c^2, 1 - m s^2, 1), s = sin phi, c = cos phi,
and E(phi + k pi | m) = 2 k E(m) + E(phi | m), E(m) = E(pi/2 | m) the complete integral. R_F and R_D
by Carlson's duplication (B. C. Carlson, Numer. Algorithms 10, 1995), run until the series' error
bound is below the rounding of a double; tests/test_elliptic.py checks it against scipy on many points.
Valid for 0 <= m < 1 (the solver's m = nu^2).
"""

from __future__ import annotations

import math

from tdsim.model.jit import kernel

_TOL_F = (3.0 * 1e-17) ** (-1.0 / 6.0)
_TOL_D = (1e-17 / 4.0) ** (-1.0 / 6.0)
"""Carlson's Q = r^(-1/6) max |A0 - x_i| (r the relative error aimed at, about eps / 10)."""


@kernel
def carlson_rf(x: float, y: float, z: float) -> float:
    """R_F(x, y, z) = 1/2 int_0^inf dt / sqrt((t + x)(t + y)(t + z)), x, y, z >= 0, at most one zero."""
    x0, y0 = x, y
    a0 = (x + y + z) / 3.0
    q = _TOL_F * max(abs(a0 - x), abs(a0 - y), abs(a0 - z))
    a = a0
    f = 1.0
    while f * q >= abs(a):
        sx, sy, sz = math.sqrt(x), math.sqrt(y), math.sqrt(z)
        lam = sx * sy + sy * sz + sz * sx
        x, y, z, a = 0.25 * (x + lam), 0.25 * (y + lam), 0.25 * (z + lam), 0.25 * (a + lam)
        f *= 0.25
    big_x = f * (a0 - x0) / a
    big_y = f * (a0 - y0) / a
    big_z = -big_x - big_y
    e2 = big_x * big_y - big_z * big_z
    e3 = big_x * big_y * big_z
    return (1.0 - e2 / 10.0 + e3 / 14.0 + e2 * e2 / 24.0 - 3.0 * e2 * e3 / 44.0) / math.sqrt(a)


@kernel
def carlson_rd(x: float, y: float, z: float) -> float:
    """R_D(x, y, z) = 3/2 int_0^inf dt / ((t + z) sqrt((t + x)(t + y)(t + z))), x, y >= 0 (one may be 0), z > 0."""
    x0, y0 = x, y
    a0 = (x + y + 3.0 * z) / 5.0
    q = _TOL_D * max(abs(a0 - x), abs(a0 - y), abs(a0 - z))
    a = a0
    f = 1.0
    total = 0.0
    while f * q >= abs(a):
        sx, sy, sz = math.sqrt(x), math.sqrt(y), math.sqrt(z)
        lam = sx * sy + sy * sz + sz * sx
        total += f / (sz * (z + lam))
        x, y, z, a = 0.25 * (x + lam), 0.25 * (y + lam), 0.25 * (z + lam), 0.25 * (a + lam)
        f *= 0.25
    big_x = f * (a0 - x0) / a
    big_y = f * (a0 - y0) / a
    big_z = -(big_x + big_y) / 3.0
    xy, z2 = big_x * big_y, big_z * big_z
    e2 = xy - 6.0 * z2
    e3 = (3.0 * xy - 8.0 * z2) * big_z
    e4 = 3.0 * (xy - z2) * z2
    e5 = xy * z2 * big_z
    series = (
        1.0
        - 3.0 * e2 / 14.0
        + e3 / 6.0
        + 9.0 * e2 * e2 / 88.0
        - 3.0 * e4 / 22.0
        - 9.0 * e2 * e3 / 52.0
        + 3.0 * e5 / 26.0
    )
    return f * series / (a * math.sqrt(a)) + 3.0 * total


@kernel
def ellipeinc(phi: float, m: float) -> float:
    """E(phi | m) = int_0^phi sqrt(1 - m sin^2 t) dt, for every phi and 0 <= m < 1."""
    k = math.floor(phi / math.pi + 0.5)
    r = phi - k * math.pi  # in [-pi/2, pi/2]
    s, c = math.sin(r), math.cos(r)
    s2 = s * s
    y = 1.0 - m * s2
    part = s * carlson_rf(c * c, y, 1.0) - (m / 3.0) * s * s2 * carlson_rd(c * c, y, 1.0)
    if k == 0.0:
        return part
    complete = carlson_rf(0.0, 1.0 - m, 1.0) - (m / 3.0) * carlson_rd(0.0, 1.0 - m, 1.0)
    return 2.0 * k * complete + part
