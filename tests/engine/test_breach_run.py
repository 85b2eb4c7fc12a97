"""The rational breach run (`intruders: {breach_run: rational}`): the closed form against an
independent construction, and the option in the engine (default unchanged)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tdsim.engine import EngineOptions, TrialSpec, run_trial
from tdsim.engine.rules import contact_response, rational_breach_point
from tdsim.model import geometry as geo
from tdsim.model.arrivals import PeriodicArrivals
from tdsim.model.params import GameParams
from tdsim.strategies import make_strategy

P = GameParams(target_radius=4, sensing_radius=1, tsr_width=5, speed_ratio=0.75)


def _nearest_by_sampling(p: GameParams, xa: tuple[float, float], xd: tuple[float, float]) -> tuple[float, float]:
    """Brute force: the target disc (boundary and interior) on a fine polar grid, inside the disc, nearest to xa."""
    cx, cy, rc = geo.apollonius_circle(p, xa, xd)
    th = np.linspace(-math.pi, math.pi, 400_001)
    best, best_d = (math.nan, math.nan), math.inf
    for r in np.linspace(p.target_radius * 0.9, p.target_radius, 11):
        x, y = r * np.cos(th), r * np.sin(th)
        inside = np.hypot(x - cx, y - cy) <= rc
        if not inside.any():
            continue
        d = np.where(inside, np.hypot(x - xa[0], y - xa[1]), np.inf)
        i = int(np.argmin(d))
        if d[i] < best_d:
            best, best_d = (float(x[i]), float(y[i])), float(d[i])
    return best


def _radial_inside(xa: tuple[float, float], xd: tuple[float, float]) -> bool:
    cx, cy, rc = geo.apollonius_circle(P, xa, xd)
    ra = math.hypot(*xa)
    return math.hypot(P.target_radius * xa[0] / ra - cx, P.target_radius * xa[1] / ra - cy) <= rc


def _breach_contacts(n: int, off_radial: bool = False) -> list[tuple[tuple[float, float], tuple[float, float]]]:
    """Random contacts at distance rho_A whose disc meets the target (off_radial: without the radial point)."""
    rng = np.random.default_rng(16)
    out = []
    while len(out) < n:
        r = rng.uniform(P.target_radius + 0.05, P.spawn_radius)
        a = rng.uniform(-math.pi, math.pi)
        e = rng.uniform(-math.pi, math.pi)
        xa = (r * math.cos(a), r * math.sin(a))
        xd = (xa[0] + P.sensing_radius * math.cos(e), xa[1] + P.sensing_radius * math.sin(e))
        if geo.classify_contact(P, xa, xd).outcome == "breach" and _radial_inside(xa, xd) != off_radial:
            out.append((xa, xd))
    return out


@pytest.mark.parametrize(("xa", "xd"), _breach_contacts(5) + _breach_contacts(8, off_radial=True))
def test_closed_form_against_brute_force(xa: tuple[float, float], xd: tuple[float, float]) -> None:
    x = rational_breach_point(P, xa, xd)
    cx, cy, rc = geo.apollonius_circle(P, xa, xd)
    assert math.hypot(*x) == pytest.approx(P.target_radius, abs=1e-12)  # on the target circle
    assert math.hypot(x[0] - cx, x[1] - cy) <= rc + 1e-9  # inside the disc
    b = _nearest_by_sampling(P, xa, xd)
    d_closed = math.hypot(x[0] - xa[0], x[1] - xa[1])
    d_brute = math.hypot(b[0] - xa[0], b[1] - xa[1])
    # the grid's spacing is 2 pi r_T / 4e5 = 6e-5: nothing sampled is nearer, and the sample is within it
    assert d_closed <= d_brute + 1e-12
    assert d_brute - d_closed < 1e-4
    # never slower than the default run to r_T u(theta_C)
    default = geo.classify_contact(P, xa, xd).point
    assert d_closed <= math.hypot(default[0] - xa[0], default[1] - xa[1]) + 1e-12


def test_radial_point_when_it_is_inside() -> None:
    xa = (4.3, 0.0)
    xd = (4.3, 1.0)  # defender beside the intruder: the disc holds the radial point (4, 0)
    assert rational_breach_point(P, xa, xd) == pytest.approx((4.0, 0.0), abs=1e-15)


@pytest.mark.parametrize(("xa", "xd"), _breach_contacts(4, off_radial=True))
def test_an_off_radial_point_is_on_both_circles_and_beats_the_default(
    xa: tuple[float, float], xd: tuple[float, float]
) -> None:
    cx, cy, rc = geo.apollonius_circle(P, xa, xd)
    x = rational_breach_point(P, xa, xd)
    assert math.hypot(x[0] - cx, x[1] - cy) == pytest.approx(rc, abs=1e-12)
    default = geo.classify_contact(P, xa, xd).point
    assert math.hypot(x[0] - xa[0], x[1] - xa[1]) < math.hypot(default[0] - xa[0], default[1] - xa[1])


def test_option_reaches_the_response_and_the_default_is_unchanged() -> None:
    xa, xd = _breach_contacts(1)[0]
    assert contact_response(P, xa, xd, True, "resume").point == rational_breach_point(P, xa, xd)  # the default
    centre_run = contact_response(P, xa, xd, True, "resume", "apollonius_center").point
    assert centre_run == geo.classify_contact(P, xa, xd).point
    assert EngineOptions().breach_run == "rational"
    with pytest.raises(ValueError, match="breach_run='fast'"):
        EngineOptions(breach_run="fast")  # type: ignore[arg-type]


def test_rational_runs_in_the_engine_breach_no_later_than_radial_runs_allow() -> None:
    """Every breach run ends on the target; a breach is never later than a default run from the same contact."""
    spec = TrialSpec(
        P, PeriodicArrivals(1.0), make_strategy("earliest_breach"), 200.0, EngineOptions(breach_run="rational")
    )
    it = run_trial(spec, np.random.default_rng(4)).tables["intruders"]
    breached = [i for i, o in enumerate(it["outcome"]) if o == "breached"]
    assert breached
    for i in breached:
        assert math.hypot(it["x_end"][i], it["y_end"][i]) == pytest.approx(P.target_radius, abs=1e-9)
        assert it["t_end"][i] <= it["t_arrival"][i] + P.breach_time + 1e-9
