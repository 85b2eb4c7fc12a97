"""The warned defender's waiting point: where it flies with nothing to capture, that it flies there
at its speed and holds, that every contact on the way is played as any contact is, and that it
captures more than the idle run."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pandas as pd
import pytest

from tdsim.engine import LENGTH_TOL, EngineOptions, TeamSpec, TrialSpec, run_trial
from tdsim.engine.announcements import WAIT_CLEARANCE
from tdsim.io.scenario import ScenarioError, parse_scenario
from tdsim.io.trial_specs import trial_rng
from tdsim.model.arrivals import Arrival, PeriodicArrivals, PoissonArrivals
from tdsim.model.params import PAPER_PARAMS
from tdsim.strategies import make_strategy
from tests.engine import test_teams_audit as audit
from tests.engine.test_announcements import FixedArrivals

P = PAPER_PARAMS
ALL = {"record_path": True, "record_events": True, "record_intruder_path": True}


def _play(arrivals: Any, horizon: float, team: TeamSpec | None = None, seed: int = 0, **options: Any) -> Any:
    spec = TrialSpec(
        P, arrivals, make_strategy("earliest_breach"), horizon, EngineOptions(**ALL, **options), team=team or TeamSpec()
    )
    return run_trial(spec, trial_rng(2023, seed) if seed >= 0 else np.random.default_rng(0))


def _frames(res: Any) -> dict[str, pd.DataFrame]:
    return {k: pd.DataFrame(v) for k, v in res.tables.items()}


def test_flies_to_the_farthest_ray_point_it_reaches_by_the_spawn_and_holds() -> None:
    """Announced at 6 (w = 4), the arrival at 10 on angle 0: from the centre the defender reaches
    (4, 0) exactly at the spawn, and waits there; with the idle run it stays at the centre."""
    res = _play(FixedArrivals(Arrival(10.0, 0.0)), 30.0, warning_time=4.0, first_intruder="strategy", seed=-1)
    path = _frames(res)["defender_path"]
    wait = path[path["mode"] == "wait"].iloc[0]
    assert (wait.t_start, wait.t_end, wait.x_start, wait.y_start, wait.x_end, wait.y_end) == (6.0, 10.0, 0, 0, 4, 0)
    assert (wait.vx, wait.vy, wait.target) == (1.0, 0.0, 0)
    assert res.summary["plan_deviations"] == 0 and res.summary["n_captured"] == 1
    idle = _play(
        FixedArrivals(Arrival(10.0, 0.0)), 30.0, warning_time=4.0, warned_idle="idle_run", first_intruder="strategy",
        seed=-1,
    )  # fmt: skip
    assert "wait" not in set(_frames(idle)["defender_path"]["mode"])
    t_wait = res.tables["intruders"]["t_engaged"][0]
    t_idle = idle.tables["intruders"]["t_engaged"][0]
    assert t_wait < t_idle  # the engagement starts sooner from the ray (13.39 against 15.04)


def test_a_faster_defender_reaches_farther_but_waits_inside_the_spawn_circle() -> None:
    res = _play(
        FixedArrivals(Arrival(10.0, 0.0)), 30.0, TeamSpec(speeds=(2.0,)), warning_time=4.0, first_intruder="strategy",
        seed=-1,
    )  # fmt: skip
    wait = _frames(res)["defender_path"].query("mode == 'wait'").iloc[0]
    outer = P.spawn_radius - P.sensing_radius * (1 + WAIT_CLEARANCE)
    assert (wait.x_end, wait.y_end) == (outer, 0.0)
    assert wait.t_end == 6.0 + outer / 2.0
    assert res.summary["plan_deviations"] == 0 and res.summary["n_captured"] == 1


def test_team_defenders_wait_for_different_arrivals() -> None:
    arrivals = FixedArrivals(Arrival(10.0, 0.0), Arrival(11.0, math.pi / 2))
    res = _play(arrivals, 12.0, TeamSpec(size=2), warning_time=5.0, first_intruder="strategy", seed=-1)
    path = _frames(res)["defender_path"]
    waits = path[path["mode"] == "wait"]
    assert dict(zip(waits.defender, waits.target, strict=True)) == {0: 0, 1: 1}
    assert float(waits[waits.defender == 0].t_start.iloc[0]) == 5.0
    assert float(waits[waits.defender == 1].t_start.iloc[0]) == 6.0  # when arrival 1 is announced


def test_without_the_rule_a_warning_changes_no_outcome_of_the_built_in_strategies() -> None:
    for seed in range(3):
        base = _play(PeriodicArrivals(3.0), 150.0, seed=seed)
        warned = _play(PeriodicArrivals(3.0), 150.0, seed=seed, warning_time=6.0, warned_idle="idle_run")
        a, b = base.tables["intruders"], warned.tables["intruders"]
        assert a["outcome"] == b["outcome"]
        assert np.allclose(a["t_end"], b["t_end"], rtol=0, atol=1e-9)


def test_waiting_captures_more_than_the_idle_run() -> None:
    """T = 8, warning T: 67 captures against 58 on these four trials (of 100 arrivals)."""
    counts = {}
    for rule in ("waiting_point", "idle_run"):
        counts[rule] = sum(
            _play(PeriodicArrivals(8.0), 200.0, seed=i, warning_time=8.0, warned_idle=rule).summary["n_captured"]
            for i in range(4)
        )
    assert counts["waiting_point"] > counts["idle_run"]


RUNS = [
    (PeriodicArrivals(2.0), 4.0, TeamSpec()),
    (PeriodicArrivals(8.0), 8.0, TeamSpec()),
    (PoissonArrivals(0.3), 5.0, TeamSpec()),
    (PeriodicArrivals(1.5), 3.0, TeamSpec(size=2)),
    (PeriodicArrivals(1.0), 2.0, TeamSpec(size=3, assignment="optimal", speeds=(1.0, 1.2, 1.1))),
]


@pytest.fixture(scope="module", params=RUNS, ids=[f"{k}" for k in range(len(RUNS))])
def run(request: pytest.FixtureRequest) -> tuple[dict[str, pd.DataFrame], tuple[float, ...]]:
    arrivals, w, team = request.param
    res = _play(arrivals, 150.0, team, seed=1, warning_time=w)
    assert res.summary["plan_deviations"] == 0  # no plan made invalid
    tables = _frames(res)
    assert (tables["defender_path"]["mode"] == "wait").any()
    return tables, team.defender_speeds()


def test_paths_continuous_and_never_too_fast(run: Any) -> None:
    audit.test_each_defender_path_is_continuous_and_never_faster_than_its_speed(run)


def test_no_target_senses_its_defender_early(run: Any) -> None:
    audit.test_no_target_senses_its_defender_before_the_planned_engagement(run)


def test_captures_at_the_capturer(run: Any) -> None:
    audit.test_captures_happen_at_the_capturing_defender_at_the_recorded_time(run)


def test_full_information_runs_follow_the_rule(run: Any) -> None:
    audit.test_full_information_runs_are_what_the_apollonius_rule_predicts(run)


def test_every_contact_is_seen_when_it_happens(run: Any) -> None:
    """No intruder comes within rho_A of a defender before its first recorded contact (waiting
    flights included), and at that contact one defender is on its sensing circle."""
    t, _ = run
    intr, ipath, path = t["intruders"], t["intruder_path"], t["defender_path"]
    dpaths = [audit.Path(g) for _, g in path.groupby("defender")]
    ipaths = {int(i): audit.Path(g) for i, g in ipath.groupby("intruder")}
    sensed = 0
    for _, r in intr.iterrows():
        i, t0 = int(r.intruder), float(r.t_arrival)
        end = float(r.t_sensed) if not math.isnan(r.t_sensed) else float(r.t_end)
        if end - t0 > 1e-7:
            gap = min(audit._min_distance(ipaths[i], d, t0, end - 1e-7) for d in dpaths)
            assert gap >= P.sensing_radius - LENGTH_TOL - 1e-7, (i, gap)
        if not math.isnan(r.t_sensed):
            sensed += 1
            xa = ipaths[i].at(float(r.t_sensed))
            assert min(math.dist(d.at(float(r.t_sensed)), xa) for d in dpaths) <= P.sensing_radius + 1e-7
    assert sensed > 0


def test_warned_idle_errors() -> None:
    with pytest.raises(ValueError, match=r"warned_idle='wait': must be one of waiting_point, idle_run"):
        EngineOptions(warned_idle="wait")  # type: ignore[arg-type]
    text = "name: t\narrivals: {process: periodic, period: 2}\ndefender: {warning_time: 2, warned_idle: wait}\n"
    with pytest.raises(ScenarioError, match=r"defender\.warned_idle: Input should be 'waiting_point' or 'idle_run'"):
        parse_scenario(text)


def test_warned_idle_sweeps_only_where_there_is_a_warning() -> None:
    text = (
        "name: t\narrivals: {process: periodic, period: 2}\n"
        "defender: {warning_time: [0, 2], warned_idle: [waiting_point, idle_run]}\n"
    )
    plan = parse_scenario(text)
    assert [(c.options.warning_time, c.options.warned_idle) for c in plan.cells] == [
        (0.0, "waiting_point"),
        (2.0, "waiting_point"),
        (2.0, "idle_run"),
    ]
    assert len({c.key for c in plan.cells}) == 3
