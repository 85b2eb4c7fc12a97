"""`defender: {capture_time: printed}`: the section-IV remark's printed formula (the + sign) as the
capture's duration, a hypothesis for Fig. 5; the default (exact) is unchanged."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tdsim.engine import EngineOptions, TrialSpec, run_trial
from tdsim.engine.rules import capture_duration_formula
from tdsim.model import bounds
from tdsim.model import geometry as geo
from tdsim.model.arrivals import PeriodicArrivals
from tdsim.model.params import GameParams
from tdsim.strategies import make_strategy

P = GameParams(target_radius=4, sensing_radius=1, tsr_width=5, speed_ratio=0.75)


def _contacts(n: int) -> list[tuple[tuple[float, float], tuple[float, float]]]:
    rng = np.random.default_rng(5)
    out = []
    while len(out) < n:
        r, a, e = rng.uniform(P.target_radius + 1.5, P.spawn_radius), rng.uniform(-3, 3), rng.uniform(-3, 3)
        xa = (r * math.cos(a), r * math.sin(a))
        xd = (xa[0] + math.cos(e), xa[1] + math.sin(e))
        if geo.classify_contact(P, xa, xd).outcome == "capture":
            out.append((xa, xd))
    return out


@pytest.mark.parametrize(("xa", "xd"), _contacts(10))
def test_the_minus_sign_is_the_exact_chase(xa: tuple[float, float], xd: tuple[float, float]) -> None:
    assert capture_duration_formula(P, xa, xd, -1.0) == pytest.approx(geo.capture_duration(P, xa, xd), rel=1e-12)
    # the printed (+) and exact (-) forms: their squares differ by 4 alpha^2 rho^2 nu cos(theta_e - theta_C)
    plus, minus = capture_duration_formula(P, xa, xd, 1.0), capture_duration_formula(P, xa, xd, -1.0)
    assert plus > 0 and minus > 0 and plus != pytest.approx(minus)


def _run(option: str) -> dict[str, dict[str, list[float]]]:
    opts = EngineOptions(capture_time=option, record_path=True)  # type: ignore[arg-type]
    spec = TrialSpec(P, PeriodicArrivals(2.0), make_strategy("earliest_breach"), 60.0, opts)
    return run_trial(spec, np.random.default_rng(1)).tables  # type: ignore[return-value]


def test_printed_first_capture_is_earlier_at_the_same_point_and_faster_than_the_defender() -> None:
    exact, printed = _run("exact")["intruders"], _run("printed")["intruders"]
    assert exact["t_end"][0] == pytest.approx(bounds.first_capture_time(P), abs=1e-9)
    # the first engagement is frontal (theta_e - theta_C = pi): printed alpha rho_A (1 - nu) = rho_A / (1 + nu)
    t_printed = bounds.first_engagement_time(P) + P.sensing_radius / (1 + P.speed_ratio)
    assert printed["outcome"][0] == "captured"
    assert printed["t_end"][0] == pytest.approx(t_printed, abs=1e-9)
    assert printed["x_end"][0] == pytest.approx(exact["x_end"][0], abs=1e-9)
    assert printed["y_end"][0] == pytest.approx(exact["y_end"][0], abs=1e-9)
    path = _run("printed")["defender_path"]
    chase = [i for i, m in enumerate(path["mode"]) if m == "chase"]
    speed = math.hypot(path["vx"][chase[0]], path["vy"][chase[0]])
    # recorded honestly: the defender's chase leg at (1 + nu)/(1 - nu) = 7 times its speed
    assert speed == pytest.approx((1 + P.speed_ratio) / (1 - P.speed_ratio), rel=1e-9)


def test_refused_with_a_team_and_an_unknown_value() -> None:
    from tdsim.engine import TeamSpec

    with pytest.raises(ValueError, match="capture_time='soon'"):
        EngineOptions(capture_time="soon")  # type: ignore[arg-type]
    spec = TrialSpec(
        P,
        PeriodicArrivals(2.0),
        make_strategy("earliest_breach"),
        10.0,
        EngineOptions(capture_time="printed"),
        team=TeamSpec(size=2),
    )
    with pytest.raises(ValueError, match="team is set"):
        run_trial(spec, np.random.default_rng(0))
