"""Reach kinds and piece functions (tdsim.model.pieces), laid out by tdsim.model.branch.

The vectorised and scalar evaluations of every piece family agree to rounding, their
derivatives match finite differences, and the straight pieces equal an independent
construction (tau from Eq. 4 written out again minus the leg time from the quadratic of the
co-moving frame). The polygon and infimum families are checked end to end against
independent rebuilds in test_engagement.py.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, event, given, settings

from tdsim.model import engagement as eng
from tdsim.model.branch import Branch
from tdsim.model.params import GameParams
from tdsim.model.pieces import KINDS_INF, KINDS_SAFE, Family, Kind
from tests.support.strategies import admissible_params, angles, unit_floats


def test_kinds_keep_their_strings_and_public_methods() -> None:
    assert KINDS_SAFE == ("straight", "detour-ccw", "detour-cw")
    assert KINDS_INF == ("straight", "inf-ccw", "inf-cw")
    assert {k.value: k.method for k in (Kind.EQ8, *KINDS_SAFE)} == {
        "eq8": "straight",
        "straight": "straight",
        "detour-ccw": "detour-ccw",
        "detour-cw": "detour-cw",
    }
    assert [Kind(k.value) for k in Kind] == list(Kind)
    assert [k.side for k in Kind] == [0, 0, 1, -1, 1, -1]
    assert [k.family for k in Kind] == [Family.LEG] * 2 + [Family.POLYGON] * 2 + [Family.INFIMUM] * 2
    assert Kind.INF_CCW.method == Kind.INF_CW.method == ""  # bounds, never flown
    assert eng.KINDS_SAFE is KINDS_SAFE  # the public name


def independent_straight(p: GameParams, r_a: float, q0: tuple[float, float], phi: np.ndarray) -> np.ndarray:
    """tau(phi) - least time of the straight relative leg q0 -> rho_A u(phi)."""
    nu, a = p.speed_ratio, p.sensing_radius
    alpha = 1.0 / (1.0 - nu * nu)
    ba, k = nu * nu * alpha * a, p.target_radius + nu * alpha * a
    b = ba * np.cos(phi)
    tau = (r_a - (b + np.sqrt(b * b - ba * ba + k * k))) / nu
    dx, dy = a * np.cos(phi) - q0[0], a * np.sin(phi) - q0[1]
    kk = 1.0 - nu * nu
    leg = (-nu * dx + np.sqrt(nu * nu * dx * dx + kk * (dx * dx + dy * dy))) / kk
    return tau - leg  # type: ignore[no-any-return]


@given(admissible_params(), unit_floats(), angles(), unit_floats())
@settings(max_examples=80, deadline=None)
def test_pieces_vec_and_scalar_agree(p: GameParams, fr: float, psi: float, fd: float) -> None:
    lo_r, _ = p.surface_radial_range
    r_a = lo_r + fr * (p.spawn_radius - lo_r)
    d = p.sensing_radius * (1.05 + 4.0 * fd)
    q0 = (d * math.cos(psi), d * math.sin(psi))
    b = Branch(p, r_a, q0, eng.DEFAULT_PLANNER)
    assume(b.exists)
    scale = 1.0 + (r_a + d) / p.speed_ratio
    for kind in Kind:
        lo, hi, f = b.pieces(kind, b.phi_lo, math.pi)
        if lo:
            event(f"{kind.value}: pieces")
        for i in sorted(set(np.linspace(0, len(lo) - 1, min(len(lo), 6)).astype(int).tolist())):
            x0, x1 = lo[i], hi[i]
            if x1 - x0 < 1e-9:
                continue
            xs = np.linspace(x0, x1, 5)[1:-1]
            v, dv, aux = f.vec(xs, np.full(xs.shape, i))
            for x, vv, dd, au in zip(xs.tolist(), v, dv, aux, strict=True):
                sv, sd, sa = f.scalar(x, i)
                assert sv == pytest.approx(vv, abs=1e-12 * scale), (kind, x)
                assert sd == pytest.approx(dd, rel=1e-9, abs=1e-9 * scale), (kind, x)
                assert sa == pytest.approx(au, rel=1e-12), (kind, x)
                h = 1e-6 * max(1e-3, x1 - x0)
                if x0 < x - h and x + h < x1:
                    fd_ = (f.scalar(x + h, i)[0] - f.scalar(x - h, i)[0]) / (2.0 * h)
                    assert sd == pytest.approx(fd_, rel=1e-4, abs=1e-4), (kind, x)
            if kind.family is Family.LEG:
                ref = independent_straight(p, r_a, q0, xs)
                np.testing.assert_allclose(v, ref, rtol=0, atol=1e-11 * scale)
