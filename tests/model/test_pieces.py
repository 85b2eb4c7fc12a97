"""Reach kinds (tdsim.model.engagement.Kind) and the piece functions (tdsim.model.solver.pieces), laid out by
tdsim.model.solver.layout.

Every piece function's derivative matches finite differences, and each equals an independent
construction: the straight pieces tau from Eq. 4 written out again minus the leg time from the
quadratic of the co-moving frame; the polygon pieces tau minus the sum of the relative leg times
along the plan's own waypoints; the infimum pieces tau minus the tangent leg and
`arc_time` below (scipy's elliptic integral). The plans are checked end to end against
independent rebuilds in test_engagement.py.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import event, given, settings
from hypothesis import strategies as st
from scipy.integrate import quad
from scipy.special import ellipeinc

from tdsim.model import engagement as eng
from tdsim.model import geometry as geo
from tdsim.model.engagement import KINDS_INF, KINDS_SAFE, Kind
from tdsim.model.params import GameParams
from tdsim.model.solver import game, layout, pieces, plan, solve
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
    assert Kind.INF_CCW.method == Kind.INF_CW.method == ""  # bounds, never flown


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


def _layout(
    g: np.ndarray, r_a: float, q0: tuple[float, float], rho0: float, fn: int, sign: float, phi_lo: float
) -> tuple[list[float], list[float], np.ndarray, float]:
    """(lo, hi, table, qy in the side's frame) of the pieces of function fn on [phi_lo, pi]."""
    a = g[game.RHO_A]
    vis, rest = np.empty((3, 2)), np.empty((4, 2))
    psi0, omega = math.atan2(q0[1], q0[0]), math.acos(min(1.0, a / rho0))
    nv, nr = layout.visible(psi0, omega, phi_lo, math.pi, vis, rest)
    rows = int(g[game.SIDES]) + 64
    lo, hi, table = np.empty(rows), np.empty(rows), np.zeros((rows, 4))
    qy = q0[1] if sign > 0 else -q0[1]
    if fn == pieces.LEG:
        for i in range(nv):
            table[i, :3] = q0[0], q0[1], 0.0
        return vis[:nv, 0].tolist(), vis[:nv, 1].tolist(), table, qy
    if fn == pieces.INFIMUM:
        n = layout.infimum_pieces(g, q0[0], qy, rho0, rest, nr, lo, hi, table)
    else:
        n = layout.polygon_pieces(g, r_a, q0[0], qy, rho0, sign, rest, nr, math.pi, lo, hi, table)
    return lo[: max(n, 0)].tolist(), hi[: max(n, 0)].tolist(), table, qy


@given(admissible_params(), unit_floats(), angles(), unit_floats())
@settings(max_examples=80, deadline=None)
def test_piece_functions_against_independent_constructions(p: GameParams, fr: float, psi: float, fd: float) -> None:
    lo_r, _ = p.surface_radial_range
    r_a = lo_r + fr * (p.spawn_radius - lo_r)
    d = p.sensing_radius * (1.05 + 4.0 * fd)
    q0 = (d * math.cos(psi), d * math.sin(psi))
    g = game.game_array(p, eng.DEFAULT_PLANNER)
    phi_lo = float(solve.lowest_offset(g, r_a))
    nu, a = p.speed_ratio, p.sensing_radius
    scale = 1.0 + (r_a + d) / nu
    for fn, sign, kind in (
        (pieces.LEG, 1.0, solve.STRAIGHT),
        (pieces.POLYGON, 1.0, solve.DETOUR_CCW),
        (pieces.POLYGON, -1.0, solve.DETOUR_CW),
        (pieces.INFIMUM, 1.0, solve.INF_CCW),
        (pieces.INFIMUM, -1.0, solve.INF_CW),
    ):
        lo, hi, table, qy = _layout(g, r_a, q0, d, fn, sign, phi_lo)
        if lo:
            event(f"{fn}/{sign}: pieces")
        for i in sorted(set(np.linspace(0, len(lo) - 1, min(len(lo), 6)).astype(int).tolist())):
            x0, x1 = lo[i], hi[i]
            if x1 - x0 < 1e-9:
                continue
            for x in np.linspace(x0, x1, 5)[1:-1].tolist():
                v, dv, _aux = pieces.evaluate(fn, x, i, table, g, r_a, sign, q0[0], qy)
                h = 1e-6 * max(1e-3, x1 - x0)
                if x0 < x - h and x + h < x1:
                    up = pieces.evaluate(fn, x + h, i, table, g, r_a, sign, q0[0], qy)[0]
                    down = pieces.evaluate(fn, x - h, i, table, g, r_a, sign, q0[0], qy)[0]
                    assert dv == pytest.approx((up - down) / (2.0 * h), rel=1e-4, abs=1e-4), (fn, sign, x)
                tau = float(geo.surface_tau(p, r_a, x))
                if fn == pieces.LEG:
                    ref = float(independent_straight(p, r_a, q0, np.array([x]))[0])
                elif fn == pieces.POLYGON:
                    pts = plan.waypoints(g, q0[0], q0[1], d, x, kind).tolist()
                    ref = tau - sum(
                        geo.relative_leg_time(b[0] - s[0], b[1] - s[1], nu) for s, b in itertools.pairwise(pts)
                    )
                else:
                    psi0 = math.atan2(qy, q0[0])
                    pt = psi0 + math.acos(min(1.0, a / d))
                    u = psi0 + (sign * x - psi0) % (2.0 * math.pi)
                    tangent = geo.relative_leg_time(a * math.cos(pt) - q0[0], a * math.sin(pt) - qy, nu)
                    ref = tau - (tangent + arc_time(nu, a, pt, u))
                assert v == pytest.approx(ref, abs=1e-10 * scale), (fn, sign, x)


def arc_time(nu: float, radius: float, psi_a: float, psi_b: float) -> float:
    """Infimum time to slide counter-clockwise along the circle |q| = radius from psi_a to psi_b
    (co-moving frame, intruder velocity (-nu, 0)): along the tangent e = (-sin psi, cos psi) the top
    relative speed is s = -nu sin psi + sqrt(1 - nu^2 cos^2 psi), so T = radius/(1-nu^2) *
    [E(psi_b + pi/2 | nu^2) - E(psi_a + pi/2 | nu^2) + nu (cos psi_a - cos psi_b)], by scipy's
    elliptic integral: the reference of the INFIMUM pieces (which use the solver's own kernel)."""
    m = nu * nu
    e = float(ellipeinc(psi_b + math.pi / 2, m) - ellipeinc(psi_a + math.pi / 2, m))
    return radius / (1.0 - m) * (e + nu * (math.cos(psi_a) - math.cos(psi_b)))


# --------------------------------------------------------------------------------------
# arc_time
# --------------------------------------------------------------------------------------


def arc_time_quad(nu: float, radius: float, psi_a: float, psi_b: float) -> float:
    def inv_speed(psi: float) -> float:
        s = -nu * math.sin(psi) + math.sqrt(1 - nu * nu * math.cos(psi) ** 2)
        return radius / s

    # pieces of at most a quarter turn keep quad well inside its comfort zone
    edges = np.linspace(psi_a, psi_b, max(2, math.ceil((psi_b - psi_a) / (math.pi / 2)) + 1))
    return sum(quad(inv_speed, lo, hi, limit=200, epsabs=0.0, epsrel=1e-11)[0] for lo, hi in itertools.pairwise(edges))


@settings(max_examples=150, deadline=None)
@given(
    st.floats(0.05, 0.95),
    st.floats(0.1, 10.0),
    st.floats(-10.0, 10.0),
    st.one_of(st.just(0.0), st.floats(1e-6, 15.0)),  # quad warns on spans ~1e-13
)
def test_arc_time_quadrature(nu, radius, psi_a, span) -> None:
    psi_b = psi_a + span
    ref = arc_time_quad(nu, radius, psi_a, psi_b)
    res = arc_time(nu, radius, psi_a, psi_b)
    assert res == pytest.approx(ref, rel=1e-9, abs=1e-12 * radius)
    assert res >= 0.0


def test_arc_time_exact() -> None:
    nu, r = 0.75, 2.0
    assert arc_time(nu, r, 1.0, 1.0) == pytest.approx(0.0, abs=1e-15)
    # a full turn: the nu sin(psi) part integrates to zero, leaving 4 E(nu^2) / (1 - nu^2)
    from scipy.special import ellipe

    full = r * 4.0 * float(ellipe(nu * nu)) / (1 - nu * nu)
    for start in (-2.0, 0.0, 0.7, 5.0):
        assert arc_time(nu, r, start, start + 2 * math.pi) == pytest.approx(full, rel=1e-12)
    # additivity over consecutive arcs
    assert arc_time(nu, r, -1.0, 8.0) == pytest.approx(
        arc_time(nu, r, -1.0, 2.5) + arc_time(nu, r, 2.5, 8.0), rel=1e-12
    )
