"""Lower bound on the Earliest Breach capture fraction (paper section V, Lemmas 1 and 2).

Pure functions: no SimPy, no random numbers, no I/O. Every ``theta_max`` comes from
`tdsim.model.geometry.max_angular_separation` (the paper's Eq. 6 generalised to an intruder at
any radius; straight-line reach as in Eq. 8). Where that returns ``None`` (no angular
separation allows a surface engagement, e.g. an orbit the capture circle cannot reach)
the arc probability is 0. One exception, exact in theory: a spawn seen from a defender
radius ``r <= rho_T/nu - r_T`` has ``theta_max = pi`` (see 5.); there the closed form is
used, because the sampled maximiser misses it by rounding.

The model of the proof
----------------------
After each capture the defender (on the capture circle, radius ``r_c = r_T + 2 gamma
rho_A``) waits for the next spawn. At that instant the intruders sit on the orbits
``o_i``, radius ``r_T + rho_T - (i-1) T nu``, ``i = 1..k``, ``k = ceil(rho_T/(T nu))``
(``o_1`` is the TSR boundary). Check 0: with probability ``p_Omega = 1 - prod(1 - q_i)``
one of them is capturable and the engagement starts within ``tau*_eng``. Otherwise the
defender runs towards the centre; at check ``j = 1, 2, ...`` (the ``j``-th later spawn)
it is at radius ``r_j = max(r_c - j T, r_stop)`` and the new intruder is capturable with
probability ``p_j``; the engagement then starts within ``tau*_eng + j T`` of the first
check. Lemma 2's ``tau_avg`` is the mean of that delay, Lemma 1 turns it into
``c_inf = T (1 - nu) / (rho_A + (1 - nu) tau_avg) = T / (rho_A/(1-nu) + tau_avg)``
(one capture per cycle of mean length at most ``tau_avg + rho_A/(1-nu)``).

Decisions the paper leaves open (each taken from the proof)
------------------------------------------------------------
1. Arc probability (``reading``). ``theta_max`` is a half-angle: an intruder is
   capturable iff ``|theta_A - theta_D| <= theta_max`` (the definition of Omega_cap),
   so the capturable arc of an orbit spans ``2 theta_max`` and a uniform intruder lies on
   it with probability ``theta_max / pi``. The paper writes ``varphi_i / (2 pi)`` with
   ``varphi_i = theta_max``, which counts one half of the arc only.
   ``reading="full"`` (default) uses ``min(theta_max / pi, 1)``;
   ``reading="literal"`` uses ``varphi_i / (2 pi)`` as printed (so it never exceeds 1/2,
   even where every spawn is capturable). The same rule is used for ``q_i`` and ``p_j``.
2. ``q_i`` is never defined in the paper; it is the arc probability of orbit ``o_i``
   (``varphi_i`` is defined for exactly that purpose, and ``p_Omega`` needs it).
3. ``tau*_eng`` (``tau_star``). The proof needs an *upper bound* on the delay before the
   engagement of whichever capturable intruder the defender picks.

   * ``"max_delay"`` (default): ``tau* = (r_T + rho_T - r_low) / nu`` with
     ``r_low = r_T + (gamma - beta) rho_A`` the lower end of the engagement surface's
     radial range, i.e. ``tau* = rho_T/nu - rho_A/(1+nu)``. Every surface engagement
     happens with the intruder at a radius ``>= r_low``, so no intruder that is in the
     TSR (on any orbit, seen from any defender position, by the paper's Eq. 8 or by the
     sensing-safe planner) can need longer: this is a valid bound, and the one used for
     every term. It coincides with the paper's ``T_1`` (the first engagement, which is
     exactly this worst case: frontal engagement of an intruder diametrically opposite
     a defender at the centre). For an intruder at radius ``r_A`` the same argument
     gives ``tau^o <= (r_A - r_T)/nu - rho_A/(1+nu)``; the remark after the definition
     of Omega_cap (section III-A), ``tau^o < rho_A/(1+nu) + (r_A - r_T)/nu``, is looser
     by ``2 rho_A/(1+nu)``.
   * ``"argmax"``: the remark's "tight upper bound" ``tau*_eng(r)``, the delay at the
     maximiser of ``theta_max`` over the surface (Eq. 6), evaluated where each term
     needs it: ``tau*(r_c, o_i)`` for the orbits (the largest over the orbits with
     ``q_i > 0`` for the ``p_Omega`` term) and ``tau*(r_j, r_T + rho_T)`` for check ``j``.
     Where ``theta_max`` saturates at ``pi`` the maximiser is not unique; there the
     smallest-delay surface point that reaches the diametrically opposite spawn is used.
     This is only a bound if the remark's monotonicity claim (the worst separation is
     the worst delay) holds; it is not used by default. A single ``tau*(r_c)`` for all
     terms, which the paper's notation suggests, would *not* be an upper bound: from
     ``r_1`` the delay reaches beyond it (paper parameters: 6.02 > 5.85 for T=2).
4. The full-information phase is bounded by ``rho_A/(1 - nu)``, the frontal engagement
   (``theta_e - theta_C = pi``), the maximum of the capture-duration formula
   (`tdsim.model.geometry.capture_duration_remark`, the section-IV remark with its sign
   corrected) over all angles; also the longest chase along the surface (tests).
5. ``k = ceil(rho_T/(T nu))`` and ``ell = ceil((2 r_T + 2 gamma rho_A - rho_T/nu)/T)``
   as printed (``ell`` is the number of periods the defender needs from the capture
   circle to the guaranteed radius ``rho_T/nu - r_T``; it is raised to 1 if the formula
   gives less). The defender's radius at check ``j`` is
   ``r_j = max(r_c - j T, min(r_stop, r_c))``, ``r_stop = max(rho_T/nu - r_T, 0)`` (the
   engine's default idle stop); the paper's ``r_T + 2 gamma rho_A - i T`` goes negative
   for large ``T``. The paper's sum over ``j <= ell`` omits the mass
   ``(1 - p_Omega) prod_{i<=ell} (1 - p_i)`` left when all ``ell`` checks fail
   (``remainder`` in `lemma2_terms`). ``tail`` decides it:

   * ``"geometric"`` (default): the defender stays at ``r_ell = r_stop`` and keeps checking
     every period with probability ``p_ell``; the mass ``P(J >= ell)`` then has mean
     delay ``tau*_ell + T (ell + (1 - p_ell)/p_ell)``. This completes the proof's
     process exactly.
   * ``"at_ell"``: all of ``P(J >= ell)`` is put on ``j = ell`` (``p_ell := 1``), the
     proof sketch's claim that from the guaranteed radius every spawn is capturable.
   * ``"omit"``: the paper as printed (a defective distribution; not a bound).

   From ``r <= rho_T/nu - r_T`` the frontal engagement point of a spawn (radius
   ``r_T - rho_A/(1+nu)`` on its ray, delay ``rho_T/nu - rho_A/(1+nu)``) is within
   straight reach from every angle (farthest from the opposite side, through the centre,
   where it is an exact tie at ``r_stop``), so ``theta_max(r_stop, r_T + rho_T) = pi``
   for every admissible parameter set. `tdsim.model.geometry.max_angular_separation` returns
   ``pi - 3e-8`` there for the paper's parameters (``arccos`` near -1) and ``None`` at
   the centre when ``nu r_T = rho_T``; the closed form ``pi`` is used instead. Hence
   with ``reading="full"`` ``p_ell = 1``, the remainder is 0 and the three tails agree.
   With ``reading="literal"``, ``p_ell = 1/2`` and they differ.
6. ``T_1`` in the proof, ``rho_T/nu - rho_A/(1+nu)``, is the first *engagement* time; the
   first capture (section IV) happens at ``rho_T/nu + 2 gamma rho_A`` (= ``T_1 +
   rho_A/(1-nu)``). ``c_inf`` does not depend on ``T_1``; both are reported only.

Caveats of the lemma itself (not corrected here): the proof drops the post-capture wait
(up to ``T``) that its own orbit argument introduces, treats the orbits as independently
and uniformly occupied (the intruder just captured is missing, and earlier failed checks
condition the rest), and uses straight-line reach (Eq. 8) for ``theta_max`` while the
engine's planner is sensing-safe. Omega_cap also counts intruders the defender already
touches (within rho_A): for the paper's parameters and T = 2, orbit o_2 (r = 7.5) passes
within rho_A of the capture circle and the solvers capture 0.150 of its spawn angles
against q_2 = 0.160. The clipped result is the lemma's number, not a certified bound on
the simulator.

The result of `capture_fraction_lower_bound` is clipped to ``[0, 1]`` (``c_inf`` itself
exceeds 1 for large ``T``; a capture fraction cannot).
"""

from __future__ import annotations

import math
from typing import Literal, TypedDict

import numpy as np
import pandas as pd

from tdsim.model import geometry as geo
from tdsim.model.params import GameParams
from tdsim.model.sequential import (  # noqa: F401  (the sequential game's closed forms, also reachable as tdsim.model.bounds)
    capture_probability,
    expected_percentage,
    expected_percentage_infinite,
    sequential_assumption,
)

Reading = Literal["full", "literal"]
TauStar = Literal["max_delay", "argmax"]
Tail = Literal["geometric", "at_ell", "omit"]

READINGS: tuple[str, ...] = ("full", "literal")
TAU_STARS: tuple[str, ...] = ("max_delay", "argmax")
TAILS: tuple[str, ...] = ("geometric", "at_ell", "omit")

_CEIL_RTOL = 1e-9
"""Relative slack of `_ceil`: a quotient within this of an integer counts as that integer."""

_ARGMAX_SAMPLES = 4097

TABLE_COLUMNS = ("period", "k", "ell", "p_omega", "tau_star", "tau_avg", "bound")


class Lemma2Terms(TypedDict):
    """Every intermediate of Lemma 2 (see the module docstring for the decisions)."""

    period: float
    reading: str
    tau_star_option: str
    tail: str
    k: int
    """Number of orbits, ceil(rho_T / (T nu))."""
    ell_paper: int
    """ceil((2 r_T + 2 gamma rho_A - rho_T/nu) / T) as printed (may be <= 0)."""
    ell: int
    """max(ell_paper, 1): checks after check 0 before the stop radius."""
    capture_radius: float
    spawn_radius: float
    stop_radius: float
    orbit_radii: tuple[float, ...]
    """r_T + rho_T - (i-1) T nu, i = 1..k."""
    varphi: tuple[float, ...]
    """theta_max(r_c, orbit radius) per orbit (0.0 where geometry gives None)."""
    q: tuple[float, ...]
    """Arc probability of each orbit under ``reading``."""
    p_omega: float
    """1 - prod(1 - q_i)."""
    defender_radii: tuple[float, ...]
    """r_j, j = 1..ell."""
    theta_max_defender: tuple[float, ...]
    """theta_max(r_j, r_T + rho_T), j = 1..ell (0.0 for None)."""
    p: tuple[float, ...]
    """p_j, j = 1..ell: arc probability of the new spawn at check j."""
    tau_star: float
    """The headline tau*_eng: max_delay, or the argmax delay at (r_c, r_T + rho_T)."""
    tau_star_omega: float
    """Delay bound used for the check-0 (p_Omega) term."""
    tau_star_j: tuple[float, ...]
    """Delay bound (before adding j T) used for check j = 1..ell."""
    weights: tuple[float, ...]
    """Probability of each term: check 0, then j = 1..ell (the last one per ``tail``)."""
    remainder: float
    """Mass the paper's sum omits: (1 - p_Omega) prod_{i<=ell} (1 - p_i)."""
    tau_avg: float
    capture_duration_max: float
    """rho_A / (1 - nu)."""
    first_engagement_time: float
    """The proof's T_1 = rho_T/nu - rho_A/(1+nu)."""
    first_capture_time: float
    """Section IV: rho_T/nu + 2 gamma rho_A."""


# --------------------------------------------------------------------------------------
# closed-form pieces
# --------------------------------------------------------------------------------------


def _ceil(x: float) -> int:
    """ceil(x), treating x within a relative 1e-9 above an integer as that integer."""
    return math.ceil(x - _CEIL_RTOL * max(1.0, abs(x)))


def _check(period: float, reading: str, tau_star: str, tail: str) -> None:
    if not (isinstance(period, (int, float)) and math.isfinite(period) and period > 0):
        raise ValueError(f"period={period!r}: must be a finite number > 0")
    if reading not in READINGS:
        raise ValueError(f"reading={reading!r}: must be one of {READINGS}")
    if tau_star not in TAU_STARS:
        raise ValueError(f"tau_star={tau_star!r}: must be one of {TAU_STARS}")
    if tail not in TAILS:
        raise ValueError(f"tail={tail!r}: must be one of {TAILS}")


def capture_duration_max(params: GameParams) -> float:
    """rho_A / (1 - nu): the longest full-information phase (frontal engagement)."""
    return params.sensing_radius / (1.0 - params.speed_ratio)


def first_engagement_time(params: GameParams) -> float:
    """rho_T/nu - rho_A/(1+nu): the proof's T_1, when the first intruder is engaged."""
    return params.breach_time - params.sensing_radius / (1.0 + params.speed_ratio)


def first_capture_time(params: GameParams) -> float:
    """rho_T/nu + 2 gamma rho_A (section IV): when the first intruder is captured."""
    return params.breach_time + 2.0 * params.gamma * params.sensing_radius


def max_engagement_delay(params: GameParams, r_intruder: float | None = None) -> float:
    """(r_A - r_low)/nu, r_low = r_T + (gamma - beta) rho_A: no surface engagement is later.

    With r_intruder = None, r_A = r_T + rho_T: rho_T/nu - rho_A/(1+nu).
    """
    r_a = params.spawn_radius if r_intruder is None else r_intruder
    lo, _ = params.surface_radial_range
    return max(0.0, (r_a - lo) / params.speed_ratio)


def orbit_radii(params: GameParams, period: float) -> tuple[float, ...]:
    """The k orbits r_T + rho_T - (i-1) T nu, k = ceil(rho_T / (T nu))."""
    k = _ceil(params.tsr_width / (period * params.speed_ratio))
    return tuple(params.spawn_radius - i * period * params.speed_ratio for i in range(k))


def _theta_max(params: GameParams, r_defender: float, r_intruder: float) -> float | None:
    """geometry.max_angular_separation, with the closed form pi for a spawn seen from r <= r_g.

    r_g = rho_T/nu - r_T. From there the frontal engagement point of a spawn (radius
    r_T - rho_A/(1+nu), delay rho_T/nu - rho_A/(1+nu)) is within reach from every angle,
    so theta_max = pi exactly; the sampled maximiser misses it by rounding (pi - 3e-8 at
    the paper's parameters; None at the centre when nu r_T = rho_T, an exact tie).
    """
    r_g = params.guaranteed_radius
    if r_intruder == params.spawn_radius and r_g >= 0.0 and r_defender <= r_g * (1 + 1e-12):
        return math.pi
    return geo.max_angular_separation(params, r_defender, r_intruder)


def arc_probability(theta_max: float | None, reading: str = "full") -> float:
    """Probability that a uniform intruder is within theta_max of the defender's angle.

    'full': min(theta_max / pi, 1) (theta_max is a half-angle); 'literal': theta_max/(2 pi)
    as the paper prints it. None (nothing capturable) -> 0.
    """
    if reading not in READINGS:
        raise ValueError(f"reading={reading!r}: must be one of {READINGS}")
    if theta_max is None:
        return 0.0
    if reading == "full":
        return min(max(theta_max, 0.0) / math.pi, 1.0)
    return min(max(theta_max, 0.0) / (2.0 * math.pi), 1.0)


def _arcs(thetas: list[float | None], reading: str) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """(theta_max with 0.0 for None, arc probability) of each of ``thetas``."""
    return tuple(0.0 if t is None else float(t) for t in thetas), tuple(arc_probability(t, reading) for t in thetas)


# --------------------------------------------------------------------------------------
# tau at the maximiser of theta_max (the section III-A remark's tau*_eng(r))
# --------------------------------------------------------------------------------------


def argmax_delay(params: GameParams, r_defender: float, r_intruder: float) -> float | None:
    """tau at the maximiser of theta_max(r_defender, r_intruder) over the surface (Eq. 6).

    Where theta_max saturates at pi, the smallest delay whose surface point reaches the
    diametrically opposite intruder. None where nothing is capturable.
    """
    phi = geo.reachable_offsets(params, r_intruder, _ARGMAX_SAMPLES)
    if phi is None:
        return None
    ang = geo.reach_angle(params, r_defender, r_intruder, phi)

    def tau_of(x: float) -> float:
        return max(0.0, float(geo.surface_tau(params, r_intruder, x)))

    def ang_of(x: float) -> float:
        return float(geo.reach_angle(params, r_defender, r_intruder, np.array([x]))[0])

    if not np.isfinite(ang).any():
        return None
    sat = np.nonzero(ang >= math.pi)[0]
    if sat.size:
        i = int(sat[0])
        if i == 0:
            return tau_of(float(phi[0]))
        a_, b_ = float(phi[i - 1]), float(phi[i])
        for _ in range(80):  # bisection on the predicate ang >= pi
            m = 0.5 * (a_ + b_)
            if ang_of(m) >= math.pi:
                b_ = m
            else:
                a_ = m
        return tau_of(b_)
    i = int(np.argmax(ang))
    found = geo.refine_maximum(ang_of, phi, i)
    return tau_of(found[0] if found is not None and found[1] > float(ang[i]) else float(phi[i]))


# --------------------------------------------------------------------------------------
# Lemma 2 and Lemma 1
# --------------------------------------------------------------------------------------


def lemma2_terms(
    params: GameParams,
    period: float,
    *,
    reading: Reading = "full",
    tau_star: TauStar = "max_delay",
    tail: Tail = "geometric",
) -> Lemma2Terms:
    """Every intermediate of Lemma 2 and tau_avg, for arrival period ``period``.

    tau_avg = p_Omega tau*_Omega + sum_j P(J = j) (tau*_j + j T) (+ the tail, see ``tail``).
    """
    _check(period, reading, tau_star, tail)
    T = float(period)
    r_c, r_s = params.capture_radius, params.spawn_radius
    r_stop = max(params.guaranteed_radius, 0.0)
    t_max = max_engagement_delay(params)

    # check 0: the orbits
    radii = orbit_radii(params, T)
    varphi, q = _arcs([_theta_max(params, r_c, r) for r in radii], reading)
    p_omega = 1.0 - math.prod(1.0 - qi for qi in q)

    # checks 1..ell: the new spawn, defender running inwards
    run = params.capture_radius - params.guaranteed_radius  # 2 r_T + 2 gamma rho_A - rho_T/nu
    ell_paper = _ceil(run / T)
    ell = max(ell_paper, 1)
    r_floor = min(r_stop, r_c)
    d_radii = tuple(max(r_c - j * T, r_floor) for j in range(1, ell + 1))
    theta_d, p = _arcs([_theta_max(params, r, r_s) for r in d_radii], reading)

    # delay bounds
    if tau_star == "max_delay":
        tau_head = t_max
        tau_omega = t_max
        tau_j = tuple(t_max for _ in d_radii)
    else:
        head = argmax_delay(params, r_c, r_s)
        tau_head = t_max if head is None else head
        orb = [argmax_delay(params, r_c, r) for r, qi in zip(radii, q, strict=True) if qi > 0.0]
        orb_f = [t for t in orb if t is not None]
        tau_omega = max(orb_f) if orb_f else tau_head
        tau_j = tuple(t_max if (t := argmax_delay(params, r, r_s)) is None else t for r in d_radii)

    # the distribution of the number J of failed periodic checks
    weights = [p_omega]
    total = p_omega * tau_omega
    surv = 1.0 - p_omega  # P(J >= j)
    for j in range(1, ell):
        w = surv * p[j - 1]
        weights.append(w)
        total += w * (tau_j[j - 1] + j * T)
        surv *= 1.0 - p[j - 1]
    p_l, tau_l = p[ell - 1], tau_j[ell - 1]
    remainder = surv * (1.0 - p_l)
    w_l = surv * p_l if tail == "omit" else surv
    if tail != "geometric":
        total += w_l * (tau_l + ell * T)
    elif surv > 0.0:  # the defender keeps checking from r_ell: J - ell is geometric with p_ell
        total += surv * (tau_l + T * (math.inf if p_l <= 0.0 else ell + (1.0 - p_l) / p_l))
    weights.append(w_l)

    return Lemma2Terms(
        period=T,
        reading=reading,
        tau_star_option=tau_star,
        tail=tail,
        k=len(radii),
        ell_paper=ell_paper,
        ell=ell,
        capture_radius=r_c,
        spawn_radius=r_s,
        stop_radius=r_stop,
        orbit_radii=radii,
        varphi=varphi,
        q=q,
        p_omega=p_omega,
        defender_radii=d_radii,
        theta_max_defender=theta_d,
        p=p,
        tau_star=tau_head,
        tau_star_omega=tau_omega,
        tau_star_j=tau_j,
        weights=tuple(weights),
        remainder=remainder,
        tau_avg=total,
        capture_duration_max=capture_duration_max(params),
        first_engagement_time=first_engagement_time(params),
        first_capture_time=first_capture_time(params),
    )


def lemma1_c_inf(params: GameParams, period: float, tau_avg: float) -> float:
    """Lemma 1: c_inf = T (1 - nu) / (rho_A + (1 - nu) tau_avg), unclipped (0 if tau_avg = inf)."""
    if not math.isfinite(tau_avg):
        return 0.0
    nu = params.speed_ratio
    return period * (1.0 - nu) / (params.sensing_radius + (1.0 - nu) * tau_avg)


def capture_fraction_lower_bound(
    params: GameParams,
    period: float,
    *,
    reading: Reading = "full",
    tau_star: TauStar = "max_delay",
    tail: Tail = "geometric",
) -> float:
    """The Lemma 1/2 lower bound on the Earliest Breach capture fraction, clipped to [0, 1].

    Lemma 1's c_inf exceeds 1 for long periods; a capture fraction cannot, so the result
    is min(max(c_inf, 0), 1). See the module docstring for the decisions behind it.
    """
    terms = lemma2_terms(params, period, reading=reading, tau_star=tau_star, tail=tail)
    c = lemma1_c_inf(params, period, terms["tau_avg"])
    return min(max(c, 0.0), 1.0)


def bound_table(
    params: GameParams,
    periods: list[float] | tuple[float, ...] | np.ndarray,
    *,
    reading: Reading = "full",
    tau_star: TauStar = "max_delay",
    tail: Tail = "geometric",
) -> pd.DataFrame:
    """One row per period: period, k, ell, p_omega, tau_star, tau_avg, bound (clipped)."""
    rows = []
    for t in periods:
        terms = lemma2_terms(params, float(t), reading=reading, tau_star=tau_star, tail=tail)
        c = lemma1_c_inf(params, float(t), terms["tau_avg"])
        values = {**terms, "period": float(t), "bound": min(max(c, 0.0), 1.0)}
        rows.append({name: values[name] for name in TABLE_COLUMNS})
    return pd.DataFrame(rows, columns=list(TABLE_COLUMNS))
