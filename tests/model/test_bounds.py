"""Tests of tdsim.model.bounds (Lemmas 1 and 2 of the paper's section V).

References are written out again from the paper (the printed Lemma-2 sum, closed forms of
k, ell, the orbit radii and tau*), or obtained by brute force (a dense grid of spawn angles
through geometry.is_capturable, a sweep of engagement delays through the solvers).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from tdsim.model import bounds as b
from tdsim.model import engagement as eng
from tdsim.model import geometry as geo
from tdsim.model.params import PAPER_PARAMS, GameParams
from tests.support.strategies import admissible_params

P = PAPER_PARAMS
PERIODS = [float(t) for t in range(1, 16)]
OPTIONS = [(r, t) for r in ("full", "literal") for t in ("max_delay", "argmax")]


def paper_tau_avg(p_omega: float, p: tuple[float, ...], tau_star: float, period: float) -> float:
    """Lemma 2 as printed.

    p_Omega tau* + (1 - p_Omega) sum_j prod_{i<j} (1 - p_i) p_j (tau* + j T).
    """
    s = 0.0
    for j in range(1, len(p) + 1):
        s += math.prod(1.0 - p[i - 1] for i in range(1, j)) * p[j - 1] * (tau_star + j * period)
    return p_omega * tau_star + (1.0 - p_omega) * s


# --------------------------------------------------------------------------------------
# exact intermediates on the paper's parameters
# --------------------------------------------------------------------------------------


def test_paper_parameters_period_2_intermediates() -> None:
    t = b.lemma2_terms(P, 2.0)
    # alpha = 16/7, gamma = 12/7, beta = 9/7; r_c = 4 + 24/7 = 52/7; rho_T/nu = 20/3
    assert t["k"] == 4  # ceil(5 / 1.5)
    assert t["ell_paper"] == t["ell"] == 3  # ceil((8 + 24/7 - 20/3) / 2) = ceil(2.38)
    assert t["orbit_radii"] == pytest.approx((9.0, 7.5, 6.0, 4.5), abs=1e-14)
    assert t["capture_radius"] == pytest.approx(52 / 7, abs=1e-14)
    assert t["stop_radius"] == pytest.approx(8 / 3, abs=1e-14)
    assert t["defender_radii"] == pytest.approx((52 / 7 - 2, 52 / 7 - 4, 8 / 3), abs=1e-14)
    assert t["tau_star"] == pytest.approx(128 / 21, abs=1e-14)  # 20/3 - 4/7
    assert t["first_engagement_time"] == pytest.approx(128 / 21, abs=1e-14)
    assert t["first_capture_time"] == pytest.approx(212 / 21, abs=1e-14)  # 20/3 + 24/7
    assert t["capture_duration_max"] == pytest.approx(4.0, abs=1e-14)
    # arcs: from geometry, with None -> 0
    for r, phi in zip(t["orbit_radii"], t["varphi"], strict=True):
        tm = geo.max_angular_separation(P, 52 / 7, r)
        assert phi == (0.0 if tm is None else tm)
    assert t["varphi"] == pytest.approx((1.0442081, 0.5022735, 0.0, 0.0), abs=1e-6)
    assert t["q"] == pytest.approx(tuple(v / math.pi for v in t["varphi"]), rel=1e-15)
    assert t["p_omega"] == pytest.approx(1 - (1 - t["q"][0]) * (1 - t["q"][1]), rel=1e-14)
    assert t["p_omega"] == pytest.approx(0.4391197, abs=1e-6)
    assert t["theta_max_defender"] == pytest.approx((1.5110333, 2.2096135, math.pi), abs=1e-6)
    for r, th in zip(t["defender_radii"][:2], t["theta_max_defender"][:2], strict=True):
        assert th == geo.max_angular_separation(P, r, P.spawn_radius)
    assert t["theta_max_defender"][2] == math.pi  # the closed form at the stop radius
    assert t["p"] == pytest.approx(tuple(v / math.pi for v in t["theta_max_defender"]), rel=1e-15)
    # the full reading completes the distribution: p_ell = 1, the omitted mass vanishes
    assert t["p"][-1] == 1.0
    assert t["remainder"] == 0.0
    assert sum(t["weights"]) == pytest.approx(1.0, abs=1e-14)
    ref = paper_tau_avg(t["p_omega"], t["p"], t["tau_star"], 2.0)
    assert t["tau_avg"] == pytest.approx(ref, abs=1e-7)
    assert t["tau_avg"] == pytest.approx(7.9719389, abs=1e-6)
    c = b.lemma1_c_inf(P, 2.0, t["tau_avg"])
    assert c == pytest.approx(2.0 * 0.25 / (1.0 + 0.25 * ref), abs=1e-8)
    assert b.capture_fraction_lower_bound(P, 2.0) == pytest.approx(c, abs=1e-15)


def test_literal_reading_halves_every_arc() -> None:
    full = b.lemma2_terms(P, 2.0)
    lit = b.lemma2_terms(P, 2.0, reading="literal")
    assert lit["q"] == pytest.approx(tuple(q / 2 for q in full["q"]), rel=1e-15)
    assert lit["p"] == pytest.approx(tuple(p / 2 for p in full["p"]), rel=1e-15)
    assert lit["p"][-1] == 0.5  # never 1, even where every spawn is capturable
    # the printed sum omits (1 - p_Omega) prod (1 - p_i) of the mass
    omitted = (1 - lit["p_omega"]) * math.prod(1 - p for p in lit["p"])
    assert lit["remainder"] == pytest.approx(omitted, rel=1e-14)
    omit = b.lemma2_terms(P, 2.0, reading="literal", tail="omit")
    ref = paper_tau_avg(lit["p_omega"], lit["p"], lit["tau_star"], 2.0)
    assert omit["tau_avg"] == pytest.approx(ref, rel=1e-14)
    at_ell = b.lemma2_terms(P, 2.0, reading="literal", tail="at_ell")
    at_ref = ref + omitted * (lit["tau_star"] + 3 * 2.0)
    assert at_ell["tau_avg"] == pytest.approx(at_ref, rel=1e-14)
    # geometric tail: at the stop radius each further check succeeds with p_ell = 1/2
    p_l = lit["p"][-1]
    geo_ref = at_ell["tau_avg"] + (omitted / (1 - p_l)) * 2.0 * (1 - p_l) / p_l
    assert lit["tau_avg"] == pytest.approx(geo_ref, rel=1e-12)
    assert omit["tau_avg"] < at_ell["tau_avg"] < lit["tau_avg"]


def test_tails_agree_in_the_full_reading() -> None:
    for t in PERIODS:
        vals = [b.lemma2_terms(P, t, tail=tail)["tau_avg"] for tail in b.TAILS]
        assert max(vals) - min(vals) < 1e-12


def test_guaranteed_radius_captures_every_spawn() -> None:
    """theta_max(rho_T/nu - r_T, r_T + rho_T) = pi: exact in theory, to ~3e-8 in floating point."""
    tm = geo.max_angular_separation(P, P.guaranteed_radius, P.spawn_radius)
    assert tm is not None and tm == pytest.approx(math.pi, abs=1e-7)
    assert geo.max_angular_separation(P, P.guaranteed_radius - 1e-3, P.spawn_radius) == math.pi
    # and just outside it the diametrically opposite spawn is lost
    out = geo.max_angular_separation(P, P.guaranteed_radius + 1e-3, P.spawn_radius)
    assert out is not None and out < math.pi - 1e-3


def test_defender_radius_is_clamped_at_the_stop_radius() -> None:
    t = b.lemma2_terms(P, 8.0)  # the paper's r_c - T = -0.57 would be inside the target
    assert t["ell"] == 1 and t["defender_radii"] == (pytest.approx(8 / 3),)
    assert t["k"] == 1 and t["orbit_radii"] == (9.0,)


# --------------------------------------------------------------------------------------
# properties of the bound
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize("tau_star", ["max_delay", "argmax"])
def test_literal_never_exceeds_full(tau_star: str) -> None:
    for t in PERIODS:
        full = b.capture_fraction_lower_bound(P, t, tau_star=tau_star)  # type: ignore[arg-type]
        lit = b.capture_fraction_lower_bound(P, t, reading="literal", tau_star=tau_star)  # type: ignore[arg-type]
        assert lit <= full


@pytest.mark.parametrize(("reading", "tau_star"), OPTIONS)
def test_bound_in_unit_interval_and_non_decreasing_in_period(reading: str, tau_star: str) -> None:
    tab = b.bound_table(P, PERIODS, reading=reading, tau_star=tau_star)  # type: ignore[arg-type]
    assert list(tab.columns) == ["period", "k", "ell", "p_omega", "tau_star", "tau_avg", "bound"]
    assert tab["period"].tolist() == PERIODS
    assert ((tab["bound"] >= 0) & (tab["bound"] <= 1)).all()
    assert (np.diff(tab["bound"].to_numpy()) >= 0).all()


def test_clipping() -> None:
    t = 100.0
    c = b.lemma1_c_inf(P, t, b.lemma2_terms(P, t)["tau_avg"])
    assert c > 1.0
    assert b.capture_fraction_lower_bound(P, t) == 1.0
    assert b.lemma1_c_inf(P, 2.0, math.inf) == 0.0
    assert 0.0 < b.capture_fraction_lower_bound(P, 0.05) < 0.01


def test_argmax_delays_never_exceed_max_delay() -> None:
    for t in PERIODS:
        m = b.lemma2_terms(P, t)
        a = b.lemma2_terms(P, t, tau_star="argmax")
        assert a["tau_star"] <= m["tau_star"]
        assert max(a["tau_star_j"]) <= m["tau_star"] + 1e-12
        assert a["tau_avg"] <= m["tau_avg"] + 1e-12


def test_rejects_bad_arguments() -> None:
    with pytest.raises(ValueError, match="reading"):
        b.lemma2_terms(P, 2.0, reading="half")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="tau_star"):
        b.lemma2_terms(P, 2.0, tau_star="mean")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="tail"):
        b.lemma2_terms(P, 2.0, tail="none")  # type: ignore[arg-type]
    for bad in (0.0, -1.0, math.inf, math.nan):
        with pytest.raises(ValueError, match="period"):
            b.capture_fraction_lower_bound(P, bad)


@settings(max_examples=25, deadline=None)
@given(admissible_params(), st.floats(min_value=0.5, max_value=20.0))
def test_properties_over_admissible_parameters(params: GameParams, period: float) -> None:
    assume(params.tsr_width / (period * params.speed_ratio) <= 40)  # keep k small
    full = b.lemma2_terms(params, period)
    lit = b.lemma2_terms(params, period, reading="literal")
    # from the stop radius every spawn is capturable: the full reading's distribution is complete
    assert full["p"][-1] == 1.0
    assert sum(full["weights"]) == pytest.approx(1.0, abs=1e-12)
    assert full["remainder"] == 0.0
    # the closed form pi at the stop radius agrees with geometry's sampled maximum
    tm = geo.max_angular_separation(params, full["stop_radius"], params.spawn_radius)
    # From radius r the reach angle is arccos of a quantity whose rounding error (eps * R) is divided
    # by r, and arccos near -1 turns an error d into sqrt(2 d): about sqrt(2 eps R / r) in the angle
    # (test_reach_angle_conditioning_near_the_centre). Below r = 1e-3 that exceeds 1e-6.
    assume(full["stop_radius"] >= 1e-3)
    assert tm is not None and tm == pytest.approx(math.pi, abs=1e-6)
    assert lit["tau_avg"] >= full["tau_avg"] - 1e-9
    cf = b.capture_fraction_lower_bound(params, period)
    cl = b.capture_fraction_lower_bound(params, period, reading="literal")
    assert 0.0 <= cl <= cf <= 1.0
    assert full["tau_star"] == pytest.approx(
        params.tsr_width / params.speed_ratio - params.sensing_radius / (1 + params.speed_ratio),
        rel=1e-12,
    )


def test_reach_angle_conditioning_near_the_centre() -> None:
    """At a guaranteed radius of 4e-6 (rho_T only 1e-6 above nu r_T; Hypothesis found it) theta_max
    misses pi by 1.9e-5, and the miss shrinks as the radius grows, within sqrt(2 eps R / r) times a
    small factor: the angle is ill-conditioned at tiny radii, not wrong."""
    eps = np.finfo(float).eps
    for slack in (2e-6, 2e-4, 2e-2):
        p = GameParams(4.0, 0.25, 2.0 + slack, 0.5)
        r = b.lemma2_terms(p, 1.0)["stop_radius"]
        tm = geo.max_angular_separation(p, r, p.spawn_radius)
        assert tm is not None
        assert math.pi - tm <= 4 * math.sqrt(2 * eps * p.spawn_radius / r)


# --------------------------------------------------------------------------------------
# the ingredients, checked by brute force
# --------------------------------------------------------------------------------------


def test_capture_duration_is_at_most_frontal() -> None:
    d = np.linspace(-math.pi, math.pi, 20001)
    durs = np.array([geo.capture_duration_remark(P, float(x), 0.0) for x in d])
    top = b.capture_duration_max(P)
    assert top == pytest.approx(P.sensing_radius / (1 - P.speed_ratio), rel=1e-15)
    assert durs.max() == pytest.approx(top, rel=1e-12)
    assert abs(d[int(np.argmax(durs))]) == pytest.approx(math.pi, abs=1e-12)
    assert durs.min() == pytest.approx(P.sensing_radius / (1 + P.speed_ratio), rel=1e-9)
    # along the engagement surface the chase is longest for the frontal engagement phi = pi
    phis = np.linspace(0.0, math.pi, 2001)
    surf = np.array([geo.surface_engagement_outcome(P, float(x))[1] for x in phis])
    assert (surf <= top * (1 + 1e-12)).all()
    assert surf[-1] == pytest.approx(top, rel=1e-12)
    # and the full Apollonius construction agrees there
    _, xa, xd = geo.surface_point(P, (P.spawn_radius, 0.0), math.pi)
    assert geo.capture_duration(P, xa, xd) == pytest.approx(top, rel=1e-12)


@pytest.mark.parametrize(
    ("r_defender", "r_intruder"),
    [
        (P.capture_radius, P.spawn_radius),
        (P.capture_radius, 7.5),
        (P.capture_radius - 2.0, P.spawn_radius),
    ],
)
def test_arc_probability_by_brute_force(r_defender: float, r_intruder: float) -> None:
    """Fraction of a dense grid of spawn angles that is capturable == theta_max / pi."""
    n = 1200
    th = -math.pi + (np.arange(n) + 0.5) * (2 * math.pi / n)
    xd = (r_defender, 0.0)
    pts = [(r_intruder * math.cos(x), r_intruder * math.sin(x)) for x in th]
    hits = sum(geo.is_capturable(P, xd, xa) for xa in pts)
    tm = geo.max_angular_separation(P, r_defender, r_intruder)
    assert abs(hits / n - b.arc_probability(tm, "full")) <= 2.0 / n
    assert b.arc_probability(tm, "literal") == pytest.approx(b.arc_probability(tm, "full") / 2)


def test_max_delay_bounds_every_engagement_and_argmax_is_the_worst_separation() -> None:
    """Sweep separations in [0, theta_max] for the defender radii of T = 2 and the orbits."""
    t = b.lemma2_terms(P, 2.0, tau_star="argmax")
    cases = [(t["capture_radius"], r) for r in t["orbit_radii"][:2]]
    cases += [(r, P.spawn_radius) for r in t["defender_radii"]]
    t_max = b.max_engagement_delay(P)
    for r_d, r_a in cases:
        tm = geo.max_angular_separation(P, r_d, r_a)
        assert tm is not None
        worst = 0.0
        for d in np.linspace(0.0, tm * (1 - 1e-9), 25):
            xa = (r_a * math.cos(d), r_a * math.sin(d))
            if math.hypot(xa[0] - r_d, xa[1]) <= P.sensing_radius:
                continue  # already in contact: Eq. (6) does not describe it (see below)
            for solver in (eng.earliest_engagement, eng.eq8_engagement):
                e = solver(P, (r_d, 0.0), xa)
                assert e is not None
                assert e.tau <= b.max_engagement_delay(P, r_a) + 1e-9 <= t_max + 1e-9
                worst = max(worst, e.tau)
        if tm < 0.99 * math.pi:  # theta_max is tight: a little beyond it nothing is reachable
            xa = (r_a * math.cos(tm * 1.01), r_a * math.sin(tm * 1.01))
            assert eng.eq8_engagement(P, (r_d, 0.0), xa) is None
        tau_arg = b.argmax_delay(P, r_d, r_a)
        assert tau_arg is not None
        # the remark's claim: the worst separation needs the longest delay
        assert worst <= tau_arg + 1e-6
        assert worst == pytest.approx(tau_arg, abs=1e-3)
    # a single tau*(r_c) would not bound the later checks
    assert t["tau_star_j"][0] > t["tau_star"] + 0.1
    # the remark's tau^o < rho_A/(1+nu) + (r_A - r_T)/nu is looser than
    # (r_A - r_T)/nu - rho_A/(1+nu) by 2 rho_A/(1+nu)
    for r_a in t["orbit_radii"]:
        tight = (r_a - P.target_radius) / P.speed_ratio - P.sensing_radius / (1 + P.speed_ratio)
        loose = P.sensing_radius / (1 + P.speed_ratio) + (r_a - P.target_radius) / P.speed_ratio
        assert b.max_engagement_delay(P, r_a) == pytest.approx(max(tight, 0.0), abs=1e-12)
        assert loose - tight == pytest.approx(2 * P.sensing_radius / (1 + P.speed_ratio))


def test_orbit_arcs_ignore_intruders_already_in_contact() -> None:
    """Omega_cap (|dtheta| <= theta_max) counts orbit-2 intruders the defender already touches.

    From the capture circle, orbit o_2 (r = 7.5 for T = 2) passes within rho_A of the
    defender; some of those contact configurations are not captures, so the solvers find
    fewer capturable spawns there than theta_max / pi. The bound keeps the paper's q_i.
    """
    r_d, r_a = P.capture_radius, 7.5
    lost = 0
    for d in np.linspace(0.0, 0.14, 15):
        xa = (r_a * math.cos(d), r_a * math.sin(d))
        assert geo.is_capturable(P, (r_d, 0.0), xa)
        if math.hypot(xa[0] - r_d, xa[1]) <= P.sensing_radius:
            lost += eng.eq8_engagement(P, (r_d, 0.0), xa) is None
    assert lost > 0


def test_argmax_maximises_theta_max() -> None:
    for r_d, r_a in [(P.capture_radius, P.spawn_radius), (5.0, 8.0), (P.capture_radius, 7.5)]:
        tau = b.argmax_delay(P, r_d, r_a)
        tm = geo.max_angular_separation(P, r_d, r_a)
        assert tau is not None and tm is not None
        phi = geo.surface_phi(P, r_a - P.speed_ratio * tau)
        assert float(geo.reach_angle(P, r_d, r_a, np.array([phi]))[0]) == pytest.approx(tm, abs=1e-9)
    # saturated: the only point reaching the opposite spawn from the guaranteed radius is frontal
    assert b.argmax_delay(P, P.guaranteed_radius, P.spawn_radius) == pytest.approx(b.max_engagement_delay(P), abs=1e-6)
    assert b.argmax_delay(P, P.capture_radius, 4.0) is None


def test_first_intruder_times() -> None:
    """T_1 of the proof is the first engagement; section IV's time is the first capture."""
    e = eng.first_intruder_engagement(P, (0.0, 0.0), (P.spawn_radius, 0.0))
    assert e is not None and e.outcome == "capture"
    assert e.tau == pytest.approx(b.first_engagement_time(P), abs=1e-6)
    assert e.capture_time == pytest.approx(b.first_capture_time(P), abs=1e-6)
    assert b.first_capture_time(P) == pytest.approx(b.first_engagement_time(P) + b.capture_duration_max(P), rel=1e-14)


def test_cli_bound_prints_the_table() -> None:
    from typer.testing import CliRunner

    from tdsim.cli import app

    res = CliRunner().invoke(app, ["bound", "--periods", "1:3", "--reading", "literal"])
    assert res.exit_code == 0, res.output
    lines = res.output.strip().splitlines()
    assert lines[0].split() == ["period", "k", "ell", "p_omega", "tau_star", "tau_avg", "bound"]
    assert len(lines) == 4
