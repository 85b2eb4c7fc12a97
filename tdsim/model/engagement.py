"""Exact engagement solver: when and where the defender starts a full-information phase.

Given the defender's position and an intruder in its radial run, find the
earliest delay tau at which the defender can stand on the intruder's
engagement surface (Eq. 4), so that the Apollonius circle is tangent to the
target and the capture happens on the capture circle.

The paper's Eq. (8) asks only that the surface point be within straight-line reach,
``|x_A(tau) + rho_A u(theta_e) - x_D| <= tau``; it ignores that the straight path may cross the
intruder's sensing disc first, which starts the full-information phase early, from a different
configuration. The sensing-safe solve works in the intruder's co-moving frame, where the disc stands
still: a straight relative leg is safe iff it reaches the disc from outside (q0 . q1 >= rho_A^2);
otherwise the fastest way is a tangent leg and a slide along the circle (an *infimum*), which the
executed plan replaces by a circumscribed polygon of straight legs just outside the disc
(`detour.PlannerConfig`). The earliest feasible point is found by a certified search, never a grid.

This module is the public API (`Engagement`, `Leg`, the solvers) and the assembly of an `Engagement`
from the solver's answer. The solver is `tdsim.model.solver`, one source in kernel form: each solve
(the reach test, the reach quartic, both branches, the search and the plan's legs) is one kernel
call, compiled or, with ``TDSIM_KERNELS=python``, the same functions interpreted.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from enum import StrEnum
from functools import lru_cache, partial
from typing import Any, NamedTuple

import numpy as np

from tdsim.model import geometry as geo
from tdsim.model import jit, surface, tolerances
from tdsim.model.detour import DEFAULT_PLANNER, PlannerConfig
from tdsim.model.geometry import Point
from tdsim.model.params import GameParams
from tdsim.model.solver import game, plan
from tdsim.model.solver import solve as solver

__all__ = [
    "DEFAULT_PLANNER",
    "KINDS_INF",
    "KINDS_SAFE",
    "Engagement",
    "Kind",
    "Leg",
    "PlannerConfig",
    "earliest_capture_delay",
    "earliest_engagement",
    "eq8_engagement",
    "first_intruder_engagement",
    "infimum_tau",
    "is_capturable_safe",
    "min_total_time_engagement",
    "reach_possible",
    "total_time_is_monotone",
]


class Kind(StrEnum):
    """How the defender reaches a surface point rho_A u(phi) of the intruder's co-moving frame, as the
    solver reports it: a straight leg, the polygon detour around the sensing disc on either side, or the
    detour's tangent-and-arc infimum. Values are the solver's strings (a Kind compares equal to them);
    ``method`` is the public `Engagement.method` of its plan ('' for the infimum kinds, bounds never
    flown). The piece functions of each kind are `tdsim.model.solver.pieces`.
    """

    method: str

    def __new__(cls, value: str, method: str) -> Kind:
        obj = str.__new__(cls, value)
        obj._value_, obj.method = value, method
        return obj

    EQ8 = ("eq8", "straight")
    """The paper's Eq. (8): a straight leg, sensing ignored (its plan is a 'straight' one)."""
    STRAIGHT = ("straight", "straight")
    """A straight leg that reaches the disc from outside (q0 . q1 >= rho_A^2)."""
    DETOUR_CCW = ("detour-ccw", "detour-ccw")
    DETOUR_CW = ("detour-cw", "detour-cw")
    """The polygon detour around the disc, counter-clockwise or clockwise."""
    INF_CCW = ("inf-ccw", "")
    INF_CW = ("inf-cw", "")
    """The tangent-and-arc infimum of the detour (a bound, never flown)."""


KINDS_SAFE = (Kind.STRAIGHT, Kind.DETOUR_CCW, Kind.DETOUR_CW)
"""The executed sensing-safe plans, in tie-breaking order."""
KINDS_INF = (Kind.STRAIGHT, Kind.INF_CCW, Kind.INF_CW)
"""The infimum problem: straight where visible, tangent and arc otherwise."""


class Leg(NamedTuple):
    """Constant-velocity ground leg from (x0, y0) at time t0 to (x1, y1) at t1.

    ``vx, vy`` is the velocity actually flown when the planner knows it exactly (from the
    leg's small relative displacement); otherwise (NaN) it is derived from the end points.
    For legs far shorter than their coordinates the derived value carries a relative
    rounding error of ulp(|x|) / length; the stored one does not.

    Immutable: a named tuple, which the engine builds about ten of per intruder three times faster
    than a frozen dataclass (benchmarks/profile_engine.py).
    """

    t0: float
    t1: float
    x0: float
    y0: float
    x1: float
    y1: float
    vx: float = math.nan
    vy: float = math.nan

    @property
    def velocity(self) -> Point:
        if self.vx == self.vx:  # not NaN
            return (self.vx, self.vy)
        dt = self.t1 - self.t0
        if dt <= 0.0:
            return (0.0, 0.0)
        return ((self.x1 - self.x0) / dt, (self.y1 - self.y0) / dt)

    def position(self, t: float) -> Point:
        """Position at time t (clamped to the leg)."""
        dt = self.t1 - self.t0
        if dt <= 0.0:
            return (self.x1, self.y1)
        s = min(1.0, max(0.0, (t - self.t0) / dt))
        return (self.x0 + s * (self.x1 - self.x0), self.y0 + s * (self.y1 - self.y0))

    def shifted(self, dt: float) -> Leg:
        return Leg(self.t0 + dt, self.t1 + dt, self.x0, self.y0, self.x1, self.y1, self.vx, self.vy)


@dataclass(frozen=True, slots=True)
class Engagement:
    """A planned engagement; times are relative to the moment of planning.

    tau: delay until the full-information phase starts (the plan's end).
    point: defender's engagement position; intruder_point: the intruder's then.
    capture_point, capture_duration: outcome of that configuration (Eq. 10).
    legs: the defender's motion plan, constant-velocity ground legs from 0 to tau.
    phi: signed engagement offset; method: 'straight', 'detour-ccw', 'detour-cw',
    'contact' (already in contact) or 'wait' (go, then hold still).
    rule: 'earliest', 'eq8', 'first-intruder' or 'min-total'.
    sensing_safe: the plan keeps the defender outside the intruder's sensing disc
    until tau (always True for 'earliest'; checked for the others).
    tau_infimum: the tangent-and-arc infimum of the same problem (nan if not asked).
    outcome: the contact outcome the configuration gives ('capture' on the surface).
    """

    tau: float
    point: Point
    intruder_point: Point
    capture_point: Point
    capture_duration: float
    legs: tuple[Leg, ...]
    phi: float
    method: str
    rule: str
    sensing_safe: bool
    tau_infimum: float
    outcome: str

    @property
    def capture_time(self) -> float:
        """tau + capture duration: when the capture happens, relative to planning."""
        return self.tau + self.capture_duration


# --------------------------------------------------------------------------------------
# the frame of one problem
# --------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class _Frame:
    r_a: float
    cos_t: float
    sin_t: float
    q0: Point  # defender relative to intruder, intruder-aligned axes
    x_a: Point
    x_d: Point


def _frame(defender_xy: Point, intruder_xy: Point) -> _Frame:
    r_a = math.hypot(*intruder_xy)
    if r_a == 0.0:
        raise ValueError("intruder at the target centre has no radial direction")
    c, s = intruder_xy[0] / r_a, intruder_xy[1] / r_a
    dx, dy = defender_xy[0] - intruder_xy[0], defender_xy[1] - intruder_xy[1]
    q0 = (c * dx + s * dy, -s * dx + c * dy)
    return _Frame(
        r_a, c, s, q0, (float(intruder_xy[0]), float(intruder_xy[1])), (float(defender_xy[0]), float(defender_xy[1]))
    )


_MODE_OF_KINDS = {KINDS_SAFE: solver.SAFE, (Kind.EQ8,): solver.EQ8_ONLY, KINDS_INF: solver.INFIMUM}
KIND_OF_CODE = (Kind.EQ8, Kind.STRAIGHT, Kind.DETOUR_CCW, Kind.DETOUR_CW, Kind.INF_CCW, Kind.INF_CW)
"""The `Kind` of each kind code of the solver kernels (`solver.solve`'s codes)."""

_last_game: list[Any] = [None, None, None, None, None, None]
"""(params, config, game array, plan rows, tie shift, tangency tolerance) of the last solve: the engine asks
one game at a time, and hashing a `GameParams` for the cache costs more than the solve of an intruder that
cannot be captured (so do the tolerances, computed once here)."""


def _game(params: GameParams, cfg: PlannerConfig) -> np.ndarray:
    last = _last_game
    if last[0] is not params or last[1] is not cfg:
        g = game.game_array(params, cfg)
        last[0], last[1], last[2], last[3] = params, cfg, g, plan.plan_rows(g)
        last[4] = params.speed_ratio * tolerances.tie_time(params)
        last[5] = tolerances.tangency_tol(params)
    return last[2]


_fast_calls: dict[int, Any] = {}
"""id of a kernel as bound (compiled or plain) -> the cheapest way to call it (`jit.entry_point`)."""


def _fast(kernel: Any) -> Any:
    call = jit.entry_point(kernel)
    if call is not kernel or not hasattr(kernel, "overloads"):  # compiled, or the plain function
        _fast_calls[id(kernel)] = call
    return call


def _failed(status: int) -> None:
    if status == solver.FAILED:
        raise RuntimeError(
            "engagement solver: the certified search could not finish (Brent's method met a NaN or did not"
            " converge, or a table overflowed); please report the game and positions"
        )


def reach_possible(params: GameParams, r_a: float, q0: Point, r_low: float | None = None) -> bool:
    """Cheap necessary condition for any surface engagement (straight reach or safe), `solver.reach_possible`.

    ``r_low``: the caller's copy of the surface's lower radius (the game's own is used)."""
    return bool(solver.reach_possible(_game(params, DEFAULT_PLANNER), float(r_a), float(q0[0]), float(q0[1])))


def _solve(
    params: GameParams, fr: _Frame, kinds: tuple[Kind, ...], cfg: PlannerConfig, eq8: str = "quartic"
) -> tuple[float, Kind, int] | None:
    """Earliest (phi >= 0, kind, branch) over both branches (`solver.solve`). ``eq8='quartic'`` finds each
    branch's Eq. (8) optimum from the reach quartic's breaks (default); ``'certified'`` by the certified
    search (the reference it is tested against)."""
    status, phi, code, branch = solver.solve(
        _game(params, cfg), fr.r_a, fr.q0[0], fr.q0[1], math.hypot(*fr.q0), _MODE_OF_KINDS[kinds], eq8 == "certified"
    )
    _failed(status)
    return (phi, KIND_OF_CODE[code], branch) if status == solver.FOUND else None


def _tau_of(params: GameParams, cfg: PlannerConfig, r_a: float, phi: float) -> float:
    return float(plan.plan_tau(_game(params, cfg), r_a, phi))


def _contact_engagement(params: GameParams, fr: _Frame, rule: str) -> Engagement | None:
    """The defender is already inside the sensing disc: the phase starts now."""
    out = geo.classify_contact(params, fr.x_a, fr.x_d)
    if out.outcome != "capture":
        return None
    leg = Leg(0.0, 0.0, fr.x_d[0], fr.x_d[1], fr.x_d[0], fr.x_d[1])
    phi = math.atan2(fr.q0[1], fr.q0[0])
    return Engagement(
        0.0, fr.x_d, fr.x_a, out.point, out.duration, (leg,), phi, "contact", rule, True, 0.0, out.outcome
    )


def _planned(
    params: GameParams, defender_xy: Point, intruder_xy: Point, cfg: PlannerConfig, mode: int, rule: str
) -> Engagement | None:
    """The engagement of ``rule`` (mode `solver.SAFE` or `solver.EQ8_ONLY`): one kernel call solves (the only
    one when there is no engagement), one more builds the plan."""
    xa_x, xa_y = float(intruder_xy[0]), float(intruder_xy[1])
    xd_x, xd_y = float(defender_xy[0]), float(defender_xy[1])
    r_a = math.hypot(xa_x, xa_y)
    if r_a == 0.0:
        raise ValueError("intruder at the target centre has no radial direction")
    c, s = xa_x / r_a, xa_y / r_a
    dx, dy = xd_x - xa_x, xd_y - xa_y
    qx, qy = c * dx + s * dy, -s * dx + c * dy
    rho0 = math.hypot(qx, qy)
    if rho0 <= params.sensing_radius:
        return _contact_engagement(params, _frame(defender_xy, intruder_xy), rule)
    last = _last_game
    if last[0] is not params or last[1] is not cfg:
        _game(params, cfg)
    g = last[2]
    tied = solver.solve_or_tie  # as bound now: compiled or interpreted; one kernel call per solve
    status, phi, code, branch = (_fast_calls.get(id(tied)) or _fast(tied))(g, r_a, qx, qy, rho0, mode, False, last[4])
    if status != solver.FOUND:
        _failed(status)
        return None
    rows = np.empty((last[3], 8))  # per plan (the kernels release the GIL: no buffer shared by threads)
    build = plan.build
    tau, n = (_fast_calls.get(id(build)) or _fast(build))(
        g, r_a, c, s, xa_x, xa_y, xd_x, xd_y, qx, qy, rho0, phi, code, branch, rows
    )
    if n < 0:
        _failed(solver.FAILED)
    legs = tuple(map(_leg_of_row, rows[:n].tolist()))
    final = legs[-1]
    start = (final.x1, final.y1)
    nu = params.speed_ratio
    x_int = (xa_x + (-nu * c) * tau, xa_y + (-nu * s) * tau)
    out = geo.classify_contact(params, x_int, start, last[5])  # last[0] is params (above)
    kind = KIND_OF_CODE[code]
    if kind is Kind.EQ8:
        # the solver's own visibility criterion (q0 . q1 >= rho_A^2), not a sampled replay
        a = params.sensing_radius
        safe = geo.straight_is_safe((qx, qy if branch > 0 else -qy), (a * math.cos(phi), a * math.sin(phi)), a)
    else:
        safe = True
    return Engagement(
        tau, start, x_int, out.point, out.duration, legs, phi * branch, kind.method, rule, safe, math.nan, out.outcome
    )


_leg_of_row = partial(tuple.__new__, Leg)
"""A `Leg` from a list of its eight fields, in C (the named tuple's ``__new__`` is a Python function)."""


def _plan_is_safe(params: GameParams, fr: _Frame, legs: tuple[Leg, ...], tau: float, tol: float = 1e-9) -> bool:
    """True iff the legs stay outside the intruder's sensing disc (by tol) before tau - tol."""
    nu = params.speed_ratio
    va = (-nu * fr.cos_t, -nu * fr.sin_t)
    a = params.sensing_radius
    for leg in legs:
        if leg.t1 <= leg.t0:
            continue
        ia = (fr.x_a[0] + va[0] * leg.t0, fr.x_a[1] + va[1] * leg.t0)
        v = leg.velocity
        rel_p = (leg.x0 - ia[0], leg.y0 - ia[1])
        rel_v = (v[0] - va[0], v[1] - va[1])
        t = geo.first_contact_time(rel_p, rel_v, a - tol, leg.t1 - leg.t0)
        if t is not None and leg.t0 + t < tau - tol:
            return False
    return True


# --------------------------------------------------------------------------------------
# public API
# --------------------------------------------------------------------------------------


def earliest_engagement(
    params: GameParams,
    defender_xy: Point,
    intruder_xy: Point,
    *,
    config: PlannerConfig = DEFAULT_PLANNER,
    with_infimum: bool = False,
) -> Engagement | None:
    """Earliest sensing-safe surface engagement of an intruder in its radial run, or None.

    The returned plan keeps the defender outside the intruder's sensing disc until
    ``tau`` and puts it on the disc's boundary exactly at ``tau``, at a surface
    point (capture on the capture circle). If the defender is already within the
    disc, the full-information phase starts now (``method='contact'``) and the
    engagement exists only if that configuration is a capture.
    ``with_infimum`` also solves the tangent-and-arc infimum problem (``tau_infimum``).
    """
    eng = _planned(params, defender_xy, intruder_xy, config, solver.SAFE, "earliest")
    if with_infimum and eng is not None and eng.method != "contact":
        fr = _frame(defender_xy, intruder_xy)
        inf = _solve(params, fr, KINDS_INF, config)
        eng = replace(eng, tau_infimum=math.nan if inf is None else _tau_of(params, config, fr.r_a, inf[0]))
    return eng


def earliest_capture_delay(
    params: GameParams, defender_xy: Point, intruder_xy: Point, *, config: PlannerConfig = DEFAULT_PLANNER
) -> float:
    """tau + capture duration of `earliest_engagement` (inf when there is none), without building the plan.

    One solver call: the plan's tau (``plan_tau`` of the solver's offset, as the plan is timed) plus the
    capture duration of the surface engagement at that offset (`geometry.surface_engagement_outcome`).
    It agrees with ``earliest_engagement(...).capture_time`` to rounding (the plan computes the
    duration from its legs' end point); an uncapturable intruder costs the solver's cheap rejection only.
    """
    xa_x, xa_y = float(intruder_xy[0]), float(intruder_xy[1])
    r_a = math.hypot(xa_x, xa_y)
    if r_a == 0.0:
        raise ValueError("intruder at the target centre has no radial direction")
    c, s = xa_x / r_a, xa_y / r_a
    dx, dy = float(defender_xy[0]) - xa_x, float(defender_xy[1]) - xa_y
    qx, qy = c * dx + s * dy, -s * dx + c * dy
    rho0 = math.hypot(qx, qy)
    if rho0 <= params.sensing_radius:
        contact = _contact_engagement(params, _frame(defender_xy, intruder_xy), "earliest")
        return math.inf if contact is None else contact.capture_duration
    g = _game(params, config)
    tied = solver.solve_or_tie
    status, phi, _code, _branch = (_fast_calls.get(id(tied)) or _fast(tied))(
        g, r_a, qx, qy, rho0, solver.SAFE, False, _last_game[4]
    )
    if status != solver.FOUND:
        _failed(status)
        return math.inf
    terms = _last_terms
    if terms[0] is not params:
        beta_rho, k_squared = surface.shape_terms(params)
        terms[:] = [params, beta_rho, k_squared, params.alpha * params.sensing_radius, params.speed_ratio]
    _, beta_rho, k_squared, alpha_rho, nu = terms
    return float(plan.plan_tau(g, r_a, phi)) + geo.surface_outcome(beta_rho, k_squared, alpha_rho, nu, phi)[1]


_last_terms: list[Any] = [None, 0.0, 0.0, 0.0, 0.0]
"""(params, beta rho_A, K^2, alpha rho_A, nu) of the last `earliest_capture_delay`: one game at a time."""


def infimum_tau(params: GameParams, defender_xy: Point, intruder_xy: Point) -> float | None:
    """tau of the tangent-and-arc infimum problem (a lower bound on the safe tau), or None."""
    fr = _frame(defender_xy, intruder_xy)
    if math.hypot(*fr.q0) <= params.sensing_radius:
        e = _contact_engagement(params, fr, "earliest")
        return None if e is None else 0.0
    sol = _solve(params, fr, KINDS_INF, DEFAULT_PLANNER)
    if sol is None:
        return None
    return _tau_of(params, DEFAULT_PLANNER, fr.r_a, sol[0])


def eq8_engagement(params: GameParams, defender_xy: Point, intruder_xy: Point) -> Engagement | None:
    """The paper's Eq. (8) as written: earliest surface point within straight-line reach.

    The plan is one straight ground leg; ``sensing_safe`` says whether it really
    stays outside the sensing disc until tau (an ablation: the engine lets the
    physics decide what happens when it does not).
    """
    return _planned(params, defender_xy, intruder_xy, DEFAULT_PLANNER, solver.EQ8_ONLY, "eq8")


def is_capturable_safe(
    params: GameParams, defender_xy: Point, intruder_xy: Point, *, config: PlannerConfig = DEFAULT_PLANNER
) -> bool:
    """Omega_cap with sensing safety: does a safe surface engagement exist?"""
    fr = _frame(defender_xy, intruder_xy)
    if math.hypot(*fr.q0) <= params.sensing_radius:
        return _contact_engagement(params, fr, "earliest") is not None
    return _solve(params, fr, KINDS_SAFE, config) is not None


def first_intruder_engagement(
    params: GameParams, defender_xy: Point, intruder_xy: Point, samples: int = 2049
) -> Engagement | None:
    """The paper's first-intruder rule: go to the closest engagement point, then wait.

    Minimises |p(tau) - x_D| over surface points the defender can reach by tau
    (straight, at speed 1), flies there and holds still until the intruder senses
    it. From the target centre the closest point is the frontal one, phi = pi, at
    radius r_T - rho_A/(1+nu) (|p|^2 = const + 2 alpha rho_A r' cos(phi) is smallest
    where r' is), giving tau = rho_T/nu - rho_A/(1+nu), capture on the capture
    circle at rho_T/nu + 2 gamma rho_A. ``sensing_safe`` reports whether the
    go-then-wait plan is sensed early.
    """
    fr = _frame(defender_xy, intruder_xy)
    if math.hypot(*fr.q0) <= params.sensing_radius:
        return _contact_engagement(params, fr, "first-intruder")
    if fr.r_a < params.surface_radial_range[0]:
        return None
    phi_lo = float(solver.lowest_offset(_game(params, DEFAULT_PLANNER), fr.r_a))
    best: tuple[float, float, int] | None = None  # (dist, phi, branch)
    for branch in (1, -1):
        q0 = fr.q0 if branch > 0 else (fr.q0[0], -fr.q0[1])
        found = _closest_reachable(params, fr.r_a, phi_lo, q0, samples)
        if found is not None and (best is None or found[0] < best[0] - 1e-15):
            best = (found[0], found[1], branch)
    if best is None:
        return None
    dmin, phi_b, branch = best
    tau = float(geo.surface_tau(params, fr.r_a, np.array([phi_b]))[0])
    signed = phi_b * branch
    _, xa, xd = geo.surface_point(params, fr.x_a, signed)
    legs = (
        Leg(0.0, dmin, fr.x_d[0], fr.x_d[1], xd[0], xd[1]),
        Leg(dmin, tau, xd[0], xd[1], xd[0], xd[1]),
    )
    out = geo.classify_contact(params, xa, xd)
    safe = _plan_is_safe(params, fr, legs, tau)
    return Engagement(
        tau, xd, xa, out.point, out.duration, legs, signed, "wait", "first-intruder", safe, math.nan, out.outcome
    )


def _closest_reachable(
    params: GameParams, r_a: float, phi_lo: float, q0: Point, samples: int
) -> tuple[float, float] | None:
    """(distance, phi) of the surface point of the upper branch (defender at q0) closest to the defender
    among those it reaches by their tau at speed 1 (dense sample, refined by a bounded scalar search)."""
    a, nu = params.sensing_radius, params.speed_ratio

    def tau(x: np.ndarray) -> np.ndarray:
        return geo.surface_tau(params, r_a, x)

    def dist(x: np.ndarray) -> np.ndarray:
        # ground-frame distance = |q1 + intruder displacement (-nu tau, 0) - q0|
        return np.hypot(a * np.cos(x) - nu * tau(x) - q0[0], a * np.sin(x) - q0[1])

    phi = np.linspace(phi_lo, math.pi, samples)
    d = dist(phi)
    feas = d <= tau(phi)
    if not feas.any():
        return None
    dd = np.where(feas, d, np.inf)
    i = int(np.argmin(dd))
    cand = [(float(dd[i]), float(phi[i]))]
    found = geo.refine_maximum(lambda x: -float(dist(np.array([x]))[0]), phi, i, xatol=1e-12)
    if found is not None and dist(np.array([found[0]]))[0] <= tau(np.array([found[0]]))[0]:
        cand.append((-found[1], found[0]))
    return min(cand)


def min_total_time_engagement(
    params: GameParams, defender_xy: Point, intruder_xy: Point, *, config: PlannerConfig = DEFAULT_PLANNER
) -> Engagement | None:
    """The remark's variant: minimise tau + capture duration over safe surface points.

    On the surface tau and the capture duration depend on |phi| only, and tau is
    strictly increasing in |phi|. Whenever their sum is non-decreasing in |phi|
    (`total_time_is_monotone`, true on every admissible parameter set we tested),
    the earliest feasible point also minimises the sum, so this returns the earliest
    engagement, relabelled. Otherwise it raises.
    """
    if not total_time_is_monotone(params):
        raise NotImplementedError("tau + capture duration is not monotone in |phi| for these parameters")
    e = earliest_engagement(params, defender_xy, intruder_xy, config=config)
    return None if e is None else replace(e, rule="min-total")


@lru_cache(maxsize=256)
def total_time_is_monotone(params: GameParams, samples: int = 20001) -> bool:
    """Is tau(phi) + t_cap(phi) non-decreasing in |phi| on [0, pi]? (both depend on |phi| only)

    Checked on a dense sample: the increments of tau = (r_A - r'(phi))/nu (r_A drops out)
    plus the capture duration of the surface engagement, sample to sample.
    """
    phi = np.linspace(0.0, math.pi, samples)
    a, be, nu = params.sensing_radius, params.beta, params.speed_ratio
    rp = geo.surface_radius(params, phi)
    theta_c = np.arctan2(-be * a * np.sin(phi), rp - be * a * np.cos(phi))
    tcap = params.alpha * a * np.sqrt(1 + nu * nu - 2 * nu * np.cos(phi - theta_c))
    total = -rp / nu + tcap
    return bool(np.all(np.diff(total) >= -1e-13))
