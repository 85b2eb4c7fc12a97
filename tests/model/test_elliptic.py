"""The kernels' own special functions against independent ones: the elliptic integral E(phi | m)
(Carlson's forms) against scipy's ``ellipeinc``, and the companion-matrix roots (numpy's LAPACK
``dgeev`` called from the kernel) against numpy's ``eigvals``, on both paths."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.special import ellipeinc

from tdsim.model import jit
from tdsim.model.solver import elliptic, quartic


@pytest.mark.parametrize("compiled", [True, False])
def test_ellipeinc_matches_scipy(compiled: bool) -> None:
    rng = np.random.default_rng(5)
    phis = np.concatenate([rng.uniform(-2.0, 12.0, 3000), [0.0, math.pi / 2, math.pi, 2.5 * math.pi, -math.pi]])
    ms = np.concatenate([rng.uniform(0.0, 0.999, 3000), [0.0, 0.5, 0.9, 0.99, 0.75**2]])
    with jit.solver_path(compiled):
        got = [elliptic.ellipeinc(phi, m) for phi, m in zip(phis.tolist(), ms.tolist(), strict=True)]
    ref = ellipeinc(phis, ms)
    np.testing.assert_allclose(got, ref, rtol=1e-14, atol=1e-14)
    assert elliptic.ellipeinc(0.0, 0.3) == 0.0
    assert elliptic.ellipeinc(1.2, 0.0) == pytest.approx(1.2, abs=1e-16)  # m = 0: E(phi | 0) = phi


def test_carlson_closed_forms() -> None:
    """R_F(0, 1, 1) = pi / 2 and R_D(0, 1, 1) = 3 pi / 4 (Carlson's tables); R_F(x, x, x) = 1 / sqrt(x)."""
    assert elliptic.carlson_rf(0.0, 1.0, 1.0) == pytest.approx(math.pi / 2, rel=1e-15)
    assert elliptic.carlson_rd(0.0, 1.0, 1.0) == pytest.approx(3 * math.pi / 4, rel=1e-15)
    assert elliptic.carlson_rf(4.0, 4.0, 4.0) == pytest.approx(0.5, rel=1e-15)


@pytest.mark.parametrize("compiled", [True, False])
def test_quartic_roots_are_numpys_to_the_last_bit(compiled: bool) -> None:
    rng = np.random.default_rng(11)
    wr, wi = np.empty(4), np.empty(4)
    for _ in range(500):
        co = rng.normal(size=5) * rng.choice([1e-3, 1.0, 1e3], size=5)
        comp = np.zeros((4, 4))
        comp[0] = -co[1:] / co[0]
        comp[1, 0] = comp[2, 1] = comp[3, 2] = 1.0
        with jit.solver_path(compiled):
            assert quartic.roots(co, wr, wi)
        ref = np.linalg.eigvals(comp).astype(complex)
        assert wr.tolist() == ref.real.tolist() and wi.tolist() == ref.imag.tolist()
    assert not quartic.roots(np.array([0.0, 1.0, 2.0, 3.0, 4.0]), wr, wi)  # degenerate
