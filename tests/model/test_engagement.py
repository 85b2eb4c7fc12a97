"""Validation of the exact engagement solver (tdsim.engagement) against independent references.

Every reference below is computed without tdsim's solver code paths: the surface (Eq. 4) and
its inverse written out again, relative-leg times from the quadratic of the co-moving frame,
arc times by numerical quadrature (scipy.integrate.quad / quad_vec, never tdsim's elliptic
forms), the circumscribed-polygon plan rebuilt from the rule documented in detour.py, the
capture outcome from the Apollonius circle (Eq. 3, 10) and plan safety by replaying the
returned legs against the moving intruder (dense samples plus the closed-form minimum
distance of each constant-velocity leg).

This file checks the solver end to end; its modules have their own files: test_surface.py
(r'(phi), branch constants), test_pieces.py (reach kinds, piece functions), test_reach.py
(the reach quartic's real-root rule). The detour polygon and branch search are checked here.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import assume, event, example, given, settings
from hypothesis import strategies as st
from scipy.integrate import quad, quad_vec

from tdsim.model import engagement as eng
from tdsim.model import geometry as geo
from tdsim.model.jit import solver_path
from tdsim.model.params import PAPER_PARAMS, GameParams
from tdsim.model.solver import game, layout, plan
from tests.support.strategies import admissible_params, angles, unit_floats

P = PAPER_PARAMS
TWO_PI = 2.0 * math.pi
Point = tuple[float, float]

# --------------------------------------------------------------------------------------
# independent references
# --------------------------------------------------------------------------------------


def coeffs(nu: float) -> tuple[float, float, float]:
    """(alpha, gamma, beta) of Eq. (3)."""
    alpha = 1.0 / (1.0 - nu * nu)
    return alpha, nu * alpha, nu * nu * alpha


def surface_r(p: GameParams, phi: np.ndarray) -> np.ndarray:
    """Intruder radius r' at which offset phi is on the surface: the positive root of Eq. (4),
    r'^2 - 2 beta rho_A cos(phi) r' + beta^2 rho_A^2 - (r_T + gamma rho_A)^2 = 0."""
    _, ga, be = coeffs(p.speed_ratio)
    a = p.sensing_radius
    k = p.target_radius + ga * a
    b = be * a * np.cos(phi)
    return b + np.sqrt(b * b - (be * a) ** 2 + k * k)


def surface_phi_of_r(p: GameParams, r: float) -> float:
    """|phi| on the surface at intruder radius r (Eq. 4 solved for phi), clipped to [0, pi]."""
    _, ga, be = coeffs(p.speed_ratio)
    a = p.sensing_radius
    s2 = ((p.target_radius + ga * a) ** 2 - (r - be * a) ** 2) / (4.0 * be * a * r)
    return 2.0 * math.asin(math.sqrt(min(1.0, max(0.0, s2))))


def tau_of_phi(p: GameParams, r_a: float, phi: np.ndarray) -> np.ndarray:
    return (r_a - surface_r(p, phi)) / p.speed_ratio


def aligned(xd: Point, xa: Point) -> tuple[float, np.ndarray]:
    """Intruder radius and the defender's position relative to the intruder, in axes whose x
    axis is the intruder's outward radial direction (the intruder then moves along -x)."""
    r = math.hypot(*xa)
    c, s = xa[0] / r, xa[1] / r
    dx, dy = xd[0] - xa[0], xd[1] - xa[1]
    return r, np.array([c * dx + s * dy, -s * dx + c * dy])


def leg_time(dx: np.ndarray | float, dy: np.ndarray | float, nu: float) -> np.ndarray:
    """Least t with a relative displacement d = (dx, dy) reachable by a unit-speed defender
    against an intruder moving at (-nu, 0): |d - (nu t, 0)| <= t, i.e. the positive root of
    (1 - nu^2) t^2 + 2 nu dx t - |d|^2 = 0 (plain formula, nu <= 0.95 keeps it well conditioned)."""
    k = 1.0 - nu * nu
    dx = np.asarray(dx, dtype=float)
    dy = np.asarray(dy, dtype=float)
    return (-nu * dx + np.sqrt(nu * nu * dx * dx + k * (dx * dx + dy * dy))) / k


def slide_speed(psi: np.ndarray, nu: float) -> np.ndarray:
    """Top relative speed along the ccw tangent (-sin psi, cos psi) of a circle around the
    intruder: the largest l with |l e - (nu, 0)| <= 1."""
    return -nu * np.sin(psi) + np.sqrt(1.0 - nu * nu * np.cos(psi) ** 2)


def straight_visible(q0: np.ndarray, psi: np.ndarray, a: float) -> np.ndarray:
    """The relative segment q0 -> a u(psi) stays outside the open disc iff q0 . q1 >= a^2
    (to a relative 1e-12: the solver's answer is often exactly the tangent end point)."""
    return a * (q0[0] * np.cos(psi) + q0[1] * np.sin(psi)) >= a * a * (1.0 - 1e-12)


def infimum_ccw(q0: np.ndarray, psi: np.ndarray, p: GameParams) -> np.ndarray:
    """Tangent leg to the ccw tangent point plus the ccw slide along |q| = rho_A up to psi.

    The slide time int a / s(psi) dpsi is integrated numerically: the stretch from the tangent
    point to the first target by quad, the increments between sorted targets by quad_vec.
    """
    a, nu = p.sensing_radius, p.speed_ratio
    rho0 = float(np.hypot(*q0))
    psi0 = math.atan2(q0[1], q0[0])
    pt = psi0 + math.acos(a / rho0)
    base = float(leg_time(a * math.cos(pt) - q0[0], a * math.sin(pt) - q0[1], nu))
    u = pt + np.mod(psi - pt, TWO_PI)
    order = np.argsort(u)
    us = u[order]
    first = quad(
        lambda x: a / float(slide_speed(np.array(x), nu)), pt, float(us[0]), epsabs=1e-14, epsrel=1e-13, limit=200
    )[0]
    arc = np.full(u.shape, first)
    if us.size > 1:
        left, w = us[:-1], np.diff(us)
        inc = quad_vec(
            lambda s: w * a / slide_speed(left + s * w, nu), 0.0, 1.0, epsabs=1e-14, epsrel=1e-13, norm="max"
        )[0]
        arc[order] = first + np.concatenate([[0.0], np.cumsum(inc)])
    return base + arc


def polygon_ccw(q0: np.ndarray, psi: np.ndarray, p: GameParams, cfg: eng.PlannerConfig) -> np.ndarray:
    """Time of the executed ccw polygon detour, rebuilt from the documented rule.

    Polygon: detour_sides vertices at angles k*step, radius rho_A (1 + margin) / cos(step/2)
    (edges tangent to the circle of radius rho_A (1 + margin)). First vertex: the polygon's
    ccw tangent vertex from q0, j = round((psi0 + acos(rho_A (1+margin) / |q0|)) / step).
    A target at unwrapped angle u on edge k (k step <= u < (k+1) step, k >= j) is reached
    via V_j, ..., V_k, then the point W of edge k radially above the target, then radially
    down onto the circle; a target before V_j is reached straight from q0 to W on edge j-1.
    Every leg time here is the closed-form minimum of the displacement itself.
    """
    a, nu = p.sensing_radius, p.speed_ratio
    n = cfg.detour_sides
    step = TWO_PI / n
    a_s = a * (1.0 + cfg.detour_margin)
    rv = a_s / math.cos(step / 2.0)
    rho0 = float(np.hypot(*q0))
    psi0 = math.atan2(q0[1], q0[0])
    j = round((psi0 + math.acos(min(1.0, a_s / rho0))) / step)
    base = float(leg_time(rv * math.cos(j * step) - q0[0], rv * math.sin(j * step) - q0[1], nu))
    u = psi0 + np.mod(psi - psi0, TWO_PI)
    direct = u < j * step
    k = np.where(direct, j - 1, np.maximum(j, np.floor(u / step))).astype(int)
    rho = a_s / np.cos(u - (k + 0.5) * step)
    wx, wy = rho * np.cos(u), rho * np.sin(u)
    drop = leg_time(a * np.cos(u) - wx, a * np.sin(u) - wy, nu)
    ang = np.arange(j, j + 2 * n + 2) * step
    edges = leg_time(rv * np.diff(np.cos(ang)), rv * np.diff(np.sin(ang)), nu)
    cum = np.concatenate([[0.0], np.cumsum(edges)])
    kk = np.maximum(k, j)
    along = leg_time(wx - rv * np.cos(kk * step), wy - rv * np.sin(kk * step), nu)
    from_q0 = leg_time(wx - q0[0], wy - q0[1], nu)
    return np.where(direct, from_q0, base + cum[kk - j] + along) + drop  # type: ignore[no-any-return]


def reach_times(
    p: GameParams, q0: np.ndarray, psi: np.ndarray, kind: str, cfg: eng.PlannerConfig = eng.DEFAULT_PLANNER
) -> np.ndarray:
    """Least reach time of the surface targets a u(psi): straight when visible, otherwise the
    faster of the two detours ('inf': tangent + arc infimum; 'poly': executed polygon)."""
    a, nu = p.sensing_radius, p.speed_ratio
    straight = leg_time(a * np.cos(psi) - q0[0], a * np.sin(psi) - q0[1], nu)
    refl = np.array([q0[0], -q0[1]])
    if kind == "inf":
        ccw, cw = infimum_ccw(q0, psi, p), infimum_ccw(refl, -psi, p)
    else:
        ccw, cw = polygon_ccw(q0, psi, p, cfg), polygon_ccw(refl, -psi, p, cfg)
    return np.where(straight_visible(q0, psi, a), straight, np.minimum(ccw, cw))


def brute_first(
    p: GameParams, xd: Point, xa: Point, phi: np.ndarray, kind: str, slack: float = 0.0
) -> tuple[float, float]:
    """(tau, signed phi) of the first grid point (over both branches) with reach <= tau - slack."""
    r_a, q0 = aligned(xd, xa)
    tau = tau_of_phi(p, r_a, phi)
    best = (math.inf, math.nan)
    for branch in (1, -1):
        t = reach_times(p, q0, branch * phi, kind)
        ok = np.flatnonzero(t <= tau - slack)
        if ok.size and tau[ok[0]] < best[0]:
            best = (float(tau[ok[0]]), branch * float(phi[ok[0]]))
    return best


def phi_grid(p: GameParams, r_a: float, n: int) -> np.ndarray:
    """n offsets from the first with tau >= 0 up to pi."""
    lo = 0.0 if r_a >= p.surface_radial_range[1] else surface_phi_of_r(p, r_a)
    return np.linspace(lo, math.pi, n)


def outcome_of(p: GameParams, x_a: Point, x_d: Point) -> tuple[Point, float]:
    """Capture point x_p = x_C + r_C u(theta_C) (Eq. 3, 10) and the chase time |x_p - x_A| / nu."""
    al, ga, be = coeffs(p.speed_ratio)
    cx, cy = al * x_a[0] - be * x_d[0], al * x_a[1] - be * x_d[1]
    rc = ga * math.hypot(x_a[0] - x_d[0], x_a[1] - x_d[1])
    dc = math.hypot(cx, cy)
    xp = (cx + rc * cx / dc, cy + rc * cy / dc)
    return xp, math.hypot(xp[0] - x_a[0], xp[1] - x_a[1]) / p.speed_ratio


def intruder_at(p: GameParams, xa: Point, t: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
    r = math.hypot(*xa)
    f = (r - p.speed_ratio * np.asarray(t, dtype=float)) / r
    return xa[0] * f, xa[1] * f


def replay(
    p: GameParams, xd: Point, xa: Point, e: eng.Engagement, samples: int = 200, on_boundary: bool = True
) -> float:
    """Check the plan's kinematics and return its least distance to the intruder over [0, tau]
    (dense samples of t < tau and the exact minimum of each constant-velocity leg)."""
    nu, a = p.speed_ratio, p.sensing_radius
    r = math.hypot(*xa)
    va = (-nu * xa[0] / r, -nu * xa[1] / r)
    legs = e.legs
    assert legs, "empty plan"
    assert legs[0].t0 == 0.0
    assert math.dist((legs[0].x0, legs[0].y0), xd) <= 1e-12
    for l0, l1 in itertools.pairwise(legs):
        assert abs(l0.t1 - l1.t0) <= 1e-12
        assert math.dist((l0.x1, l0.y1), (l1.x0, l1.y0)) <= 1e-12
    assert abs(legs[-1].t1 - e.tau) <= 1e-12
    assert math.dist((legs[-1].x1, legs[-1].y1), e.point) <= 1e-12
    dmin = math.inf
    for leg in legs:
        dt = leg.t1 - leg.t0
        disp = (leg.x1 - leg.x0, leg.y1 - leg.y0)
        assert dt >= 0.0
        if dt == 0.0:
            assert math.hypot(*disp) <= 1e-12
            continue
        v = (disp[0] / dt, disp[1] / dt)
        # the velocity flown (exact, from the leg's relative displacement) respects speed 1;
        # the one derived from the end points differs from it only by the representation of
        # the end points and times: a few ulp of the coordinates (and of t) over the duration
        flown = leg.velocity
        assert math.hypot(*flown) <= 1.0 + 1e-12, f"flown speed {math.hypot(*flown)!r} > 1"
        scale = max(abs(leg.x0), abs(leg.y0), abs(leg.x1), abs(leg.y1), 1.0)
        rep = 8 * (math.ulp(scale) + math.ulp(max(leg.t1, 1.0))) / dt
        assert math.dist(v, flown) <= rep + 1e-12, (v, flown, rep)
        ts = np.linspace(leg.t0, leg.t1, samples)
        ts = ts[ts < e.tau]
        if ts.size:
            s = (ts - leg.t0) / dt
            ix, iy = intruder_at(p, xa, ts)
            d = np.hypot(leg.x0 + s * disp[0] - ix, leg.y0 + s * disp[1] - iy)
            dmin = min(dmin, float(d.min()))
        ix0, iy0 = intruder_at(p, xa, leg.t0)
        p0 = (leg.x0 - float(ix0), leg.y0 - float(iy0))
        w = (v[0] - va[0], v[1] - va[1])
        w2 = w[0] ** 2 + w[1] ** 2
        sstar = 0.0 if w2 == 0.0 else min(dt, max(0.0, -(p0[0] * w[0] + p0[1] * w[1]) / w2))
        dmin = min(dmin, math.hypot(p0[0] + w[0] * sstar, p0[1] + w[1] * sstar))
    ix, iy = intruder_at(p, xa, e.tau)
    assert math.dist(e.intruder_point, (float(ix), float(iy))) <= 1e-9
    if on_boundary:
        assert abs(math.dist(e.point, e.intruder_point) - a) <= 1e-9
    return dmin


def strictly_safe_straight(xd: Point, xa: Point, e: eng.Engagement) -> bool:
    """The straight relative segment of a one-leg plan ends on the disc from outside:
    q0 . q1 >= rho_A^2 (to a relative 1e-12)."""
    _, q0 = aligned(xd, xa)
    q1 = aligned(e.point, e.intruder_point)[1]
    a2 = float(q1 @ q1)
    return float(q0 @ q1) >= a2 * (1.0 - 1e-12)


def check_surface_engagement(p: GameParams, xd: Point, xa: Point, e: eng.Engagement) -> None:
    """Engagement on the surface: capture on the capture circle, geometry of point and phi."""
    _, ga, _ = coeffs(p.speed_ratio)
    a = p.sensing_radius
    assert e.outcome == "capture"
    assert abs(math.hypot(*e.capture_point) - (p.target_radius + 2.0 * ga * a)) <= 1e-9
    ix, iy = intruder_at(p, xa, e.tau)
    th = math.atan2(xa[1], xa[0])
    want = (float(ix) + a * math.cos(th + e.phi), float(iy) + a * math.sin(th + e.phi))
    assert math.dist(e.point, want) <= 1e-9
    xp, dur = outcome_of(p, e.intruder_point, e.point)
    assert math.dist(e.capture_point, xp) <= 1e-9
    assert abs(e.capture_duration - dur) <= 1e-9 * max(1.0, dur)
    r_a = math.hypot(*xa)
    assert abs(e.tau - float(tau_of_phi(p, r_a, np.array(abs(e.phi))))) <= 1e-9
    assert e.tau >= 0.0


# --------------------------------------------------------------------------------------
# configurations
# --------------------------------------------------------------------------------------


@st.composite
def configurations(
    draw: st.DrawFn, params: st.SearchStrategy[GameParams] | None = None, defender: str | None = None
) -> tuple[GameParams, Point, Point]:
    """(params, defender, intruder): intruder radius in [surface range low end, spawn radius],
    defender on the capture circle, at the centre or anywhere within 2 spawn radii; never
    within rho_A of the intruder."""
    p = draw(admissible_params() if params is None else params)
    lo, _ = p.surface_radial_range
    r_a = lo + (p.spawn_radius - lo) * draw(unit_floats())
    th_a = draw(angles())
    mode = defender or draw(st.sampled_from(["capture-circle", "capture-circle", "disc", "centre"]))
    if mode == "capture-circle":
        r_d = p.capture_radius
    elif mode == "centre":
        r_d = 0.0
    else:
        r_d = 2.0 * p.spawn_radius * math.sqrt(draw(unit_floats()))
    th_d = th_a + draw(angles())
    xa = (r_a * math.cos(th_a), r_a * math.sin(th_a))
    xd = (r_d * math.cos(th_d), r_d * math.sin(th_d))
    assume(math.dist(xd, xa) > p.sensing_radius * (1.0 + 1e-9))
    return p, xd, xa


def paper_capture_circle_configs(n: int, seed: int, spawn: bool = True) -> list[tuple[Point, Point]]:
    """n configurations on PAPER_PARAMS with an Eq. (8) engagement: defender on the capture
    circle (angle 0), intruder at a uniform angle on the spawn circle (or uniform radius)."""
    rng = np.random.default_rng(seed)
    lo, _ = P.surface_radial_range
    xd = (P.capture_radius, 0.0)
    out: list[tuple[Point, Point]] = []
    while len(out) < n:
        th = rng.uniform(-math.pi, math.pi)
        r = P.spawn_radius if spawn else rng.uniform(lo, P.spawn_radius)
        xa = (r * math.cos(th), r * math.sin(th))
        if math.dist(xd, xa) > P.sensing_radius and eng.eq8_engagement(P, xd, xa) is not None:
            out.append((xd, xa))
    return out


# --------------------------------------------------------------------------------------
# exact cases
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize("theta", [0.0, 1.0, -2.5, math.pi, 0.3 * math.pi])
def test_first_intruder_from_centre_is_exact(theta: float) -> None:
    xa = (P.spawn_radius * math.cos(theta), P.spawn_radius * math.sin(theta))
    e = eng.first_intruder_engagement(P, (0.0, 0.0), xa)
    assert e is not None
    _, ga, _ = coeffs(P.speed_ratio)
    nu, a = P.speed_ratio, P.sensing_radius
    assert abs(abs(e.phi) - math.pi) <= 1e-12
    assert abs(e.tau - (P.tsr_width / nu - a / (1.0 + nu))) <= 1e-12
    assert abs(e.capture_time - (P.tsr_width / nu + 2.0 * ga * a)) <= 1e-12
    assert abs(math.hypot(*e.capture_point) - P.capture_radius) <= 1e-12
    assert e.sensing_safe
    assert e.method == "wait" and e.rule == "first-intruder" and e.outcome == "capture"
    assert replay(P, (0.0, 0.0), xa, e) >= a - 1e-9
    # the closest engagement point: frontal, at radius r_T - rho_A/(1+nu) + ... from the centre
    assert abs(math.hypot(*e.point) - (P.target_radius + (ga - coeffs(nu)[2]) * a - a)) <= 1e-12


def test_earliest_from_centre_first_intruder() -> None:
    """From the centre the straight reach to the frontal point is safe: Eq. (8), the earliest
    engagement and the infimum all agree, and replay confirms the plan."""
    xa = (P.spawn_radius, 0.0)
    e = eng.earliest_engagement(P, (0.0, 0.0), xa, with_infimum=True)
    e8 = eng.eq8_engagement(P, (0.0, 0.0), xa)
    assert e is not None and e8 is not None
    assert e8.sensing_safe
    assert abs(e.tau - e8.tau) <= 1e-12
    assert abs(e.tau - e.tau_infimum) <= 1e-12
    check_surface_engagement(P, (0.0, 0.0), xa, e)
    assert replay(P, (0.0, 0.0), xa, e) >= P.sensing_radius - 1e-9


# --------------------------------------------------------------------------------------
# properties of every earliest engagement
# --------------------------------------------------------------------------------------


@given(configurations())
@settings(max_examples=250, deadline=None)
def test_earliest_plan_replays_safely(cfg: tuple[GameParams, Point, Point]) -> None:
    p, xd, xa = cfg
    e = eng.earliest_engagement(p, xd, xa, with_infimum=True)
    e8 = eng.eq8_engagement(p, xd, xa)
    event("none" if e is None else f"{e.method}, eq8 safe={e8 is not None and e8.sensing_safe}")
    if e is None:
        assert not eng.is_capturable_safe(p, xd, xa)
        return
    assert e8 is not None, "a safe engagement exists but Eq. (8) has none"
    assert e.rule == "earliest" and e.sensing_safe
    assert e.method in ("straight", "detour-ccw", "detour-cw")
    check_surface_engagement(p, xd, xa, e)
    assert replay(p, xd, xa, e) >= p.sensing_radius - 1e-9
    # Eq. (8) is a relaxation; where its plan is safe the solver returns it exactly
    assert e.tau >= e8.tau - 1e-12
    if e8.sensing_safe and strictly_safe_straight(xd, xa, e8):
        assert abs(e.tau - e8.tau) <= 1e-12
    # the infimum never exceeds the executed plan
    assert math.isfinite(e.tau_infimum)
    assert e.tau - e.tau_infimum >= -1e-9
    assert e8.tau - e.tau_infimum <= 1e-9
    assert eng.infimum_tau(p, xd, xa) == e.tau_infimum
    assert eng.is_capturable_safe(p, xd, xa)


@given(configurations())
@settings(max_examples=200, deadline=None)
def test_eq8_plan_and_safety_flag(cfg: tuple[GameParams, Point, Point]) -> None:
    """Eq. (8): one straight ground leg reaching a surface point by tau; the sensing_safe
    flag agrees with the replayed minimum distance (decided away from grazing)."""
    p, xd, xa = cfg
    e8 = eng.eq8_engagement(p, xd, xa)
    if e8 is None:
        assert eng.earliest_engagement(p, xd, xa) is None
        return
    assert e8.rule == "eq8" and e8.method == "straight" and len(e8.legs) == 1
    check_surface_engagement(p, xd, xa, e8)
    dmin = replay(p, xd, xa, e8)
    a = p.sensing_radius
    _, q0 = aligned(xd, xa)
    q1 = aligned(e8.point, e8.intruder_point)[1]
    g = float(q0 @ q1) - a * a
    if dmin < a - 1e-9:
        assert not e8.sensing_safe
    if g >= 1e-7 * a * a:  # clearly safe
        assert e8.sensing_safe and dmin >= a - 1e-9
    # (-1e-7 < g < 0 with dmin >= a - 1e-9: see test_eq8_flag_matches_solver_near_grazing)
    assert e8.legs[0].t1 == e8.tau


@given(configurations())
@settings(max_examples=60, deadline=None)
def test_first_intruder_rule_plan(cfg: tuple[GameParams, Point, Point]) -> None:
    """The go-then-wait plan: reaches a surface point by tau at speed <= 1 and its
    sensing_safe flag matches the replay (away from grazing)."""
    p, xd, xa = cfg
    e = eng.first_intruder_engagement(p, xd, xa)
    if e is None:
        assert eng.eq8_engagement(p, xd, xa) is None
        return
    check_surface_engagement(p, xd, xa, e)
    dmin = replay(p, xd, xa, e)
    a = p.sensing_radius
    if abs(dmin - a) > 1e-7:
        assert e.sensing_safe == (dmin >= a - 1e-9)


GRAZE_THETA = 0.5544630206212909
"""PAPER_PARAMS, intruder at (9, 0), defender on the capture circle at this angle: the Eq. (8)
optimum's straight leg is exactly tangent to the sensing disc at its end (found by bisection
on q0 . q1 - rho_A^2). Slightly below it the leg dips into the disc by less than 1e-9."""


@pytest.mark.parametrize("offset", [-5e-6, -1e-5])
def test_eq8_flag_matches_solver_near_grazing(offset: float) -> None:
    xa = (P.spawn_radius, 0.0)
    th = GRAZE_THETA + offset
    xd = (P.capture_radius * math.cos(th), P.capture_radius * math.sin(th))
    e8 = eng.eq8_engagement(P, xd, xa)
    e = eng.earliest_engagement(P, xd, xa)
    assert e8 is not None and e is not None
    a = P.sensing_radius
    dmin = replay(P, xd, xa, e8)
    assert dmin < a - 1e-13 and not strictly_safe_straight(xd, xa, e8)  # it does enter the disc
    # the flag must say what the solver does: either unsafe, or safe and returned exactly
    assert (not e8.sensing_safe) or abs(e.tau - e8.tau) <= 1e-12


def test_eq8_flag_near_grazing_on_the_safe_side() -> None:
    """Just past the tangency the Eq. (8) leg is strictly safe and returned exactly."""
    xa = (P.spawn_radius, 0.0)
    for offset in (1e-9, 1e-7, 1e-5):
        th = GRAZE_THETA + offset
        xd = (P.capture_radius * math.cos(th), P.capture_radius * math.sin(th))
        e8 = eng.eq8_engagement(P, xd, xa)
        e = eng.earliest_engagement(P, xd, xa)
        assert e8 is not None and e is not None
        assert strictly_safe_straight(xd, xa, e8) and e8.sensing_safe
        assert e.tau == e8.tau and e.method == "straight"


# --------------------------------------------------------------------------------------
# brute force: the infimum problem on a dense grid
# --------------------------------------------------------------------------------------


def _check_against_grid(p: GameParams, xd: Point, xa: Point, tau_solver: float | None, kind: str, n: int) -> float:
    """Solver never later than the first feasible grid point; agreement to grid resolution,
    refining locally once when the coarse grid skips a feasible sliver. Returns brute - solver."""
    r_a, _ = aligned(xd, xa)
    phi = phi_grid(p, r_a, n)
    tau_g = tau_of_phi(p, r_a, phi)
    res = float(np.max(np.diff(tau_g)))
    bt, _ = brute_first(p, xd, xa, phi, kind)
    if tau_solver is None:
        # nothing feasible: no grid point may be feasible by a margin
        assert brute_first(p, xd, xa, phi, kind, slack=1e-9)[0] == math.inf
        return 0.0
    assert tau_solver <= bt + 1e-9, f"solver {tau_solver!r} later than grid {bt!r}"
    if bt - tau_solver <= res + 1e-9:
        return bt - tau_solver
    # the grid stepped over a feasible sliver (or there is none): refine around the solver
    phi_s = surface_phi_of_r(p, r_a - p.speed_ratio * tau_solver)
    lo = max(float(phi[0]), phi_s - 2.0 * (phi[1] - phi[0]))
    fine = np.linspace(lo, min(math.pi, phi_s + 2.0 * (phi[1] - phi[0])), 4001)
    bt_f, _ = brute_first(p, xd, xa, fine, kind)
    res_f = float(np.max(np.diff(tau_of_phi(p, r_a, fine))))
    assert tau_solver <= bt_f + 1e-9
    assert bt_f - tau_solver <= res_f + 1e-9, (
        f"solver tau {tau_solver!r} has no feasible grid point within resolution (coarse {bt!r}, fine {bt_f!r})"
    )
    return bt_f - tau_solver


@given(configurations())
@settings(max_examples=30, deadline=None)
def test_infimum_matches_brute_force(cfg: tuple[GameParams, Point, Point]) -> None:
    p, xd, xa = cfg
    tau_inf = eng.infimum_tau(p, xd, xa)
    event("none" if tau_inf is None else "capturable")
    _check_against_grid(p, xd, xa, tau_inf, "inf", 20001)


@pytest.mark.parametrize("seed", [11, 12])
def test_infimum_matches_brute_force_paper(seed: int) -> None:
    for xd, xa in paper_capture_circle_configs(4, seed):
        e = eng.earliest_engagement(P, xd, xa, with_infimum=True)
        assert e is not None
        _check_against_grid(P, xd, xa, e.tau_infimum, "inf", 20001)


# --------------------------------------------------------------------------------------
# brute force: the executed polygon plan on a coarser grid
# --------------------------------------------------------------------------------------


def _outside_polygon(p: GameParams, xd: Point, xa: Point, cfg: eng.PlannerConfig) -> bool:
    _, q0 = aligned(xd, xa)
    step = TWO_PI / cfg.detour_sides
    rv = p.sensing_radius * (1.0 + cfg.detour_margin) / math.cos(step / 2.0)
    return float(np.hypot(*q0)) > rv * (1.0 + 1e-9)


@given(configurations())
@settings(max_examples=150, deadline=None)
def test_executed_plan_matches_brute_force(cfg: tuple[GameParams, Point, Point]) -> None:
    p, xd, xa = cfg
    assume(_outside_polygon(p, xd, xa, eng.DEFAULT_PLANNER))
    e = eng.earliest_engagement(p, xd, xa)
    event("none" if e is None else e.method)
    _check_against_grid(p, xd, xa, None if e is None else e.tau, "poly", 1501)
    if e is not None:
        # the solver's point is feasible under the rebuilt rule, and its plan under the
        # waypoint code path fits in tau
        _, q0 = aligned(xd, xa)
        t_mine = float(reach_times(p, q0, np.array([e.phi]), "poly")[0])
        assert t_mine <= e.tau + 1e-9
        side = 1 if e.phi >= 0 else -1
        qb = (float(q0[0]), side * float(q0[1]))
        assert e.method in ("straight", "detour-ccw", "detour-cw")
        code = eng.KIND_OF_CODE.index(eng.Kind(e.method))
        g = game.game_array(p, eng.DEFAULT_PLANNER)
        pts = plan.waypoints(g, qb[0], qb[1], math.hypot(*qb), abs(e.phi), code).tolist()
        t_way = sum(float(leg_time(q[0] - s[0], q[1] - s[1], p.speed_ratio)) for s, q in itertools.pairwise(pts))
        assert t_way <= e.tau + 1e-9


@given(configurations())
@settings(max_examples=200, deadline=None)
def test_hopeless_detour_sides_are_skipped_without_changing_the_answer(cfg: tuple[GameParams, Point, Point]) -> None:
    """The skip of a detour side whose vertex times already exceed tau is exact: the plan is
    the same, to the last bit, as the one the full search of that side gives."""
    p, xd, xa = cfg
    with solver_path(compiled=False):  # interpreted, the layout reads the margin at call time
        with_skip = eng.earliest_engagement(p, xd, xa)
        margin = layout.HOPELESS_MARGIN
        try:
            layout.HOPELESS_MARGIN = math.inf  # never skip
            without = eng.earliest_engagement(p, xd, xa)
        finally:
            layout.HOPELESS_MARGIN = margin
    event("none" if with_skip is None else with_skip.method)
    assert repr(with_skip) == repr(without)


def test_hopeless_detour_sides_occur_in_the_game() -> None:
    """The skip is not vacuous: from the capture circle it fires in a good share of the detour searches."""
    fired = searched = 0
    with solver_path(compiled=False):  # interpreted: the search calls layout.polygon_pieces by its name
        pieces = layout.polygon_pieces
        margin = layout.HOPELESS_MARGIN

        def counting(*args: object) -> int:
            nonlocal fired, searched
            out = pieces(*args)
            searched += 1
            layout.HOPELESS_MARGIN = math.inf
            try:
                fired += pieces(*args) > 0 and out == 0
            finally:
                layout.HOPELESS_MARGIN = margin
            return out

        layout.polygon_pieces = counting  # restored inside the block (leaving it rebinds the kernels)
        try:
            for xd, xa in paper_capture_circle_configs(60, 5, spawn=False):
                eng.earliest_engagement(P, xd, xa)
        finally:
            layout.polygon_pieces = pieces
    assert searched >= 20 and fired >= searched // 4, (fired, searched)


@pytest.mark.parametrize("sides", [16, 64])
def test_executed_plan_brute_force_coarse_polygons(sides: int) -> None:
    """Coarse polygons make the executed plan visibly slower than the infimum; the solver
    must still be exact for its own plan family."""
    cfg = eng.PlannerConfig(detour_sides=sides)
    for xd, xa in paper_capture_circle_configs(6, 21 + sides):
        e = eng.earliest_engagement(P, xd, xa, config=cfg, with_infimum=True)
        r_a, q0 = aligned(xd, xa)
        phi = phi_grid(P, r_a, 1501)
        tau = tau_of_phi(P, r_a, phi)
        best = math.inf
        for branch in (1, -1):
            t = reach_times(P, q0, branch * phi, "poly", cfg)
            ok = np.flatnonzero(t <= tau)
            if ok.size:
                best = min(best, float(tau[ok[0]]))
        assert e is not None
        assert e.tau <= best + 1e-9
        assert best - e.tau <= float(np.max(np.diff(tau))) + 1e-9
        assert e.tau - e.tau_infimum >= -1e-9
        assert replay(P, xd, xa, e) >= P.sensing_radius - 1e-9


# --------------------------------------------------------------------------------------
# the gap to the infimum and the share of unsafe Eq. (8) plans
# --------------------------------------------------------------------------------------


def test_gap_to_infimum_statistics() -> None:
    gaps = []
    for xd, xa in paper_capture_circle_configs(120, 3):
        e = eng.earliest_engagement(P, xd, xa, with_infimum=True)
        assert e is not None
        gaps.append(e.tau - e.tau_infimum)
    g = np.array(gaps)
    print(
        f"\n[gap] PAPER_PARAMS, {g.size} configs from the capture circle: tau - tau_infimum "
        f"max {g.max():.3e} median {np.median(g):.3e} share>1e-9 {np.mean(g > 1e-9):.2f}"
    )
    assert g.min() >= -1e-9
    assert g.max() < 0.05  # 256-gon; grows ~1/detour_sides (see report)


def test_eq8_unsafe_share_paper() -> None:
    shares = {}
    for spawn in (True, False):
        cfgs = paper_capture_circle_configs(300, 7, spawn=spawn)
        unsafe = [not eng.eq8_engagement(P, xd, xa).sensing_safe for xd, xa in cfgs]  # type: ignore[union-attr]
        shares[spawn] = float(np.mean(unsafe))
    print(
        f"\n[eq8] share of Eq. (8) plans that cross the sensing disc: intruders on the spawn "
        f"circle {shares[True]:.3f}, at uniform radius {shares[False]:.3f}"
    )
    assert 0.2 <= shares[True] <= 0.8
    assert 0.2 <= shares[False] <= 0.8


# --------------------------------------------------------------------------------------
# contact
# --------------------------------------------------------------------------------------


@given(admissible_params(), unit_floats(), angles(), unit_floats(), angles())
@settings(max_examples=150, deadline=None)
def test_contact_starts_now(p: GameParams, fr: float, th_a: float, fd: float, th_e: float) -> None:
    r_lo = p.surface_radial_range[0]
    r_a = r_lo + (p.spawn_radius - r_lo) * fr
    xa = (r_a * math.cos(th_a), r_a * math.sin(th_a))
    d = p.sensing_radius * fd * (1.0 - 1e-9)  # strictly inside: the boundary is a rounding toss-up
    xd = (xa[0] + d * math.cos(th_a + th_e), xa[1] + d * math.sin(th_a + th_e))
    assume(math.dist(xd, xa) <= p.sensing_radius)
    ref = geo.classify_contact(p, xa, xd)
    event(ref.outcome)
    for fn in (eng.earliest_engagement, eng.eq8_engagement, eng.first_intruder_engagement):
        e = fn(p, xd, xa)
        if ref.outcome != "capture":
            assert e is None
            continue
        assert e is not None
        assert e.method == "contact" and e.tau == 0.0 and e.outcome == ref.outcome
        assert e.point == xd and e.intruder_point == xa
        assert math.dist(e.capture_point, ref.point) <= 1e-12
        assert e.capture_duration == ref.duration
        # one zero-length leg at the defender's position: nothing to sample
        assert replay(p, xd, xa, e, on_boundary=False) == math.inf
    assert eng.is_capturable_safe(p, xd, xa) == (ref.outcome == "capture")
    assert (eng.infimum_tau(p, xd, xa) is None) == (ref.outcome != "capture")


def test_contact_outcomes_all_occur() -> None:
    """Sanity of the contact test's coverage: breach, escape and capture all arise."""
    seen = set()
    for th in np.linspace(0, math.pi, 25):
        for r in (0.2, 0.6, 0.99):
            for rad in (P.target_radius + 1.2, P.spawn_radius - 0.1, 6.0):
                xa = (rad, 0.0)
                xd = (rad + r * math.cos(th), r * math.sin(th))
                out = geo.classify_contact(P, xa, xd).outcome
                e = eng.earliest_engagement(P, xd, xa)
                assert (e is not None) == (out == "capture")
                seen.add(out)
    assert seen == {"breach", "escape", "capture"}


# --------------------------------------------------------------------------------------
# capturability
# --------------------------------------------------------------------------------------


@given(configurations())
@settings(max_examples=100, deadline=None)
def test_is_capturable_safe_consistent(cfg: tuple[GameParams, Point, Point]) -> None:
    p, xd, xa = cfg
    safe = eng.is_capturable_safe(p, xd, xa)
    assert safe == (eng.earliest_engagement(p, xd, xa) is not None)
    if not safe:
        return
    # sensing-safe capturable implies the paper's Omega_cap (Eq. 6-7), away from its boundary
    r_d, r_a = math.hypot(*xd), math.hypot(*xa)
    tm = geo.max_angular_separation(p, r_d, r_a)
    assert tm is not None
    if r_d > 0.0:
        dth = abs(geo.wrap_angle(math.atan2(xa[1], xa[0]) - math.atan2(xd[1], xd[0])))
        if dth < tm - 1e-6:
            assert geo.is_capturable(p, xd, xa)
        assert dth <= tm + 1e-6
    else:
        assert geo.is_capturable(p, xd, xa)


# --------------------------------------------------------------------------------------
# minimum total time
# --------------------------------------------------------------------------------------


def total_time_profile(p: GameParams, n: int = 20001) -> np.ndarray:
    """tau(phi) + t_cap(phi) up to a constant, on [0, pi]: intruder at (r', 0), defender at
    (r' + rho_A cos phi, rho_A sin phi), chase time from the Apollonius circle (Eq. 3, 10)."""
    phi = np.linspace(0.0, math.pi, n)
    al, ga, be = coeffs(p.speed_ratio)
    a, nu = p.sensing_radius, p.speed_ratio
    rp = surface_r(p, phi)
    cx, cy = al * rp - be * (rp + a * np.cos(phi)), -be * a * np.sin(phi)
    dc = np.hypot(cx, cy)
    rc = ga * a
    px, py = cx + rc * cx / dc, cy + rc * cy / dc
    tcap = np.hypot(px - rp, py) / nu
    return -rp / nu + tcap


def test_total_time_monotone_paper() -> None:
    assert eng.total_time_is_monotone(P)
    tot = total_time_profile(P)
    assert np.all(np.diff(tot) >= -1e-12)


@given(admissible_params())
@settings(max_examples=150, deadline=None)
def test_total_time_monotone_admissible(p: GameParams) -> None:
    tot = total_time_profile(p)
    independent = bool(np.all(np.diff(tot) >= -1e-12 * max(1.0, float(np.abs(tot).max()))))
    assert independent, "tau + t_cap decreases somewhere on [0, pi]"
    assert eng.total_time_is_monotone(p)


@given(configurations())
@settings(max_examples=60, deadline=None)
def test_min_total_time_is_earliest(cfg: tuple[GameParams, Point, Point]) -> None:
    p, xd, xa = cfg
    e = eng.earliest_engagement(p, xd, xa)
    m = eng.min_total_time_engagement(p, xd, xa)
    if e is None:
        assert m is None
        return
    assert m is not None and m.rule == "min-total"
    for name in eng.Engagement.__dataclass_fields__:
        if name != "rule":
            x, y = getattr(m, name), getattr(e, name)
            assert x == y or (isinstance(x, float) and math.isnan(x) and math.isnan(y)), name


# --------------------------------------------------------------------------------------
# the Eq. (8) optimum from the reach quartic against the certified search
# --------------------------------------------------------------------------------------


@given(configurations())
@settings(max_examples=400, deadline=None)
# the defender at the centre, the intruder on the x axis (q0_y = 0: every root double) and
# reachable only in a sliver next to phi = pi, where acos amplifies a root's error (found
# with --hypothesis-seed=24; the quartic path must fall back to the certified search here)
@example(
    (
        GameParams(
            target_radius=3.4255474956012186,
            sensing_radius=0.1,
            tsr_width=1.110185148973937,
            speed_ratio=0.32408984268924523,
            check_assumption=False,  # on the (2b) boundary: the solver's degenerate tie, kept as a solver case
        ),
        (0.0, 0.0),
        (4.535732644575155, 0.0),
    )
)
@example(
    (
        GameParams(
            target_radius=3.0, sensing_radius=0.125, tsr_width=0.9375, speed_ratio=0.3125, check_assumption=False
        ),
        (0.0, 0.0),
        (3.9375, 0.0),
    )
)
def test_quartic_eq8_matches_certified_search(cfg: tuple[GameParams, Point, Point]) -> None:
    """The closed-form path (roots of the reach quartic, one sign test per interval) and the
    general certified search find the same earliest point, kind and branch, for Eq. (8) and
    for the sensing-safe problem."""
    p, xd, xa = cfg
    fr = eng._frame(xd, xa)
    for kinds in ((eng.Kind.EQ8,), eng.KINDS_SAFE):
        a = eng._solve(p, fr, kinds, eng.DEFAULT_PLANNER, eq8="quartic")
        b = eng._solve(p, fr, kinds, eng.DEFAULT_PLANNER, eq8="certified")
        event("none" if a is None else f"{kinds[0]}: {a[1]}")
        assert (a is None) == (b is None), (kinds, a, b)
        if a is not None and b is not None:
            assert abs(a[0] - b[0]) <= 1e-12
            # on the intruder's line the branches tie up to rounding (q0_y ~ 1e-16): either may win
            assert a[1:] == b[1:] or abs(fr.q0[1]) <= 1e-12 * (1.0 + abs(fr.q0[0]))


def test_quartic_eq8_matches_certified_search_paper() -> None:
    """The same on 2000 games states of the paper's parameters drawn as the engine meets them
    (defender anywhere within the TSR, intruder anywhere between the surface and the spawn circle)."""
    rng = np.random.default_rng(7)
    lo, _ = P.surface_radial_range
    n_found = 0
    for _ in range(2000):
        r_a, th_a = rng.uniform(lo, P.spawn_radius), rng.uniform(0, 2 * math.pi)
        r_d, th_d = P.spawn_radius * math.sqrt(rng.uniform()), rng.uniform(0, 2 * math.pi)
        xa, xd = (r_a * math.cos(th_a), r_a * math.sin(th_a)), (r_d * math.cos(th_d), r_d * math.sin(th_d))
        fr = eng._frame(xd, xa)
        if math.hypot(*fr.q0) <= P.sensing_radius:
            continue
        a = eng._solve(P, fr, eng.KINDS_SAFE, eng.DEFAULT_PLANNER, eq8="quartic")
        b = eng._solve(P, fr, eng.KINDS_SAFE, eng.DEFAULT_PLANNER, eq8="certified")
        assert (a is None) == (b is None)
        if a is not None and b is not None:
            n_found += 1
            assert a[1:] == b[1:] and abs(a[0] - b[0]) <= 1e-12
    assert n_found > 200  # the sample exercises engagements, not only rejections
