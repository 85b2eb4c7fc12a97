"""Sequential arrivals (`arrivals: {process: sequential, count: N}`): exact event times, the count,
paired angles, the driver, the scenario schema, and the two-state chain's premises in the game."""

from __future__ import annotations

import math

import numpy as np
import pytest
import yaml

from tdsim.engine import Driver, EngineOptions, TrialSpec, run_trial
from tdsim.io.scenario import ScenarioError, load_scenario, parse_scenario
from tdsim.model import bounds
from tdsim.model.arrivals import SequentialArrivals
from tdsim.model.params import GameParams
from tdsim.strategies import make_strategy

FIG5 = GameParams(target_radius=5, sensing_radius=1, tsr_width=10, speed_ratio=0.8)


def _spec(count: int | None = 30, horizon: float = 10_000.0, planner: str = "safe", **kw: object) -> TrialSpec:
    opts = EngineOptions(planner=planner, idle_stop="center", record_events=True, **kw)  # type: ignore[arg-type]
    return TrialSpec(FIG5, SequentialArrivals(count), make_strategy("earliest_breach"), horizon, opts)


def test_event_times_are_exact() -> None:
    res = run_trial(_spec(), np.random.default_rng(7))
    it = res.tables["intruders"]
    t_arr, t_end, out = list(it["t_arrival"]), list(it["t_end"]), list(it["outcome"])
    assert len(t_arr) == 30
    # the first intruder, met from the centre by the paper's first-intruder rule
    assert t_arr[0] == 0.0 and out[0] == "captured"
    assert t_end[0] == pytest.approx(bounds.first_capture_time(FIG5), abs=1e-9)
    # each next intruder appears at exactly the end time of the previous one
    assert all(t_arr[k + 1] == t_end[k] for k in range(29))
    # a breach ends at exactly t_arrival + rho_T/nu
    for a, e, o in zip(t_arr, t_end, out, strict=True):
        if o == "breached":
            assert e == pytest.approx(a + FIG5.breach_time, abs=1e-9)
    # the count ends the trial at the 30th end, long before the horizon
    assert res.summary["horizon"] == t_end[-1] < 10_000.0
    assert res.summary["n_arrived"] == 30 and res.summary["n_active"] == 0


def test_the_chain_premises_hold_in_the_game() -> None:
    """After a breach the defender captures the next intruder (state C of the chain) under both planners."""
    for planner in ("safe", "eq8"):
        out = list(run_trial(_spec(80, planner=planner), np.random.default_rng(3)).tables["intruders"]["outcome"])
        after_breach = [out[k + 1] for k in range(len(out) - 1) if out[k] == "breached"]
        assert after_breach and all(o == "captured" for o in after_breach), planner


def test_angles_are_drawn_up_front_and_paired() -> None:
    a = run_trial(_spec(planner="safe"), np.random.default_rng(11)).tables["intruders"]
    b = run_trial(_spec(planner="eq8"), np.random.default_rng(11)).tables["intruders"]
    expect = np.random.default_rng(11).uniform(-math.pi, math.pi, size=30)
    assert list(a["theta_arrival"]) == list(b["theta_arrival"]) == list(expect)


def test_without_count_to_the_horizon_one_at_a_time() -> None:
    res = run_trial(_spec(None, horizon=300.0), np.random.default_rng(5))
    it = res.tables["intruders"]
    t_arr, t_end, out = list(it["t_arrival"]), list(it["t_end"]), list(it["outcome"])
    assert res.summary["horizon"] == 300.0
    assert out[-1] == "active" and t_end[-1] == 300.0
    assert all(t_arr[k + 1] == t_end[k] for k in range(len(t_arr) - 1))


def test_too_few_angles_is_an_error_naming_the_fix() -> None:
    spec = TrialSpec(FIG5, SequentialArrivals(None, limit=3), make_strategy("earliest_breach"), 1000.0)
    with pytest.raises(RuntimeError, match="all 3 angles"):
        run_trial(spec, np.random.default_rng(0))


def test_driver_plays_the_same_game() -> None:
    spec = _spec(25)
    want = run_trial(spec, np.random.default_rng(9)).tables["intruders"]
    driver = Driver(spec, np.random.default_rng(9))
    while (d := driver.next_decision()) is not None:
        ids = d.capturable()
        d.answer(ids[0] if ids else None)
    got = driver.result().tables["intruders"]
    for col in ("t_arrival", "theta_arrival", "outcome", "t_end", "x_end", "y_end"):
        assert list(got[col]) == list(want[col]), col


def test_process_validation() -> None:
    with pytest.raises(ValueError, match="count=0"):
        SequentialArrivals(0)


@pytest.mark.parametrize(
    ("arrivals", "pattern"),
    [
        ({"process": "sequential", "period": 2}, "takes neither 'period' nor 'rate'"),
        ({"process": "periodic", "period": 2, "count": 5}, "'count' is an option of process 'sequential'"),
        ({"process": "sequential", "count": 0}, "count"),
    ],
)
def test_scenario_refuses(arrivals: dict[str, object], pattern: str) -> None:
    data = {"name": "s", "game": {"target_radius": 5, "sensing_radius": 1, "tsr_width": 10, "speed_ratio": 0.8}}
    with pytest.raises(ScenarioError, match=pattern):
        parse_scenario(yaml.safe_dump({**data, "arrivals": arrivals, "defender": {"strategy": "earliest_breach"}}))


def test_scenario_file_builds_the_paper_game() -> None:
    plan = load_scenario("scenarios/sequential-fig5.yaml")
    cell = plan.cells[0]
    assert isinstance(cell.arrivals, SequentialArrivals) and cell.arrivals.count == 200
    assert cell.options.idle_stop == "center" and cell.params == FIG5
    assert cell.arrivals_label == "sequential(N=200)"


def test_reference_refuses_sequential_arrivals() -> None:
    from tdsim.reference import run_reference

    with pytest.raises(ValueError, match="sequential arrivals depend on the game"):
        run_reference(_spec(5), np.random.default_rng(0), 0.01)


def test_a_shorter_count_is_the_prefix_of_a_longer_one() -> None:
    """The N-intruder trial is the first N intruders of a longer one (tdsim paper's sequential-fig5 relies on it)."""
    short = run_trial(_spec(6), np.random.default_rng(21)).tables["intruders"]
    long = run_trial(_spec(30), np.random.default_rng(21)).tables["intruders"]
    for col in ("t_arrival", "theta_arrival", "outcome", "t_end", "x_end", "y_end"):
        assert list(short[col]) == list(long[col])[:6], col


def test_with_a_team_the_next_arrives_when_none_is_in_play() -> None:
    from tdsim.engine import TeamSpec

    spec = TrialSpec(
        FIG5,
        SequentialArrivals(12),
        make_strategy("earliest_breach"),
        10_000.0,
        EngineOptions(idle_stop="center"),
        team=TeamSpec(size=2),
    )
    it = run_trial(spec, np.random.default_rng(2)).tables["intruders"]
    t_arr, t_end = list(it["t_arrival"]), list(it["t_end"])
    assert len(t_arr) == 12
    assert all(t_arr[k + 1] == t_end[k] for k in range(11))
