"""Tests of tdsim.geometry: exact cases and hypothesis properties over the admissible space.

Every reference in here is computed independently of the function under test (the paper's
equations written out again, dense sampling, numerical quadrature or a brute-force search).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st

from tdsim.model import geometry as g
from tdsim.model.params import PAPER_PARAMS, GameParams
from tdsim.model.solver import formulas
from tests.support.strategies import admissible_params, angles, unit_floats

P = PAPER_PARAMS
EPS = 2.0**-52
RESTRICTED = settings(max_examples=60, deadline=None)
QUICK = settings(max_examples=150, deadline=None)


def coords(lim: float = 20.0) -> st.SearchStrategy[float]:
    return st.floats(min_value=-lim, max_value=lim, allow_nan=False, allow_infinity=False)


def points(lim: float = 20.0) -> st.SearchStrategy[tuple[float, float]]:
    return st.tuples(coords(lim), coords(lim))


def dist(p: tuple[float, float], q: tuple[float, float]) -> float:
    return math.hypot(p[0] - q[0], p[1] - q[1])


def norm(p: tuple[float, float]) -> float:
    return math.hypot(p[0], p[1])


def coeffs(nu: float) -> tuple[float, float, float]:
    """(alpha, gamma, beta) of Eq. (3), written out again."""
    alpha = 1.0 / (1.0 - nu * nu)
    return alpha, nu * alpha, nu * nu * alpha


def lerp(lo: float, hi: float, f: float) -> float:
    return lo + (hi - lo) * f


# --------------------------------------------------------------------------------------
# small helpers
# --------------------------------------------------------------------------------------


def test_unit_and_wrap_angle() -> None:
    assert g.unit(0.0) == (1.0, 0.0)
    ux, uy = g.unit(math.pi / 2)
    assert ux == pytest.approx(0.0, abs=1e-16)
    assert uy == 1.0
    assert g.wrap_angle(math.pi) == pytest.approx(math.pi)
    assert g.wrap_angle(-math.pi) == pytest.approx(math.pi)
    assert g.wrap_angle(3 * math.pi / 2) == pytest.approx(-math.pi / 2)
    assert g.wrap_angle(0.0) == 0.0


@QUICK
@given(st.floats(min_value=-100.0, max_value=100.0))
def test_wrap_angle_range(theta: float) -> None:
    w = g.wrap_angle(theta)
    assert -math.pi < w <= math.pi
    assert math.cos(w) == pytest.approx(math.cos(theta), abs=1e-12)
    assert math.sin(w) == pytest.approx(math.sin(theta), abs=1e-12)


# --------------------------------------------------------------------------------------
# Apollonius circle (Eq. 3)
# --------------------------------------------------------------------------------------


def test_apollonius_exact_paper() -> None:
    # intruder (5, 0), defender (6, 0): centre alpha*5 - beta*6 = (80 - 54)/7, radius 12/7
    cx, cy, rc = g.apollonius_circle(P, (5.0, 0.0), (6.0, 0.0))
    assert cx == pytest.approx(26.0 / 7.0, rel=1e-15)
    assert cy == 0.0
    assert rc == pytest.approx(12.0 / 7.0, rel=1e-15)


@QUICK
@given(admissible_params(), points(), points())
def test_apollonius_circle_equal_arrival(p: GameParams, x_a, x_d) -> None:
    sep = dist(x_a, x_d)
    assume(sep > 1e-3)
    nu = p.speed_ratio
    cx, cy, rc = g.apollonius_circle(p, x_a, x_d)
    assert rc == pytest.approx(nu / (1 - nu * nu) * sep, rel=1e-12)
    thetas = np.linspace(0.0, 2.0 * math.pi, 257)
    xs = cx + rc * np.cos(thetas)
    ys = cy + rc * np.sin(thetas)
    to_a = np.hypot(xs - x_a[0], ys - x_a[1])
    to_d = np.hypot(xs - x_d[0], ys - x_d[1])
    # |x - x_A| = nu |x - x_D|: intruder (speed nu) and defender (speed 1) arrive together
    scale = max(norm(x_a), norm(x_d), sep) * p.alpha
    np.testing.assert_allclose(to_a, nu * to_d, rtol=1e-9, atol=1e-12 * scale)
    # the intruder is inside its disc, the defender outside
    assert dist(x_a, (cx, cy)) < rc < dist(x_d, (cx, cy))


# --------------------------------------------------------------------------------------
# Engagement surface (Eq. 4) and capture on the capture circle (Eq. 10)
# --------------------------------------------------------------------------------------


def eq4_sin2(p: GameParams, r_a: float, tau: float) -> float:
    """Eq. (4) of the paper, written out with the paper's symbols."""
    r_t, rho_a, nu = p.target_radius, p.sensing_radius, p.speed_ratio
    _, gamma, beta = coeffs(nu)
    r = r_a - tau * nu
    return ((r_t + gamma * rho_a) ** 2 - (r - beta * rho_a) ** 2) / (4 * beta * rho_a * r)


@QUICK
@given(admissible_params(), angles(), angles())
def test_surface_engagement_is_tangent_and_captures(p: GameParams, phi: float, theta_a: float) -> None:
    r_t, rho_a = p.target_radius, p.sensing_radius
    rp = float(g.surface_radius(p, phi))
    x_a = (rp * math.cos(theta_a), rp * math.sin(theta_a))
    x_d = (x_a[0] + rho_a * math.cos(theta_a + phi), x_a[1] + rho_a * math.sin(theta_a + phi))
    cx, cy, rc = g.apollonius_circle(p, x_a, x_d)
    scale = p.capture_radius
    # tangent to the target
    assert math.hypot(cx, cy) - rc == pytest.approx(r_t, rel=1e-9, abs=1e-9 * scale)
    out = g.classify_contact(p, x_a, x_d)
    assert out.outcome == "capture"
    assert abs(out.clearance) <= 1e-9 * scale
    assert norm(out.point) == pytest.approx(p.capture_radius, rel=1e-9)
    assert out.point == pytest.approx(g.capture_point(p, x_a, x_d), abs=1e-12 * scale)
    # the capture point is on the Apollonius circle
    assert dist(out.point, (cx, cy)) == pytest.approx(rc, rel=1e-9, abs=1e-12 * scale)
    # duration: consistent with capture_duration and with surface_engagement_outcome
    assert out.duration == pytest.approx(g.capture_duration(p, x_a, x_d), rel=1e-9)
    d, dur = g.surface_engagement_outcome(p, phi)
    assert dur == pytest.approx(out.duration, rel=1e-9)
    # d = theta_e - theta_C, with theta_e = theta_A + phi the engagement direction
    expected_d = (theta_a + phi) - math.atan2(cy, cx)
    assert math.cos(d - expected_d) == pytest.approx(1.0, abs=1e-12)
    # sin^2(phi/2) of the offset satisfies Eq. (4) at tau = 0
    assert math.sin(phi / 2) ** 2 == pytest.approx(eq4_sin2(p, rp, 0.0), abs=1e-9)


@QUICK
@given(admissible_params(), angles())
def test_surface_phi_inverts_surface_radius(p: GameParams, phi: float) -> None:
    r = float(g.surface_radius(p, phi))
    back = g.surface_phi(p, r)
    assert 0.0 <= back <= math.pi
    # asin(sqrt(.)) is ill-conditioned at both ends (phi = 0, pi): the rounding error of
    # sin^2(phi/2) (a difference of squares of size k^2) is magnified to its square root.
    _, gamma, beta = coeffs(p.speed_ratio)
    k = p.target_radius + gamma * p.sensing_radius
    ds2 = 64 * EPS * k * k / (4 * beta * p.sensing_radius * r)
    assert math.sin(back / 2) ** 2 == pytest.approx(math.sin(phi / 2) ** 2, abs=ds2)
    assert abs(back - abs(phi)) <= 2.0 * math.sqrt(ds2) + 1e-12


@QUICK
@given(admissible_params(), unit_floats(), st.floats(min_value=0.0, max_value=50.0))
def test_surface_sin2_matches_eq4(p: GameParams, f: float, tau: float) -> None:
    lo, hi = p.surface_radial_range
    r = lerp(0.5 * lo, 1.5 * hi, f)  # also outside the radial range: Eq. (4) is just a formula
    r_a = r + p.speed_ratio * tau
    ref = eq4_sin2(p, r_a, tau)
    assert g.surface_sin2(p, r) == pytest.approx(ref, rel=1e-9, abs=1e-9)


@QUICK
@given(admissible_params())
def test_surface_sin2_range_ends(p: GameParams) -> None:
    lo, hi = p.surface_radial_range
    assert g.surface_sin2(p, lo) == pytest.approx(1.0, abs=1e-9)
    assert g.surface_sin2(p, hi) == pytest.approx(0.0, abs=1e-9)
    assert g.surface_phi(p, lo) == pytest.approx(math.pi, abs=1e-4)
    assert g.surface_phi(p, hi) == pytest.approx(0.0, abs=1e-4)
    for r in np.linspace(lo, hi, 33)[1:-1]:
        assert 0.0 < g.surface_sin2(p, float(r)) < 1.0
    assert g.surface_sin2(p, hi * (1 + 1e-6)) < 0.0
    assert g.surface_sin2(p, lo * (1 - 1e-6)) > 1.0
    with pytest.raises(ValueError, match="engagement surface exists only"):
        g.surface_phi(p, hi * (1 + 1e-6))
    with pytest.raises(ValueError, match="engagement surface exists only"):
        g.surface_phi(p, lo * (1 - 1e-6))


@QUICK
@given(admissible_params())
def test_surface_radius_monotone_and_ends(p: GameParams) -> None:
    lo, hi = p.surface_radial_range
    phi = np.linspace(0.0, math.pi, 1001)
    r = g.surface_radius(p, phi)
    assert np.all(np.diff(r) < 0.0)
    assert r[0] == pytest.approx(hi, rel=1e-13)
    assert r[-1] == pytest.approx(lo, rel=1e-13)
    # even in phi
    np.testing.assert_allclose(g.surface_radius(p, -phi), r, rtol=1e-15)
    # scalar calls agree with the array call
    assert float(g.surface_radius(p, 1.0)) == pytest.approx(float(g.surface_radius(p, np.array([1.0]))[0]), rel=1e-15)


def test_surface_radius_paper_ends() -> None:
    assert float(g.surface_radius(P, 0.0)) == pytest.approx(7.0, rel=1e-15)
    assert float(g.surface_radius(P, math.pi)) == pytest.approx(4.0 + 3.0 / 7.0, rel=1e-15)
    # phi = pi/2: r'^2 = (r_T + gamma rho_A)^2 - beta^2 rho_A^2 = (40/7)^2 - (9/7)^2
    assert float(g.surface_radius(P, math.pi / 2)) == pytest.approx(math.sqrt(40.0**2 - 9.0**2) / 7.0, rel=1e-14)


@QUICK
@given(admissible_params(), angles(), angles(), unit_floats())
def test_surface_point_roundtrip(p: GameParams, theta_a: float, phi: float, f: float) -> None:
    hi = p.surface_radial_range[1]
    r_a = lerp(hi, p.spawn_radius, f)
    x_a = (r_a * math.cos(theta_a), r_a * math.sin(theta_a))
    tau, xa, xd = g.surface_point(p, x_a, phi)
    assert tau >= -1e-12 * p.spawn_radius
    tau = max(tau, 0.0)
    assert norm(xa) == pytest.approx(r_a - p.speed_ratio * tau, rel=1e-12)
    assert dist(xa, xd) == pytest.approx(p.sensing_radius, rel=1e-12)
    assert g.surface_tau(p, r_a, phi) == pytest.approx(tau, rel=1e-12, abs=1e-12)
    # tau back to the engagement (Eq. 4 solved for phi on the branch), up to the end-point conditioning of surface_phi
    branch = 1 if phi >= 0 else -1
    _, xa2, xd2 = g.surface_point(p, x_a, branch * g.surface_phi(p, r_a - p.speed_ratio * tau))
    assert xa2 == pytest.approx(xa, abs=1e-9 * p.spawn_radius)
    assert xd2 == pytest.approx(xd, abs=1e-6 * p.spawn_radius)


# --------------------------------------------------------------------------------------
# Capture duration (section IV remark)
# --------------------------------------------------------------------------------------


def paper_printed_duration(p: GameParams, theta_e: float, theta_c: float) -> float:
    """The expression as printed in the paper (section IV): '+ 2 nu cos'."""
    nu = p.speed_ratio
    return p.alpha * p.sensing_radius * math.sqrt(1 + nu * nu + 2 * nu * math.cos(theta_e - theta_c))


@QUICK
@given(admissible_params(), points(), points())
def test_capture_duration_equal_arrival(p: GameParams, x_a, x_d) -> None:
    assume(dist(x_a, x_d) > 1e-3)
    cx, cy, _ = g.apollonius_circle(p, x_a, x_d)
    assume(math.hypot(cx, cy) > 1e-6)
    x_p = g.capture_point(p, x_a, x_d)
    t = g.capture_duration(p, x_a, x_d)
    assert t == pytest.approx(dist(x_p, x_a) / p.speed_ratio, rel=1e-9)
    assert t == pytest.approx(dist(x_p, x_d), rel=1e-9)
    # x_p is the point of the circle farthest from the target centre
    assert norm(x_p) == pytest.approx(math.hypot(cx, cy) + p.gamma * dist(x_a, x_d), rel=1e-12)


def test_capture_point_apollonius_centre_at_origin() -> None:
    p = GameParams(target_radius=1.0, sensing_radius=0.1, tsr_width=5.0, speed_ratio=0.5)
    x_a, x_d = (3.0, 0.0), (12.0, 0.0)  # x_C = (4/3) x_A - (1/3) x_D = 0 exactly
    cx, cy, rc = g.apollonius_circle(p, x_a, x_d)
    assert (cx, cy, rc) == (0.0, 0.0, 6.0)
    assert g.classify_contact(p, x_a, x_d).outcome == "breach"  # handled there
    # every point of the circle is then equally far from the target: any of them will do,
    # but it must be a point of the circle and the chase must last equally for both agents
    x_p = g.capture_point(p, x_a, x_d)
    assert norm(x_p) == pytest.approx(rc)
    t = g.capture_duration(p, x_a, x_d)
    assert t == pytest.approx(dist(x_p, x_d))
    assert t == pytest.approx(dist(x_p, x_a) / p.speed_ratio)


@QUICK
@given(admissible_params(), angles(), angles(), unit_floats())
def test_capture_duration_contact_at_sensing_distance(p: GameParams, theta_a: float, theta_e: float, f: float) -> None:
    r_a = lerp(p.target_radius, p.spawn_radius, f)
    a = p.sensing_radius
    x_a = (r_a * math.cos(theta_a), r_a * math.sin(theta_a))
    x_d = (x_a[0] + a * math.cos(theta_e), x_a[1] + a * math.sin(theta_e))
    cx, cy, _ = g.apollonius_circle(p, x_a, x_d)
    theta_c = math.atan2(cy, cx)
    nu = p.speed_ratio
    alpha = 1.0 / (1.0 - nu * nu)
    ref = alpha * a * math.sqrt(1 + nu * nu - 2 * nu * math.cos(theta_e - theta_c))
    assert g.capture_duration_remark(p, theta_e, theta_c) == pytest.approx(ref, rel=1e-12)
    assert g.capture_duration(p, x_a, x_d) == pytest.approx(ref, rel=1e-9)
    assert a / (1 + nu) * (1 - 1e-12) <= ref <= a / (1 - nu) * (1 + 1e-12)


@QUICK
@given(admissible_params(), angles(), unit_floats())
def test_frontal_engagement_duration(p: GameParams, theta_a: float, f: float) -> None:
    r_a = lerp(p.target_radius, p.spawn_radius, f)
    a, nu = p.sensing_radius, p.speed_ratio
    x_a = (r_a * math.cos(theta_a), r_a * math.sin(theta_a))
    theta_e = theta_a + math.pi  # defender straight ahead, between intruder and target
    x_d = (x_a[0] + a * math.cos(theta_e), x_a[1] + a * math.sin(theta_e))
    expected = a / (1 - nu)
    assert g.capture_duration(p, x_a, x_d) == pytest.approx(expected, rel=1e-9)
    assert g.capture_duration_remark(p, theta_e, theta_a) == pytest.approx(expected, rel=1e-12)
    # the paper's printed '+ 2 nu cos' gives rho_A / (1 + nu) here instead: an erratum
    printed = paper_printed_duration(p, theta_e, theta_a)
    assert printed == pytest.approx(a / (1 + nu), rel=1e-12)
    assert abs(printed - expected) > 0.05 * expected


def test_paper_printed_duration_does_not_match() -> None:
    """The erratum: the section-IV remark prints sqrt(1 + nu^2 + 2 nu cos(theta_e - theta_C))."""
    a = P.sensing_radius
    x_a = (6.0, 0.0)
    for theta_e in np.linspace(-math.pi, math.pi, 37):
        x_d = (x_a[0] + a * math.cos(theta_e), x_a[1] + a * math.sin(theta_e))
        cx, cy, _ = g.apollonius_circle(P, x_a, x_d)
        theta_c = math.atan2(cy, cx)
        true = g.capture_duration(P, x_a, x_d)
        printed = paper_printed_duration(P, float(theta_e), theta_c)
        assert true == pytest.approx(g.capture_duration_remark(P, float(theta_e), theta_c), rel=1e-12)
        if abs(math.cos(theta_e - theta_c)) > 0.05:
            assert abs(printed - true) > 0.01 * true
    # frontal: exactly rho_A / (1 - nu) = 4; behind: rho_A / (1 + nu) = 4/7
    assert g.capture_duration(P, (6.0, 0.0), (5.0, 0.0)) == pytest.approx(4.0, rel=1e-14)
    assert g.capture_duration(P, (6.0, 0.0), (7.0, 0.0)) == pytest.approx(4.0 / 7.0, rel=1e-14)


# --------------------------------------------------------------------------------------
# classify_contact
# --------------------------------------------------------------------------------------


def check_breach_escape_point(p: GameParams, out: g.ContactOutcome, x_a, x_d) -> None:
    nu = p.speed_ratio
    t_a = dist(out.point, x_a) / nu
    t_d = dist(out.point, x_d)
    assert t_a < t_d  # the intruder gets there strictly first
    assert out.duration == pytest.approx(t_a, rel=1e-12)
    cx, cy, rc = g.apollonius_circle(p, x_a, x_d)
    assert dist(out.point, (cx, cy)) < rc


def test_classify_constructed_paper_cases() -> None:
    a = P.sensing_radius
    # breach: intruder just outside the target, defender right behind it
    x_a = (4.1, 0.0)
    out = g.classify_contact(P, x_a, (4.1 + a, 0.0))
    assert out.outcome == "breach"
    assert out.point == pytest.approx((4.0, 0.0))
    assert out.clearance == pytest.approx(4.1 - (9 + 12) / 7 - 4.0)
    check_breach_escape_point(P, out, x_a, (4.1 + a, 0.0))
    # escape: intruder just inside the spawn circle, defender ahead of it
    x_a = (8.9, 0.0)
    out = g.classify_contact(P, x_a, (7.9, 0.0))
    assert out.outcome == "escape"
    assert out.point == pytest.approx((9.0, 0.0))
    check_breach_escape_point(P, out, x_a, (7.9, 0.0))
    # capture: defender ahead, close enough for the circle to clear the target
    out = g.classify_contact(P, (6.0, 0.0), (5.0, 0.0))
    assert out.outcome == "capture"
    assert out.point == pytest.approx((6.0 + 9 / 7 + 12 / 7, 0.0))
    assert out.duration == pytest.approx(4.0)
    # centre of the Apollonius circle at (or within rounding of) the origin: the disc holds
    # the whole target, every target point is equally deep
    x_a = (0.0, 5.0)
    x_d = (0.0, 5.0 / 0.75**2)
    assert norm(g.apollonius_circle(P, x_a, x_d)[:2]) < 1e-14
    out = g.classify_contact(P, x_a, x_d)
    assert out.outcome == "breach"
    assert norm(out.point) == pytest.approx(4.0, rel=1e-15)
    assert out.duration == pytest.approx(dist(out.point, x_a) / 0.75, rel=1e-15)


@QUICK
@given(admissible_params(), angles(), angles(), unit_floats(), st.floats(0.05, 4.0))
def test_classify_contact_rule(p: GameParams, theta_a, theta_d, f, sep_factor) -> None:
    """Random contacts inside the TSR: outcome by the paper's rule, written out again."""
    r_t, rs, nu = p.target_radius, p.spawn_radius, p.speed_ratio
    r_a = lerp(r_t, rs, f)
    sep = sep_factor * p.sensing_radius
    x_a = (r_a * math.cos(theta_a), r_a * math.sin(theta_a))
    x_d = (x_a[0] + sep * math.cos(theta_d), x_a[1] + sep * math.sin(theta_d))
    assume(r_t * (1 + 1e-9) < r_a < rs * (1 - 1e-9))
    alpha, gamma, beta = coeffs(nu)
    cx, cy = alpha * x_a[0] - beta * x_d[0], alpha * x_a[1] - beta * x_d[1]
    dc, rc = math.hypot(cx, cy), gamma * sep
    margin = 1e-7 * rs
    meets_target = dc - rc < r_t - margin
    clears_target = dc - rc > r_t + margin
    leaves = dc + rc > rs + margin
    stays = dc + rc < rs - margin
    assume((meets_target or clears_target) and (leaves or stays))
    out = g.classify_contact(p, x_a, x_d)
    assert out.clearance == pytest.approx(dc - rc - r_t, abs=1e-12 * rs * alpha)
    if meets_target:
        assert out.outcome == "breach"
        assert norm(out.point) == pytest.approx(r_t, rel=1e-12)
        check_breach_escape_point(p, out, x_a, x_d)
    elif leaves:
        assert out.outcome == "escape"
        assert norm(out.point) == pytest.approx(rs, rel=1e-12)
        check_breach_escape_point(p, out, x_a, x_d)
    else:
        assert out.outcome == "capture"
        assert norm(out.point) == pytest.approx(dc + rc, rel=1e-12)
        assert out.duration == pytest.approx(dist(out.point, x_d), rel=1e-9)


@RESTRICTED
@given(admissible_params(), angles(), unit_floats(), unit_floats())
def test_classify_constructed_breach_and_escape(p: GameParams, theta, f1, f2) -> None:
    a, r_t, rs = p.sensing_radius, p.target_radius, p.spawn_radius
    u = (math.cos(theta), math.sin(theta))
    # breach: defender at distance rho_A right behind an intruder close to the target
    r_a = r_t + (0.05 + 0.9 * f1) * (p.gamma + p.beta) * a
    x_a = (r_a * u[0], r_a * u[1])
    x_d = ((r_a + a) * u[0], (r_a + a) * u[1])
    out = g.classify_contact(p, x_a, x_d)
    assert out.outcome == "breach"
    # the target point nearest the Apollonius centre (beyond the origin if beta rho_A > r_A)
    cx, cy, _ = g.apollonius_circle(p, x_a, x_d)
    assume(math.hypot(cx, cy) > 1e-9 * rs)
    side = 1.0 if r_a > p.beta * a else -1.0
    assert out.point == pytest.approx((side * r_t * u[0], side * r_t * u[1]), abs=1e-9 * rs)
    check_breach_escape_point(p, out, x_a, x_d)
    # escape: defender at distance rho_A right in front of an intruder close to the spawn circle
    r_a = rs - (0.05 + 0.9 * f2) * (p.gamma + p.beta) * a
    x_a = (r_a * u[0], r_a * u[1])
    x_d = ((r_a - a) * u[0], (r_a - a) * u[1])
    out = g.classify_contact(p, x_a, x_d)
    assert out.outcome == "escape"
    assert out.point == pytest.approx((rs * u[0], rs * u[1]), abs=1e-12 * rs)
    check_breach_escape_point(p, out, x_a, x_d)


# --------------------------------------------------------------------------------------
# first_contact_time / exit_time
# --------------------------------------------------------------------------------------

N_SAMPLES = 20001


def test_first_contact_time_exact() -> None:
    assert g.first_contact_time((5.0, 0.0), (-1.0, 0.0), 2.0) == pytest.approx(3.0)
    assert g.first_contact_time((5.0, 0.0), (-1.0, 0.0), 2.0, t_max=2.5) is None
    assert g.first_contact_time((5.0, 2.0), (-1.0, 0.0), 2.0) == pytest.approx(5.0)  # graze
    assert g.first_contact_time((5.0, 2.5), (-1.0, 0.0), 2.0) is None  # miss
    assert g.first_contact_time((1.0, 0.0), (7.0, 3.0), 2.0) == 0.0  # already inside
    assert g.first_contact_time((2.0, 0.0), (-1.0, 0.0), 2.0) == 0.0  # on the boundary, moving in
    # on the boundary moving out, sliding along it or standing on it: no contact (a grazing
    # touch is counted once, not forever)
    assert g.first_contact_time((2.0, 0.0), (1.0, 0.0), 2.0) is None
    assert g.first_contact_time((2.0, 0.0), (0.0, 1.0), 2.0) is None
    assert g.first_contact_time((2.0, 0.0), (0.0, 0.0), 2.0) is None
    assert g.first_contact_time((2.0 * (1 - 1e-14), 0.0), (1.0, 0.0), 2.0) is None
    assert g.first_contact_time((2.0 * (1 - 1e-9), 0.0), (1.0, 0.0), 2.0) == 0.0  # inside
    assert g.first_contact_time((5.0, 0.0), (1.0, 0.0), 2.0) is None  # moving apart
    assert g.first_contact_time((5.0, 0.0), (0.0, 1.0), 2.0) is None  # perpendicular
    assert g.first_contact_time((5.0, 0.0), (0.0, 0.0), 2.0) is None  # standing still
    assert g.exit_time((0.0, 0.0), (2.0, 0.0), 3.0) == pytest.approx(1.5)
    assert g.exit_time((1.0, 0.0), (-1.0, 0.0), 3.0) == pytest.approx(4.0)
    assert g.exit_time((1.0, 0.0), (0.0, 0.0), 3.0) == math.inf


@QUICK
@given(points(10.0), points(3.0), st.floats(0.1, 5.0), st.floats(0.5, 20.0))
def test_first_contact_time_dense(rel_pos, rel_vel, radius, t_max) -> None:
    t = np.linspace(0.0, t_max, N_SAMPLES)
    dt = t[1]
    d = np.hypot(rel_pos[0] + rel_vel[0] * t, rel_pos[1] + rel_vel[1] * t)
    res = g.first_contact_time(rel_pos, rel_vel, radius, t_max)
    inside = np.nonzero(d <= radius)[0]
    c = rel_pos[0] ** 2 + rel_pos[1] ** 2 - radius**2
    if abs(c) <= 1e-12 * radius**2 and rel_pos[0] * rel_vel[0] + rel_pos[1] * rel_vel[1] >= 0.0:
        # on the boundary (to rounding), not moving in: documented as no contact
        assert res is None
    elif inside.size:
        i0 = int(inside[0])
        assert res is not None
        if i0 == 0:
            assert res == 0.0
        else:
            assert t[i0 - 1] - 1e-12 <= res <= t[i0] + 1e-12
    elif res is not None:
        # a contact missed by the samples: a graze between two of them, or just past t_max
        speed = math.hypot(*rel_vel)
        assert 0.0 < res <= t_max
        pos = (rel_pos[0] + rel_vel[0] * res, rel_pos[1] + rel_vel[1] * res)
        assert norm(pos) == pytest.approx(radius, rel=1e-9)
        assert float(np.min(d)) <= radius + speed * dt
    if res is not None and res > 0.0:
        pos = (rel_pos[0] + rel_vel[0] * res, rel_pos[1] + rel_vel[1] * res)
        assert norm(pos) == pytest.approx(radius, rel=1e-9)
        # no earlier contact
        assert np.all(d[t < res - dt] > radius)


@QUICK
@given(st.floats(0.0, 0.999), angles(), points(3.0), st.floats(0.1, 5.0))
def test_exit_time_dense(f, theta, rel_vel, radius) -> None:
    speed = math.hypot(*rel_vel)
    assume(speed > 1e-3)
    rel_pos = (f * radius * math.cos(theta), f * radius * math.sin(theta))
    t_end = 2.0 * radius / speed * 1.01
    t = np.linspace(0.0, t_end, N_SAMPLES)
    d = np.hypot(rel_pos[0] + rel_vel[0] * t, rel_pos[1] + rel_vel[1] * t)
    inside = np.nonzero(d <= radius)[0]
    j = int(inside[-1])
    assert np.all(inside == np.arange(j + 1))  # the disc is convex: one interval
    res = g.exit_time(rel_pos, rel_vel, radius)
    assert t[j] - 1e-12 <= res <= t[j + 1] + 1e-12
    pos = (rel_pos[0] + rel_vel[0] * res, rel_pos[1] + rel_vel[1] * res)
    assert norm(pos) == pytest.approx(radius, rel=1e-9)


# --------------------------------------------------------------------------------------
# relative_leg_time
# --------------------------------------------------------------------------------------


def relative_gap(dx: float, dy: float, nu: float, t: float) -> float:
    """|d + v_A t| - t with v_A = (-nu, 0): <= 0 iff the defender can make the leg in time t."""
    return math.hypot(dx - nu * t, dy) - t


def test_relative_leg_time_exact() -> None:
    nu = 0.75
    assert g.relative_leg_time(0.0, 0.0, nu) == 0.0
    assert g.relative_leg_time(1.0, 0.0, nu) == pytest.approx(1.0 / 1.75)  # towards the intruder's back
    assert g.relative_leg_time(-1.0, 0.0, nu) == pytest.approx(1.0 / 0.25)  # ahead of it
    assert g.relative_leg_time(0.0, 1.0, nu) == pytest.approx(1.0 / math.sqrt(1 - nu * nu))


@QUICK
@given(coords(50.0), coords(50.0), st.floats(0.05, 0.95), st.floats(1e-3, 1e3))
def test_relative_leg_time_least_feasible(dx, dy, nu, lam) -> None:
    assume(math.hypot(dx, dy) > 1e-6)
    t = g.relative_leg_time(dx, dy, nu)
    assert t > 0.0
    assert math.hypot(dx - nu * t, dy) == pytest.approx(t, rel=1e-12)
    assert relative_gap(dx, dy, nu, t * (1 - 1e-9)) > 0.0  # any shorter time is infeasible
    assert relative_gap(dx, dy, nu, t * (1 + 1e-9)) < 0.0  # and any longer one feasible
    # bounds from the extreme relative speeds 1 - nu and 1 + nu
    dn = math.hypot(dx, dy)
    assert dn / (1 + nu) * (1 - 1e-12) <= t <= dn / (1 - nu) * (1 + 1e-12)
    # positively homogeneous of degree 1
    assert g.relative_leg_time(lam * dx, lam * dy, nu) == pytest.approx(lam * t, rel=1e-12)


def leg_coords() -> st.SearchStrategy[float]:
    # zero, or not so small that |d|^2 underflows (there the scalar version returns 0 when
    # d2 == 0 while the array version does not; both are meaningless at 1e-300)
    return coords(50.0).filter(lambda x: x == 0.0 or abs(x) > 1e-100)


@QUICK
@given(
    st.lists(st.tuples(leg_coords(), leg_coords()), min_size=1, max_size=30),
    st.floats(0.05, 0.95),
)
def test_unrationalised_leg_time_matches_scalar(ds, nu) -> None:
    """The solver's unrationalised leg time (`solver.formulas.leg_terms`) against the rationalised closed form."""
    ds = [*ds, (0.0, 0.0), (0.0, 3.0), (-2.0, 0.0)]
    arr = np.array([formulas.leg_terms(x, y, nu, 1.0 - nu * nu)[0] for x, y in ds])
    ref = np.array([g.relative_leg_time(x, y, nu) for x, y in ds])
    np.testing.assert_allclose(arr, ref, rtol=1e-13, atol=0.0)
    assert arr[-3] == 0.0


# --------------------------------------------------------------------------------------
# straight_is_safe
# --------------------------------------------------------------------------------------

# segment parameters: uniform, plus a geometric cluster at the end point q1 where a
# violation (a dip of the distance below the radius) starts
S_GRID = np.unique(np.concatenate([np.linspace(0.0, 1.0, 4001), 1.0 - np.geomspace(1e-10, 1.0, 4001)]))


@QUICK
@given(st.floats(0.1, 10.0), st.floats(1.0, 4.0), angles(), angles())
def test_straight_is_safe_dense(radius, k0, th0, psi) -> None:
    q0 = (k0 * radius * math.cos(th0), k0 * radius * math.sin(th0))
    q1 = (radius * math.cos(psi), radius * math.sin(psi))
    dot = q0[0] * q1[0] + q0[1] * q1[1]
    assume(abs(dot - radius * radius) > 1e-6 * radius * radius)
    xs = q0[0] + S_GRID * (q1[0] - q0[0])
    ys = q0[1] + S_GRID * (q1[1] - q0[1])
    dmin = float(np.min(np.hypot(xs, ys)))
    dense_safe = dmin >= radius * (1 - 1e-12)
    assert g.straight_is_safe(q0, q1, radius) == dense_safe


def test_straight_is_safe_exact() -> None:
    assert g.straight_is_safe((3.0, 0.0), (1.0, 0.0), 1.0)  # radial approach
    assert not g.straight_is_safe((-3.0, 0.0), (1.0, 0.0), 1.0)  # through the disc
    assert g.straight_is_safe((1.0, 5.0), (1.0, 0.0), 1.0)  # along the tangent
    assert g.straight_is_safe((1.0, 1.0), (0.0, 1.0), 1.0)  # q0.q1 = r^2: along the tangent


# --------------------------------------------------------------------------------------
# max_angular_separation / is_capturable against a brute-force straight-reach search
# --------------------------------------------------------------------------------------


class Brute:
    """Straight-reach feasibility on a dense (phi, delta) grid, intruder-aligned frame.

    The intruder is at (r_i, 0) now; a surface engagement at offset phi (both branches)
    happens after tau(phi) = (r_i - r'(phi)) / nu >= 0 at x_eng = (r', 0) + rho_A u(phi).
    A defender now at r_d u(delta) makes it iff |x_eng - x_D| <= tau (it may wait).
    ``slack[delta] = min over phi of |x_eng - x_D| - tau`` (<= 0: feasible);
    ``margin`` bounds the grid error of that minimum.
    """

    def __init__(self, p: GameParams, r_d: float, r_i: float, deltas: np.ndarray, n_phi: int) -> None:
        phi = np.linspace(-math.pi, math.pi, n_phi)
        lo, hi = p.surface_radial_range
        if lo <= r_i < hi:  # add the tau = 0 ends of the surface exactly
            phi0 = 2.0 * math.asin(math.sqrt(min(1.0, max(0.0, eq4_sin2(p, r_i, 0.0)))))
            phi = np.concatenate([phi, [-phi0, phi0]])
        rp = g.surface_radius(p, phi)
        tau = (r_i - rp) / p.speed_ratio
        keep = tau >= 0.0
        phi, rp, tau = phi[keep], rp[keep], tau[keep]
        order = np.argsort(phi)
        phi, rp, tau = phi[order], rp[order], tau[order]
        a = p.sensing_radius
        ex, ey = rp + a * np.cos(phi), a * np.sin(phi)
        self.deltas = deltas
        if phi.size == 0:
            self.slack = np.full(deltas.shape, np.inf)
            self.margin = np.zeros(deltas.shape)
            return
        dx, dy = r_d * np.cos(deltas), r_d * np.sin(deltas)
        s = np.hypot(ex[None, :] - dx[:, None], ey[None, :] - dy[:, None]) - tau[None, :]
        self.slack = s.min(axis=1)
        # the slack is continuous in phi except across a gap of the admissible phi set
        # (tau < 0 around phi = 0); the step between grid neighbours bounds the miss
        steps = np.abs(np.diff(s, axis=1))
        gaps = np.diff(phi) > 3 * (2 * math.pi / (n_phi - 1))
        steps[:, gaps] = 0.0
        self.margin = steps.max(axis=1, initial=0.0) + 1e-12

    def feasible_surely(self) -> np.ndarray:
        return self.slack < -self.margin

    def feasible_maybe(self) -> np.ndarray:
        return self.slack <= self.margin


def defender_radius_factor() -> st.SearchStrategy[float]:
    # r_d / spawn_radius: 0 or not subnormal (max_angular_separation divides by r_d; for
    # r_d ~ 1e-310 it still answers right but numpy warns about the overflow)
    return st.one_of(st.just(0.0), st.floats(1e-9, 1.2))


def defender_inside_sensing(p: GameParams, r_d: float, r_i: float, delta: float) -> bool:
    return math.hypot(r_d * math.cos(delta) - r_i, r_d * math.sin(delta)) <= p.sensing_radius


def check_max_angular_separation(p: GameParams, r_d: float, r_i: float) -> float | None:
    """max_angular_separation against the brute force, to the grid's resolution."""
    tm = g.max_angular_separation(p, r_d, r_i)
    grid = np.linspace(0.0, math.pi, 721)
    ddelta = grid[1]
    # the claimed angle itself joins the grid: the feasible angles near the maximum can be a
    # window narrower than the grid step (small nu: tau is tiny)
    deltas = grid if tm is None else np.union1d(grid, [tm])
    b = Brute(p, r_d, r_i, deltas, 2001)
    sure, maybe = b.feasible_surely(), b.feasible_maybe()
    if tm is None:
        assert not sure.any()
        return None
    assert 0.0 <= tm <= math.pi
    # not an underestimate: nothing beyond tm is surely feasible
    if sure.any():
        assert tm >= deltas[sure].max() - 1e-9
    # not an overestimate: tm itself is feasible to the brute force's resolution
    assert maybe[np.searchsorted(deltas, tm)]
    # and the sign change of the brute-force slack lies within a few grid steps of tm
    if (b.slack <= 0.0).any():
        assert abs(tm - deltas[b.slack <= 0.0].max()) <= 3 * ddelta
    return tm


@settings(max_examples=40, deadline=None)
@given(admissible_params(), unit_floats(), defender_radius_factor())
def test_max_angular_separation_brute_force(p: GameParams, fi, fd) -> None:
    lo, _ = p.surface_radial_range
    check_max_angular_separation(p, fd * p.spawn_radius, lerp(lo, p.spawn_radius, fi))


@settings(max_examples=30, deadline=None)
@given(admissible_params(), unit_floats())
def test_max_angular_separation_brute_force_from_capture_circle(p: GameParams, fi) -> None:
    """The paper's setting: the defender starts on the capture circle after a capture."""
    _, hi = p.surface_radial_range
    check_max_angular_separation(p, p.capture_radius, lerp(hi, p.spawn_radius, fi))


@pytest.mark.parametrize("r_i", [9.0, 8.0, 7.0, 6.0, 5.0, 4.5])
@pytest.mark.parametrize("r_d", [0.0, 3.0, 52.0 / 7.0, 9.0, 10.5])
def test_max_angular_separation_brute_force_paper(r_d: float, r_i: float) -> None:
    check_max_angular_separation(P, r_d, r_i)


@settings(max_examples=40, deadline=None)
@given(admissible_params(), unit_floats(), defender_radius_factor(), angles(), angles())
def test_is_capturable_brute_force(p: GameParams, fi, fd, theta_a, theta_d) -> None:
    lo, _ = p.surface_radial_range
    r_i = lerp(lo, p.spawn_radius, fi)
    r_d = fd * p.spawn_radius
    delta = abs(g.wrap_angle(theta_d - theta_a))
    # the partial-information phase: the defender is not yet inside the sensing disc
    assume(not defender_inside_sensing(p, r_d, r_i, delta))
    b = Brute(p, r_d, r_i, np.array([delta]), 20001)
    slack, margin = float(b.slack[0]), float(b.margin[0])
    assume(abs(slack) > 2 * margin + 1e-9 * p.spawn_radius)  # away from the boundary
    intruder = (r_i * math.cos(theta_a), r_i * math.sin(theta_a))
    defender = (r_d * math.cos(theta_d), r_d * math.sin(theta_d))
    assert g.is_capturable(p, defender, intruder) == (slack < 0.0)


def test_max_angular_separation_none_below_radial_range() -> None:
    lo, _ = P.surface_radial_range
    for r_d in (0.0, 3.0, 7.0, 9.0):
        assert g.max_angular_separation(P, r_d, lo * (1 - 1e-9)) is None
        assert g.max_angular_separation(P, r_d, P.target_radius) is None
        assert not g.is_capturable(P, (r_d, 0.0), (lo * (1 - 1e-9), 0.0))


@RESTRICTED
@given(admissible_params(), unit_floats(), unit_floats())
def test_max_angular_separation_none_below_range_everywhere(p: GameParams, f, fd) -> None:
    lo, _ = p.surface_radial_range
    r_i = lerp(p.target_radius, lo, f) * (1 - 1e-9)
    assert g.max_angular_separation(p, fd * p.spawn_radius, r_i) is None


def test_max_angular_separation_pi_from_centre() -> None:
    # Lemma 2 of the paper: from within rho_T / nu - r_T = 8/3 of the centre the defender
    # captures every spawned intruder, whatever the angle
    rs = P.spawn_radius
    assert g.max_angular_separation(P, 0.0, rs) == math.pi
    assert g.max_angular_separation(P, 1.0, rs) == math.pi
    assert g.max_angular_separation(P, 2.5, rs) == math.pi
    assert g.max_angular_separation(P, 8.0 / 3.0, rs) == pytest.approx(math.pi, abs=1e-6)
    for theta in np.linspace(-math.pi, math.pi, 13):
        assert g.is_capturable(P, (0.0, 0.0), (rs * math.cos(theta), rs * math.sin(theta)))
        assert g.is_capturable(P, (2.5, 0.0), (rs * math.cos(theta), rs * math.sin(theta)))
    # and the brute force agrees at every angle
    b = Brute(P, 2.5, rs, np.linspace(0.0, math.pi, 181), 4001)
    assert b.feasible_surely().all()
    # from the capture circle, less than the full circle
    tm = g.max_angular_separation(P, P.capture_radius, rs)
    assert tm is not None
    assert 0.0 < tm < math.pi


@RESTRICTED
@given(admissible_params(), st.one_of(st.just(0.0), st.floats(1e-9, 1.0)))
def test_max_angular_separation_pi_within_guaranteed_radius(p: GameParams, f) -> None:
    """Lemma 2, everywhere: a defender within rho_T/nu - r_T of the centre reaches all angles."""
    # guaranteed_radius == 0 (Assumption (2b) tight) makes the centre an exact tie
    assume(p.guaranteed_radius > 1e-6 * p.spawn_radius)
    r_d = f * p.guaranteed_radius * (1 - 1e-6)
    tm = g.max_angular_separation(p, r_d, p.spawn_radius)
    assert tm == pytest.approx(math.pi, abs=1e-9)


# --------------------------------------------------------------------------------------
# the Eq. (8) reach quartic
# --------------------------------------------------------------------------------------


def _surface_reach_gap(p: GameParams, r_a: float, q0: tuple[float, float], phi: float) -> float:
    """|p(phi) - x_D| - tau(phi) built from the surface point in the ground frame (the quartic's
    independent check): x_A = (r_A, 0), x_D = x_A + q0."""
    tau, _, xd_eng = g.surface_point(p, (r_a, 0.0), phi)
    return dist(xd_eng, (r_a + q0[0], q0[1])) - tau


@given(admissible_params(), unit_floats(), angles(), unit_floats())
@settings(max_examples=300, deadline=None)
def test_reach_quartic_vanishes_where_reach_is_exact(p: GameParams, fr: float, phi: float, fd: float) -> None:
    """Build a defender exactly at straight-line reach of the surface point at offset phi
    (distance tau in direction psi); the quartic vanishes at that point's r'."""
    lo, _ = p.surface_radial_range
    r_a = lerp(lo, p.spawn_radius, fr)
    tau = float(g.surface_tau(p, r_a, phi))
    assume(tau > 1e-6)
    _, _, xd_eng = g.surface_point(p, (r_a, 0.0), phi)
    psi = 2.0 * math.pi * fd
    xd = (xd_eng[0] + tau * math.cos(psi), xd_eng[1] + tau * math.sin(psi))
    q0 = (xd[0] - r_a, xd[1])
    assert abs(_surface_reach_gap(p, r_a, q0, phi)) <= 1e-9 * (1.0 + tau)
    co = g.reach_quartic(p, r_a, q0)
    rp = float(g.surface_radius(p, phi))
    scale = sum(abs(c) * rp ** (4 - i) for i, c in enumerate(co))
    assert abs(np.polyval(co, rp)) <= 1e-11 * scale


@given(admissible_params(), unit_floats(), coords(15.0), coords(15.0))
@settings(max_examples=300, deadline=None)
@example(
    GameParams(
        target_radius=2.82510206433789, sensing_radius=0.45, tsr_width=5.126024971390102, speed_ratio=0.8470537822275966
    ),
    0.7050943857075737,
    -5.631124114122597,
    0.0,
)  # q0_y = 0: a double root where Newton on Q alone stalls at the noise level (found by CI)
def test_reach_quartic_roots_are_reach_points(p: GameParams, fr: float, qx: float, qy: float) -> None:
    """Every real root of the quartic with |cos(phi)| <= 1 is a surface point at exactly
    straight-line reach, on one of the two branches (squaring adds no other roots)."""
    lo, hi = p.surface_radial_range
    r_a = lerp(lo, p.spawn_radius, fr)
    co = g.reach_quartic(p, r_a, (qx, qy))
    a, be = p.sensing_radius, p.beta
    w = be * be * a * a - (p.target_radius + p.gamma * a) ** 2

    def newton(f: np.ndarray, r: float) -> float:
        df = np.polyder(f)
        for _ in range(60):
            d = np.polyval(df, r)
            if d == 0.0:
                break
            step = np.polyval(f, r) / d
            r -= step
            if abs(step) <= 1e-15 * abs(r):
                break
        return r

    def rounding(f: np.ndarray, r: float) -> float:
        return 1e-15 * sum(abs(cf) * abs(r) ** (len(f) - 1 - i) for i, cf in enumerate(f))

    d1c, d2c = np.polyder(co), np.polyder(co, 2)
    zs = sorted(z.real for z in np.roots(co) if abs(z.imag) <= 1e-6 * max(1.0, abs(z)))
    # A simple root is fixed to eps_q/|Q'| (Newton on Q). Two roots closer than the rounding
    # noise sqrt(2 eps_q/|Q''|) are one (near-)double root, e.g. every root when q0_y = 0
    # (Q = M^2): each alone is fixed only to that noise, their double point is the simple
    # root of Q' near them (fixed to eps_q'/|Q''|), and the true roots lie within half
    # their distance (plus the noise) of it.
    cands: list[tuple[float, float]] = []
    i = 0
    while i < len(zs):
        m = zs[i]
        noise = math.sqrt(2.0 * rounding(co, m) / max(1e-300, abs(np.polyval(d2c, m))))
        if i + 1 < len(zs) and zs[i + 1] - zs[i] <= 10.0 * noise:
            r = newton(d1c, 0.5 * (zs[i] + zs[i + 1]))
            cands.append((r, 0.5 * (zs[i + 1] - zs[i]) + 10.0 * noise))
            i += 2
        else:
            r = newton(co, m)
            cands.append((r, rounding(co, r) / max(1e-300, abs(np.polyval(d1c, r)))))
            i += 1
    for r, dr in cands:
        if not lo + 1e-6 < r < hi - 1e-6:
            continue
        c = (r * r + w) / (2.0 * be * a * r)
        if abs(c) > 1.0 - 1e-6:
            continue
        phi = math.acos(c)
        # the reach gap changes by at most (1/nu + 1 + a |d phi/d r'|) per unit of r'
        dphi = 1.0 / max(1e-300, abs(math.sin(phi)) * 2.0 * be * a * r) * abs(2 * r - (r * r + w) / r)
        slope = 1.0 / p.speed_ratio + 1.0 + a * dphi
        # tau may be negative here (r' > r_A): the squared equation holds for |tau|
        gaps = [
            abs(dist(g.surface_point(p, (r_a, 0.0), s * phi)[2], (r_a + qx, qy)) - abs((r_a - r) / p.speed_ratio))
            for s in (1.0, -1.0)
        ]
        assert min(gaps) <= 1e-12 * (1.0 + abs(r_a - r)) + 10.0 * slope * dr


def test_reach_quartic_cubic_term_cancels() -> None:
    """The cubic M(r') of the derivation has leading coefficient 1 - 1/nu^2 + 1/beta = 0."""
    for nu in (0.05, 0.3, 0.75, 0.95):
        _, _, beta = coeffs(nu)
        assert abs(1.0 - 1.0 / nu**2 + 1.0 / beta) <= 1e-12 / nu**2


def test_reach_from_the_centre_counts_an_exact_tie() -> None:
    """At the paper's parameters r_T = rho_A/(1 - nu), so the intruder at the top of the surface
    r_T + (gamma + beta) rho_A has its phi = pi engagement point at distance
    r_T - rho_A/(1 + nu) from the centre, exactly its delay 2 beta rho_A / nu (checked in exact
    arithmetic): the defender at the centre arrives in time, from every angle. Rounding used to
    decide this tie as a miss (None); from r_D > 0 only the half plane facing that point reaches it.
    """
    from fractions import Fraction as F

    nu, a, r_t = F(3, 4), F(1), F(4)
    beta, gamma = nu * nu / (1 - nu * nu), nu / (1 - nu * nu)
    top = r_t + (gamma + beta) * a
    assert top == F(7) == P.surface_radial_range[1]
    assert r_t - a / (1 + nu) == (top - (r_t + gamma * a - beta * a)) / nu  # |x_eng| == tau at phi = pi
    assert g.max_angular_separation(P, 0.0, 7.0) == math.pi
    assert g.is_capturable(P, (0.0, 0.0), (-7.0, 0.0))
    # just below the top the delay is shorter than the distance: nothing is reachable from the centre
    assert g.max_angular_separation(P, 0.0, 7.0 - 1e-6) is None
    # from just off the centre the reachable set is the half plane: theta_max -> pi/2
    t = g.max_angular_separation(P, 1e-6, 7.0)
    assert t is not None and abs(t - math.pi / 2) < 1e-5
