"""Closed-form geometry of the game (paper sections II-B, III-A, III-B, IV).

Pure functions: floats (and numpy arrays where noted) in, floats out. No SimPy,
no random numbers, no I/O. Angles are radians; positions are ``(x, y)`` tuples
in the target-centred ground frame.

Conventions used throughout:

* ``phi`` is the *engagement offset*: the angle of the defender's engagement
  position as seen from the intruder, measured from the intruder's outward
  radial direction ``u(theta_A)``. ``phi = 0`` is directly behind the intruder
  (outwards), ``phi = pi`` directly in front of it (towards the target).
* The engagement surface (Eq. 4) has two mirror branches, ``phi`` and ``-phi``;
  along each, the intruder's radius ``r'`` at engagement decreases strictly
  from ``r_T + (gamma+beta) rho_A`` (``phi = 0``) to ``r_T + (gamma-beta) rho_A``
  (``phi = pi``), so the delay ``tau`` increases strictly with ``|phi|``.
* In the intruder's co-moving frame (origin at the intruder, x axis along its
  outward direction) the intruder's sensing disc stands still and the
  defender's relative velocity ranges over the unit disc centred at
  ``(nu, 0)``: the defender can move in every direction, at a speed that
  depends on the direction.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import NamedTuple, cast

import numpy as np

from tdsim.model import surface, tolerances
from tdsim.model.params import GameParams
from tdsim.model.surface import FloatOrArray

TANGENCY_TOL = 1e-9
"""Length tolerance of the tangency tests at the paper's rho_A = 1 (`tolerances.tangency_tol` in
general, relative to rho_A): an Apollonius circle that comes within it of the target (or of the TSR
boundary) without crossing it by more counts as capture. Surface engagements are tangent by
construction and land within ~1e-14."""

REACH_TIE_RTOL = 1e-12
"""Relative tolerance of the straight-reach test from the centre, |x_eng| <= tau: a defender
that arrives exactly when the intruder reaches the surface makes it (a tie, not a miss). At the
paper's parameters the intruder at the top of the surface r_T + (gamma + beta) rho_A has
|x_eng| = tau at phi = pi exactly (r_T = rho_A / (1 - nu)), and rounding put |x_eng| 4e-16 above."""

Point = tuple[float, float]


def unit(theta: float) -> Point:
    """u(theta) = (cos theta, sin theta)."""
    return (math.cos(theta), math.sin(theta))


def wrap_angle(theta: float) -> float:
    """theta wrapped to (-pi, pi]."""
    t = math.fmod(theta + math.pi, 2.0 * math.pi)
    if t <= 0.0:
        t += 2.0 * math.pi
    return t - math.pi


# --------------------------------------------------------------------------------------
# Apollonius circle and the full-information outcome (Eq. 3, 9, 10)
# --------------------------------------------------------------------------------------


def apollonius_circle(params: GameParams, x_a: Point, x_d: Point) -> tuple[float, float, float]:
    """Centre and radius of the Apollonius circle (Eq. 3).

    x_C = alpha x_A - beta x_D,  r_C = gamma |x_A - x_D|.
    The disc it bounds holds the points the intruder reaches strictly before the
    defender. Valid for any positions.
    """
    al, be, ga = params.alpha, params.beta, params.gamma
    cx = al * x_a[0] - be * x_d[0]
    cy = al * x_a[1] - be * x_d[1]
    r = ga * math.hypot(x_a[0] - x_d[0], x_a[1] - x_d[1])
    return cx, cy, r


class ContactOutcome(NamedTuple):
    """What the Apollonius circle at the start of a full-information phase decides."""

    outcome: str
    """'breach', 'escape' or 'capture'."""
    point: Point
    """Where the intruder runs: breach point on the target, exit point on the TSR
    boundary, or the capture point x_p (Eq. 10)."""
    duration: float
    """Time until that point is reached (intruder speed nu)."""
    clearance: float
    """|x_C| - r_C - r_T: distance by which the circle clears the target (<0: meets it)."""


def classify_contact(params: GameParams, x_a: Point, x_d: Point, tol: float | None = None) -> ContactOutcome:
    """Full-information outcome of an intruder at x_a that senses the defender at x_d.

    Rule (paper section III-B): breach if the Apollonius disc meets the target
    (|x_C| - r_C < r_T - tol); otherwise escape if it leaves the TSR
    (|x_C| + r_C > r_T + rho_T + tol); otherwise capture at the point of the circle
    farthest from the target, x_p = x_C + r_C u(theta_C) (Eq. 10). Tangency within
    ``tol`` counts as capture (default: `tolerances.tangency_tol` of the game, relative to rho_A;
    the engine passes the one of its clock's time). The breach (escape) point is the point of the target
    (TSR boundary) deepest inside the Apollonius disc, r_T u(theta_C)
    ((r_T + rho_T) u(theta_C)); the intruder runs straight to it, which it reaches
    strictly before the defender can.
    """
    if tol is None:
        tol = tolerances.tangency_tol(params)
    cx, cy, rc = apollonius_circle(params, x_a, x_d)
    dc = math.hypot(cx, cy)
    rt = params.target_radius
    clearance = dc - rc - rt
    ux, uy = _centre_direction(cx, cy, x_a)
    nu = params.speed_ratio
    if clearance < -tol:
        outcome, p = "breach", (rt * ux, rt * uy)
    elif dc + rc > params.spawn_radius + tol:
        outcome, p = "escape", (params.spawn_radius * ux, params.spawn_radius * uy)
    else:
        outcome, p = "capture", (cx + rc * ux, cy + rc * uy)
    return ContactOutcome(outcome, p, math.hypot(p[0] - x_a[0], p[1] - x_a[1]) / nu, clearance)


def capture_point(params: GameParams, x_a: Point, x_d: Point) -> Point:
    """x_p = x_C + r_C u(theta_C): the Apollonius point farthest from the target (Eq. 10)."""
    cx, cy, rc = apollonius_circle(params, x_a, x_d)
    ux, uy = _centre_direction(cx, cy, x_a)
    return (cx + rc * ux, cy + rc * uy)


def _centre_direction(cx: float, cy: float, x_a: Point) -> Point:
    """u(theta_C); when the centre is the origin every direction is as far: use the intruder's."""
    dc = math.hypot(cx, cy)
    if dc > 0.0:
        return cx / dc, cy / dc
    ra = math.hypot(*x_a)
    return (x_a[0] / ra, x_a[1] / ra) if ra > 0 else (1.0, 0.0)


def capture_duration(params: GameParams, x_a: Point, x_d: Point) -> float:
    """Duration of the full-information chase to x_p: |x_p - x_D| = |x_p - x_A| / nu.

    For a contact at distance rho_A with x_D = x_A + rho_A u(theta_e) this equals
    alpha rho_A sqrt(1 + nu^2 - 2 nu cos(theta_e - theta_C)) -- the paper's remark in
    section IV prints ``+ 2 nu cos``, a sign slip (frontal engagement must give
    rho_A / (1 - nu)). See `capture_duration_remark`.
    """
    px, py = capture_point(params, x_a, x_d)
    return math.hypot(px - x_d[0], py - x_d[1])


def capture_duration_remark(params: GameParams, theta_e: float, theta_c: float) -> float:
    """alpha rho_A sqrt(1 + nu^2 - 2 nu cos(theta_e - theta_C)) (section IV remark, corrected).

    Valid for contacts at exactly distance rho_A (x_D = x_A + rho_A u(theta_e)).
    Range: rho_A/(1+nu) (defender behind, theta_e = theta_C) to rho_A/(1-nu) (frontal).
    """
    nu = params.speed_ratio
    return (
        params.alpha
        * params.sensing_radius
        * math.sqrt(max(0.0, 1.0 + nu * nu - 2.0 * nu * math.cos(theta_e - theta_c)))
    )


# --------------------------------------------------------------------------------------
# Engagement surface (Eq. 4)
# --------------------------------------------------------------------------------------


def surface_sin2(params: GameParams, r: float) -> float:
    """sin^2(phi/2) of the engagement surface at intruder radius r (Eq. 4).

    sin^2(phi/2) = ((r_T + gamma rho_A)^2 - (r - beta rho_A)^2) / (4 beta rho_A r).
    In [0, 1] exactly on `GameParams.surface_radial_range`; outside it no
    engagement at that radius gives a circle tangent to the target.
    """
    a, be, ga = params.sensing_radius, params.beta, params.gamma
    return ((params.target_radius + ga * a) ** 2 - (r - be * a) ** 2) / (4.0 * be * a * r)


def surface_phi(params: GameParams, r: float) -> float:
    """Engagement offset |phi| in [0, pi] at intruder radius r (Eq. 4); r in the radial range.

    Raises ValueError outside `GameParams.surface_radial_range`.
    """
    lo, hi = params.surface_radial_range
    slack = 1e-12 * params.sensing_radius  # relative: the radial range is a few rho_A wide
    if not lo - slack <= r <= hi + slack:
        raise ValueError(f"r={r!r}: engagement surface exists only for {lo:.12g} <= r <= {hi:.12g}")
    s2 = min(1.0, max(0.0, surface_sin2(params, r)))
    return 2.0 * math.asin(math.sqrt(s2))


def surface_radius(params: GameParams, phi: FloatOrArray) -> FloatOrArray:
    """Intruder radius r'(phi) at which offset phi lies on the surface (inverse of Eq. 4).

    r' = beta rho_A cos(phi) + sqrt((r_T + gamma rho_A)^2 - beta^2 rho_A^2 sin^2(phi)),
    the positive root of r'^2 - 2 beta rho_A cos(phi) r' + beta^2 rho_A^2 - (r_T+gamma rho_A)^2
    = 0 (Eq. 4 with 2 sin^2(phi/2) = 1 - cos phi). Valid for every phi; strictly
    decreasing in |phi| on [0, pi]. Accepts numpy arrays. Evaluated by `surface.radius`.
    """
    return surface.radius(*surface.shape_terms(params), phi)


def surface_tau(params: GameParams, r_a: float, phi: FloatOrArray) -> FloatOrArray:
    """Delay tau(phi) = (r_A - r'(phi)) / nu until an intruder now at radius r_A reaches r'(phi)."""
    return cast(FloatOrArray, (r_a - surface_radius(params, phi)) / params.speed_ratio)


def surface_point(params: GameParams, x_a: Point, phi: float) -> tuple[float, Point, Point]:
    """The surface engagement at offset phi for an intruder now at x_a.

    Returns (tau, intruder position at tau, defender engagement position
    x_A(tau) + rho_A u(theta_A + phi)). tau may be negative if the intruder is
    already inside r'(phi); callers restrict phi to tau >= 0.
    """
    r_a = math.hypot(*x_a)
    th = math.atan2(x_a[1], x_a[0])
    rp = float(surface_radius(params, phi))
    tau = (r_a - rp) / params.speed_ratio
    xa = (rp * math.cos(th), rp * math.sin(th))
    a = params.sensing_radius
    xd = (xa[0] + a * math.cos(th + phi), xa[1] + a * math.sin(th + phi))
    return tau, xa, xd


def surface_engagement_outcome(params: GameParams, phi: float) -> tuple[float, float]:
    """(theta_e - theta_C, capture duration) of the surface engagement at offset phi.

    In the intruder-aligned frame the Apollonius centre is
    (r' - beta rho_A cos phi, -beta rho_A sin phi); theta_e = phi. The duration is
    `capture_duration_remark`'s; `surface_outcome` evaluates both from the game's terms.
    """
    beta_rho, k_squared = surface.shape_terms(params)
    return surface_outcome(beta_rho, k_squared, params.alpha * params.sensing_radius, params.speed_ratio, phi)


def surface_outcome(beta_rho: float, k_squared: float, alpha_rho: float, nu: float, phi: float) -> tuple[float, float]:
    """`surface_engagement_outcome` from beta rho_A, (r_T + gamma rho_A)^2, alpha rho_A and nu (scalars, the
    C library's rounding: `surface.radius` with ``math``)."""
    rp = surface.radius(beta_rho, k_squared, phi, math)
    theta_c = math.atan2(-beta_rho * math.sin(phi), rp - beta_rho * math.cos(phi))
    return phi - theta_c, alpha_rho * math.sqrt(max(0.0, 1.0 + nu * nu - 2.0 * nu * math.cos(phi - theta_c)))


# --------------------------------------------------------------------------------------
# Sensing: first contact of two constant-velocity motions
# --------------------------------------------------------------------------------------


def first_contact_time(rel_pos: Point, rel_vel: Point, radius: float, t_max: float = math.inf) -> float | None:
    """First t in [0, t_max] with |rel_pos + rel_vel t| <= radius, or None.

    rel_pos, rel_vel: position and velocity of one agent relative to the other
    (both constant). Closed form: the smaller root of
    |v|^2 t^2 + 2 (p.v) t + |p|^2 - radius^2 = 0. Returns 0.0 if already within
    ``radius`` (or on its boundary moving in); None when on the boundary moving out.
    Grazing (double root) counts as contact.
    """
    px, py = rel_pos
    vx, vy = rel_vel
    c = px * px + py * py - radius * radius
    b = px * vx + py * vy  # half the linear coefficient
    if c <= 0.0:
        # inside, or on the boundary moving in; on the boundary (to rounding) moving out
        # is no contact, so that a grazing touch is counted once, not forever
        if b < 0.0 or c < -1e-12 * radius * radius:
            return 0.0
        return None
    if b >= 0.0:
        return None  # moving apart (or parallel) and outside: never closer than now
    a2 = vx * vx + vy * vy
    disc = b * b - a2 * c
    if disc < 0.0:
        return None
    # smaller root, in the cancellation-free form c / (-b + sqrt(disc))
    t = c / (-b + math.sqrt(disc))
    if t > t_max:
        return None
    return t


def exit_time(rel_pos: Point, rel_vel: Point, radius: float) -> float:
    """Time at which a relative motion now inside the disc |p| <= radius leaves it (inf if never).

    The larger root of the quadratic of `first_contact_time`.
    """
    px, py = rel_pos
    vx, vy = rel_vel
    a2 = vx * vx + vy * vy
    if a2 == 0.0:
        return math.inf
    b = px * vx + py * vy
    c = px * px + py * py - radius * radius
    disc = max(0.0, b * b - a2 * c)
    return max(0.0, (-b + math.sqrt(disc)) / a2)


# --------------------------------------------------------------------------------------
# Reachability in the intruder's co-moving frame
# --------------------------------------------------------------------------------------


def relative_leg_time(dx: float, dy: float, nu: float) -> float:
    """Minimum time for a relative displacement (dx, dy) in the intruder-aligned co-moving frame.

    The intruder moves with velocity (-nu, 0); the defender (speed <= 1) needs the
    least t with |d + v_A t| <= t:
    t = (-nu dx + sqrt(nu^2 dx^2 + (1 - nu^2) |d|^2)) / (1 - nu^2),
    evaluated without cancellation. Equivalently |d| / s(e), s(e) the top relative
    speed in direction e. Any longer duration is also feasible along the same
    straight relative leg.
    """
    d2 = dx * dx + dy * dy
    if d2 == 0.0:
        return 0.0
    k = 1.0 - nu * nu
    s = math.sqrt(nu * nu * dx * dx + k * d2)
    if dx >= 0.0:
        return d2 / (nu * dx + s)
    return (s - nu * dx) / k


def reach_quartic(params: GameParams, r_a: float, q0: Point) -> list[float]:
    """Coefficients (highest degree first) of the quartic Q(r') whose real roots contain
    every surface point exactly at straight-line reach (the boundary of Eq. 8's feasible set).

    In intruder-aligned axes (x along u(theta_A)) let X = r_A + q0_x, Y = q0_y be the
    defender's coordinates, a = rho_A, K = r_T + gamma a, w = beta^2 a^2 - K^2. The surface
    point at offset phi has intruder radius r' with cos(phi) = (r'^2 + w) / (2 beta a r')
    (Eq. 4), and the Eq. (8) equality |(r' + a cos phi - X, a sin phi - Y)| = (r_A - r')/nu
    reads M(r') = 2 a Y r' sin(phi) with
    M(r') = r' [(r' - X)^2 + a^2 + Y^2 - ((r_A - r')/nu)^2] + (r' - X)(r'^2 + w)/beta,
    whose cubic term 1 - 1/nu^2 + 1/beta vanishes (beta = nu^2/(1 - nu^2)), leaving
    M = m2 r'^2 + m1 r' + m0. Squaring with sin^2 = 1 - cos^2 gives
    Q(r') = M(r')^2 - Y^2 [4 a^2 r'^2 - (r'^2 + w)^2 / beta^2] = 0.
    Every zero of the reach margin on either branch (phi and -phi, i.e. Y and -Y) is a
    root; squaring may add roots (the other branch's, or |cos| > 1), so callers check each.
    Valid for every admissible game and r_A > 0. Evaluated by `tdsim.model.solver.quartic.coefficients`.
    """
    from tdsim.model.detour import DEFAULT_PLANNER  # here: both import this module
    from tdsim.model.solver import game, quartic

    out = np.empty(5)
    quartic.coefficients(game.game_array(params, DEFAULT_PLANNER), float(r_a), float(q0[0]), float(q0[1]), out)
    return [float(c) for c in out]


def straight_is_safe(q0: Point, q1: Point, radius: float) -> bool:
    """Does the segment q0 -> q1 (q1 on the circle |q| = radius) stay outside the open disc?

    With |q0| >= radius, the squared distance along the segment is a convex
    quadratic equal to radius^2 at the end; it stays >= radius^2 iff it is
    non-increasing at the end: (q1 - q0) . q1 <= 0, i.e. q0 . q1 >= radius^2.
    """
    return q0[0] * q1[0] + q0[1] * q1[1] >= radius * radius * (1.0 - 1e-15)


# --------------------------------------------------------------------------------------
# Capturability after the paper (Eq. 6 generalised): straight reach, no sensing check
# --------------------------------------------------------------------------------------


def reach_angle(params: GameParams, r_defender: float, r_intruder: float, phi: np.ndarray) -> np.ndarray:
    """Eq. (6) at surface offsets phi, uncapped: arccos((r_eng^2 + r^2 - tau^2) / (2 r_eng r)) + phi_eng.

    r_eng, phi_eng: the polar coordinates of the engagement point relative to the intruder's direction
    (Eq. 6b-c), r = r_defender, tau >= 0 the delay at phi; -inf where the point is out of reach. From
    the centre the angle is pi where the point is reached (`reaches_from_centre`).
    """
    rp = surface_radius(params, phi)
    tau = np.maximum((r_intruder - rp) / params.speed_ratio, 0.0)
    a = params.sensing_radius
    ex, ey = rp + a * np.cos(phi), a * np.sin(phi)
    reng = np.hypot(ex, ey)
    if r_defender == 0.0:
        return np.where(reaches_from_centre(reng, tau), math.pi, -np.inf)
    arg = (reng**2 + r_defender**2 - tau**2) / (2.0 * reng * r_defender)
    return np.where(arg > 1.0, -np.inf, np.arccos(np.clip(arg, -1.0, 1.0)) + np.arctan2(ey, ex))


def reaches_from_centre(r_eng: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """A defender at the centre reaches engagement points at distance r_eng within delays tau (ties count)."""
    return np.asarray(r_eng <= tau + REACH_TIE_RTOL * np.maximum(r_eng, 1.0))


def reachable_offsets(params: GameParams, r_intruder: float, samples: int) -> np.ndarray | None:
    """``samples`` offsets from the least one the intruder at r_intruder still reaches (tau >= 0) to pi;
    None below the surface."""
    lo, hi = params.surface_radial_range
    if r_intruder < lo:
        return None
    return np.linspace(0.0 if r_intruder >= hi else surface_phi(params, r_intruder), math.pi, samples)


def refine_maximum(
    objective: Callable[[float], float], phi: np.ndarray, i: int, xatol: float = 1e-13
) -> tuple[float, float] | None:
    """(x, objective(x)) of a bounded scalar search for the maximum on the samples' bracket around
    phi[i] (None: no bracket). The bracket's ends may lie where the objective is -inf (e.g. when one
    sample alone is reachable): Brent's parabolic step then computes 0 * inf = NaN, and the method
    takes a golden-section step instead, as it is meant to; only numpy's report of that NaN is silenced."""
    from scipy.optimize import minimize_scalar

    a, b = float(phi[max(i - 1, 0)]), float(phi[min(i + 1, phi.size - 1)])
    if not b > a:
        return None
    with np.errstate(invalid="ignore"):
        res = minimize_scalar(lambda x: -objective(x), bounds=(a, b), method="bounded", options={"xatol": xatol})
    return float(res.x), -float(res.fun)


def max_angular_separation(
    params: GameParams, r_defender: float, r_intruder: float, samples: int = 4097
) -> float | None:
    """theta_max of Eq. (6) generalised to an intruder at radius r_intruder.

    theta_max = max over surface points (tau, phi) with tau >= 0 of `reach_angle`, capped at pi. This
    is the paper's straight-line reach test (Eq. 8's constraint); it ignores sensing safety.
    Returns None where no angular separation allows a surface engagement.
    The maximum over the surface is located on a dense sample and refined by a
    bounded scalar search on the neighbouring bracket.
    Conditioning: for a defender at a tiny radius r the arccos argument carries a rounding
    error of about eps R / r near -1, so the angle is good to about sqrt(2 eps R / r)
    (1.9e-5 at r = 4e-6, R = 6), not to 1e-9.
    """
    phi = reachable_offsets(params, r_intruder, samples)
    if phi is None:
        return None
    vals = np.minimum(reach_angle(params, r_defender, r_intruder, phi), math.pi)
    i = int(np.argmax(vals))
    best = float(vals[i])
    if not math.isfinite(best):
        return None
    if best >= math.pi:
        return math.pi
    found = refine_maximum(
        lambda p: float(min(reach_angle(params, r_defender, r_intruder, np.array([p]))[0], math.pi)), phi, i
    )
    if found is not None:
        best = max(best, found[1])
    return min(best, math.pi)


def is_capturable(params: GameParams, defender_xy: Point, intruder_xy: Point, samples: int = 4097) -> bool:
    """The paper's Omega_cap test: |theta_A - theta_D| <= theta_max(r_D, r_A) (Eq. 7).

    Straight reach only (Eq. 8), no sensing safety. The engine's planner uses the
    sensing-safe `tdsim.model.engagement.is_capturable_safe` instead. ``samples``: those of
    `max_angular_separation`'s first search.
    """
    r_d = math.hypot(*defender_xy)
    r_a = math.hypot(*intruder_xy)
    tm = max_angular_separation(params, r_d, r_a, samples)
    if tm is None:
        return False
    if r_d == 0.0:
        return True
    dth = abs(wrap_angle(math.atan2(intruder_xy[1], intruder_xy[0]) - math.atan2(defender_xy[1], defender_xy[0])))
    return dth <= tm
