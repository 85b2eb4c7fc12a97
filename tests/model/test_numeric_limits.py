"""What double precision cannot resolve is refused before anything runs, naming the rule and why."""

from __future__ import annotations

import math

import pytest

from tdsim.engine import EngineOptions, TeamSpec, TrialSpec
from tdsim.io.scenario import parse_scenario
from tdsim.io.scenario_schema import ScenarioError
from tdsim.model import numeric_limits, tolerances
from tdsim.model.arrivals import PeriodicArrivals
from tdsim.model.defender_speed import check_pairs
from tdsim.model.params import PAPER_PARAMS, GameParams, ParameterError
from tdsim.strategies import make_strategy


@pytest.mark.parametrize(
    ("args", "pattern"),
    [
        ((4e40, 1e40, 5e40, 0.75), r"target_radius \+ tsr_width = 9e\+40: must lie in \[1e-30, 1e\+30\] because"),
        ((4e-40, 1e-40, 5e-40, 0.75), r"target_radius \+ tsr_width = 9e-40: must lie in"),
        (
            (4.0, 1e-9, 5.0, 0.75),
            r"sensing_radius=1e-09: below 1e-07 \* \(target_radius \+ tsr_width\) = 9e-07 because",
        ),
        ((4.0, 1.0, 5.0, 1e-7), r"speed_ratio=1e-07: below 1e-06 because the Apollonius circle"),
    ],
)
def test_unresolvable_games_are_refused_with_or_without_the_assumptions(args: tuple[float, ...], pattern: str) -> None:
    for check in (True, False):
        with pytest.raises(ParameterError, match=pattern):
            GameParams(*args, check_assumption=check)


def test_the_limits_are_inclusive_at_their_edges() -> None:
    GameParams(4.0, 9e-7 * (1 + 1e-12), 5.0, 0.75)
    GameParams(4.0, 1.0, 5.0, 1e-6, check_assumption=False)
    GameParams(4e29, 1e29, 5e29, 0.75)


def test_a_defender_too_fast_for_its_intruders_is_refused() -> None:
    (msg,) = check_pairs(PAPER_PARAMS, (1e300,))
    assert "defender 0 (speed 1e+300)" in msg and "the pair's nu = v_intruder / v_defender=7.5e-301: below 1e-06" in msg
    assert check_pairs(PAPER_PARAMS, (7.5e5,)) == []  # nu = 1e-6: accepted


def test_the_horizon_limit_is_where_the_clock_floor_meets_its_budget() -> None:
    limit = numeric_limits.max_horizon(9.0, 1.0, 1.0)
    assert limit == 2.0**24
    below, at = math.nextafter(limit, 0.0), limit
    budget = numeric_limits.CLOCK_BUDGET
    assert 2 * tolerances.position_noise(PAPER_PARAMS, below, 1.0) <= budget * PAPER_PARAMS.sensing_radius
    assert 2 * tolerances.position_noise(PAPER_PARAMS, at, 1.0) > budget * PAPER_PARAMS.sensing_radius
    # scale-free: lengths and times x 1e4 move the limit by about the same factor (a power of two)
    assert 2**13 <= numeric_limits.max_horizon(9e4, 1e4, 1.0) / limit <= 2**14
    assert numeric_limits.max_horizon(9.0, 1.0, 16.0) == limit / 16  # a faster body: an earlier limit


def test_a_trial_beyond_the_horizon_limit_is_refused() -> None:
    strat = make_strategy("weighted_distance", 0.25)
    TrialSpec(PAPER_PARAMS, PeriodicArrivals(1e5), strat, 1e7)
    with pytest.raises(ValueError, match=r"run.horizon=100000000.0: must be below 1.67772e\+07 .* because at clock"):
        TrialSpec(PAPER_PARAMS, PeriodicArrivals(1e5), strat, 1e8)
    with pytest.raises(
        ValueError, match=r"must be below 1.04858e\+06 for sensing_radius=1.0 and a fastest defender speed 16"
    ):
        TrialSpec(PAPER_PARAMS, PeriodicArrivals(2.0), strat, 1e7, EngineOptions(), team=TeamSpec(speeds=(16.0,)))


@pytest.mark.parametrize(
    ("yaml", "pattern"),
    [
        (
            "run: {horizon: 1.0e+12}\narrivals: {process: periodic, period: 1.0e+7}",
            r"run.horizon=1000000000000.0: must be below 1.67772e\+07",
        ),
        ("game: {sensing_radius: 1.0e-15}", r"game: sensing_radius=1e-15: below 1e-07"),
        ("game: {speed_ratio: 1.0e-7}", r"game: speed_ratio=1e-07: below 1e-06"),
        ("team: {size: 1, speeds: [1.0e+300]}", r"team: defender 0 \(speed 1e\+300\).*below 1e-06"),
        ("intruders: {sensing_radius: {distribution: uniform, low: 1.0e-12, high: 1}}", r"sensing_radius=1e-12: below"),
    ],
)
def test_scenarios_beyond_the_limits_are_refused_before_the_run(yaml: str, pattern: str) -> None:
    with pytest.raises(ScenarioError, match=pattern):
        arrivals = "" if "arrivals" in yaml else "arrivals: {process: periodic, period: 2}\n"
        parse_scenario(f"name: t\n{arrivals}{yaml}\n")
