"""Policies: where to wait (idle_stop 'radius') and declining (strategy 'declining')."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from tdsim.engine import EngineOptions, TrialSpec, run_lockstep, run_trial
from tdsim.io.runner import execute
from tdsim.io.scenario import ScenarioError, parse_scenario
from tdsim.model.arrivals import PeriodicArrivals
from tdsim.model.params import GameParams
from tdsim.strategies import Declining, Rollout, make_strategy

P = GameParams(target_radius=4, sensing_radius=1, tsr_width=5, speed_ratio=0.75)


def _spec(strategy: object, period: float = 4.0, horizon: float = 150.0, **opts: object) -> TrialSpec:
    options = EngineOptions(record_path=True, record_events=True, **opts)  # type: ignore[arg-type]
    return TrialSpec(P, PeriodicArrivals(period), strategy, horizon, options)  # type: ignore[arg-type]


# -- where to wait -----------------------------------------------------------------------------


@pytest.mark.parametrize("radius", [0.0, 1.5, 5.0, 6.5])
def test_idle_leg_ends_on_the_idle_radius(radius: float) -> None:
    res = run_trial(
        _spec(make_strategy("earliest_breach"), idle_stop="radius", idle_radius=radius), np.random.default_rng(3)
    )
    path = pd.DataFrame(res.tables["defender_path"])
    idle = path[(path["mode"] == "idle") & (path["t_end"] > path["t_start"])]
    assert len(idle) > 3
    r_start = np.hypot(idle["x_start"], idle["y_start"])
    r_end = np.hypot(idle["x_end"], idle["y_end"])
    # every idle run is radial and inward, and never goes below the radius
    cross = idle["x_start"] * idle["y_end"] - idle["y_start"] * idle["x_end"]
    assert np.all(np.abs(cross) < 1e-9)
    assert np.all(r_end <= r_start + 1e-12)
    assert np.all(r_end >= radius - 1e-12)
    # a run not cut short by a decision lasts (r_start - radius) at speed 1 and ends on the radius
    complete = idle[np.abs((idle["t_end"] - idle["t_start"]) - (r_start - radius)) < 1e-9]
    assert len(complete) > 0
    np.testing.assert_allclose(np.hypot(complete["x_end"], complete["y_end"]), radius, rtol=0, atol=1e-12)


def test_idle_radius_at_the_guaranteed_radius_is_the_default_game() -> None:
    rng = lambda: np.random.default_rng(5)  # noqa: E731
    a = run_trial(_spec(make_strategy("earliest_breach")), rng())
    b = run_trial(_spec(make_strategy("earliest_breach"), idle_stop="radius", idle_radius=P.guaranteed_radius), rng())
    for table in ("intruders", "defender_path", "events"):
        assert a.tables[table] == b.tables[table]


def test_idle_radius_changes_the_game() -> None:
    rng = lambda: np.random.default_rng(5)  # noqa: E731
    a = run_trial(_spec(make_strategy("earliest_breach")), rng())
    b = run_trial(_spec(make_strategy("earliest_breach"), idle_stop="radius", idle_radius=6.5), rng())
    assert a.tables["defender_path"] != b.tables["defender_path"]


def test_idle_radius_errors() -> None:
    with pytest.raises(ValueError, match="idle_stop='radius' needs a finite idle_radius"):
        EngineOptions(idle_stop="radius")
    with pytest.raises(ValueError, match=r"idle_radius=-1.*>= 0"):
        EngineOptions(idle_stop="radius", idle_radius=-1.0)
    with pytest.raises(ValueError, match="needs idle_stop='radius'"):
        EngineOptions(idle_radius=2.0)
    with pytest.raises(ValueError, match=r"idle_radius=8.*capture circle"):
        _spec(make_strategy("earliest_breach"), idle_stop="radius", idle_radius=8.0)


SCENARIO = """
name: wait
game: {target_radius: 4, sensing_radius: 1, tsr_width: 5, speed_ratio: 0.75}
arrivals: {process: periodic, period: 3}
defender: {strategy: [earliest_breach, declining], idle_stop: radius, idle_radius: [0, 4.5],
           decline_threshold: [6, .inf]}
run: {horizon: 60, trials: 2, seed: 11}
"""


def test_scenario_sweeps_idle_radius_and_threshold_and_records_them(tmp_path: Path) -> None:
    plan = parse_scenario(SCENARIO)
    # earliest_breach takes no threshold: it plays once per radius; declining once per (radius, threshold)
    got = sorted(
        (c.strategy, c.options.idle_radius, dict(c.strategy_options).get("decline_threshold")) for c in plan.cells
    )
    assert got == sorted(
        [("earliest_breach", 0.0, None), ("earliest_breach", 4.5, None)]
        + [("declining", r, t) for r in (0.0, 4.5) for t in (6.0, math.inf)]
    )
    execute(plan, tmp_path / "out", workers=1, progress=False)
    trials = pd.read_parquet(tmp_path / "out" / "trials")
    assert set(trials["idle_radius"]) == {0.0, 4.5}
    eb = trials[trials["strategy"] == "earliest_breach"]
    assert eb["decline_threshold"].isna().all()
    de = trials[trials["strategy"] == "declining"]
    assert set(de["decline_threshold"]) == {6.0, math.inf}
    # an infinite threshold is Earliest Breach on the same trials
    key = ["idle_radius", "trial"]
    inf = de[de["decline_threshold"] == math.inf].sort_values(key).reset_index(drop=True)
    eb = eb.sort_values(key).reset_index(drop=True)
    assert list(inf["n_captured"]) == list(eb["n_captured"])


@pytest.mark.parametrize(
    ("defender", "message"),
    [
        ("{idle_stop: radius}", "idle_stop 'radius' needs idle_radius"),
        ("{idle_radius: 2}", "needs idle_stop 'radius'"),
        ("{idle_stop: radius, idle_radius: -1}", "idle_radius"),
        ("{idle_stop: radius, idle_radius: 7.5}", "defender.idle_radius: value 7.5: must be <= the capture circle"),
        ("{strategy: declining, decline_threshold: 0}", "decline_threshold"),
        ("{strategy: earliest_breach, decline_threshold: 9}", "no strategy of the scenario takes a threshold"),
    ],
)
def test_scenario_errors(defender: str, message: str) -> None:
    text = SCENARIO.split("defender:")[0] + f"defender: {defender}\nrun: {{horizon: 60, trials: 2}}\n"
    with pytest.raises(ScenarioError, match=message):
        parse_scenario(text)


# -- declining -----------------------------------------------------------------------------------


@pytest.mark.parametrize("period", [1.0, 2.0, 5.0])
def test_declining_with_infinite_threshold_is_earliest_breach(period: float) -> None:
    rng = lambda: np.random.default_rng(17)  # noqa: E731
    a = run_trial(_spec(make_strategy("earliest_breach"), period, 200.0), rng())
    b = run_trial(_spec(make_strategy("declining", decline_threshold=math.inf), period, 200.0), rng())
    for table in ("intruders", "defender_path", "events"):
        assert a.tables[table] == b.tables[table]
    assert a.summary["n_captured"] == b.summary["n_captured"]


def test_declining_never_plans_a_capture_beyond_its_threshold() -> None:
    threshold = 9.0
    res = run_trial(_spec(Declining(threshold), 2.0, 300.0, first_intruder="strategy"), np.random.default_rng(2))
    ev = pd.DataFrame(res.tables["events"])
    plans = ev[ev["kind"] == "plan"]
    caught = ev[ev["kind"] == "captured"].set_index("intruder")["t"]
    assert len(caught) > 3
    for _, row in plans.iterrows():
        if row["intruder"] in caught.index:
            assert caught[row["intruder"]] - row["t"] <= threshold + 1e-9
    base = run_trial(
        _spec(make_strategy("earliest_breach"), 2.0, 300.0, first_intruder="strategy"), np.random.default_rng(2)
    )
    assert base.tables["intruders"] != res.tables["intruders"]


def test_declining_runs_in_lockstep_with_earliest_breach() -> None:
    specs = [_spec(make_strategy("earliest_breach"), 2.0), _spec(Declining(6.0), 2.0), _spec(Declining(), 2.0)]
    together = run_lockstep(specs, lambda: np.random.default_rng(9))
    for spec, res in zip(specs, together, strict=True):
        alone = run_trial(spec, np.random.default_rng(9))
        assert alone.tables["intruders"] == res.tables["intruders"]


def test_declining_threshold_errors() -> None:
    for bad in (0.0, -1.0, math.nan):
        with pytest.raises(ValueError, match="decline_threshold"):
            Declining(bad)
    with pytest.raises(ValueError, match="takes no decline_threshold"):
        make_strategy("earliest_breach", decline_threshold=3.0)


# -- rollout -------------------------------------------------------------------------------------


@pytest.mark.parametrize("period", [1.0, 2.0, 5.0])
def test_rollout_with_one_sample_and_no_lookahead_is_its_base_policy(period: float) -> None:
    rng = lambda: np.random.default_rng(23)  # noqa: E731
    a = run_trial(_spec(make_strategy("earliest_breach"), period, 120.0), rng())
    b = run_trial(_spec(Rollout(P, period, samples=1, lookahead=0.0), period, 120.0), rng())
    for table in ("intruders", "defender_path", "events"):
        assert a.tables[table] == b.tables[table]


def test_rollout_looks_ahead_and_is_reproducible() -> None:
    spec = _spec(Rollout(P, 2.0, samples=2, lookahead=15.0, seed=1), 2.0, 80.0, first_intruder="strategy")
    a = run_trial(spec, np.random.default_rng(4))
    b = run_trial(spec, np.random.default_rng(4))
    assert a.tables["intruders"] == b.tables["intruders"]
    assert a.summary["n_captured"] >= 1
    with pytest.raises(ValueError, match="samples"):
        Rollout(P, 2.0, samples=0)
    with pytest.raises(ValueError, match="lookahead"):
        Rollout(P, 2.0, lookahead=-1.0)
