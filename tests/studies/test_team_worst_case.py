"""The team study's worst-case stage (tdsim.studies.team_worst_case): runs, report, the one-defender
necessary condition."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from tdsim.analysis.summaries import load
from tdsim.engine import TrialSpec, run_trial
from tdsim.model import ring
from tdsim.model.arrivals import AdversarialAngles, PeriodicArrivals, candidate_angles
from tdsim.model.bounds import first_capture_time
from tdsim.model.engagement import earliest_capture_delay
from tdsim.model.params import PAPER_PARAMS
from tdsim.strategies import make_strategy
from tdsim.studies import team_worst_case as wc
from tdsim.studies.teams import ADVERSARIAL, HETEROGENEOUS, PERIODIC, run_teams

TINY = {
    PERIODIC: {"run.trials": 2, "run.horizon": 45.0, "arrivals.period": [5, 15], "team.size": [1, 2]},
    HETEROGENEOUS: {"run.trials": 1, "run.horizon": 10.0, "arrivals.period": [5], "team.size": [2]},
    ADVERSARIAL: {},
}


def test_the_stage_runs_paired_and_reports(tmp_path: Path) -> None:
    report = run_teams(tmp_path, size=TINY, workers=1, progress=False).read_text()
    adv = load(tmp_path / ADVERSARIAL, "trials")
    uni = load(tmp_path / PERIODIC, "trials")
    assert set(adv["angles"]) == {"adversarial"} and set(uni["angles"]) == {"uniform"}
    assert set(adv["assignment"]) == {"optimal"}
    assert len(adv) == 2 * 2 and set(adv["trial"]) == {0}  # one game per cell: nothing is drawn
    key = ["team_size", "period", "trial"]
    m = adv.merge(uni[uni["assignment"] == "optimal"], on=key, validate="one_to_one")
    assert len(m) == 4 and (m["n_arrived_x"] == m["n_arrived_y"]).all()  # the same arrivals
    assert "## What the worst case costs" in report
    assert "adversarial minus uniform, paired by trial:" in report
    assert "sufficient (ring argument)" in report
    lure = load(tmp_path / wc.LURE, "trials")
    assert set(lure["capture_point"]) == {"lure"} and set(lure["angles"]) == {"adversarial"}
    assert "not run" not in report and "adversarial + lure" in report
    assert "Necessary condition (one defender, adversarial arrivals): T >= 14.85" in report
    assert "No necessary condition is derived for teams" in report


def test_without_the_stage_the_report_has_no_section(tmp_path: Path) -> None:
    assert wc.worst_case_parts(tmp_path, pd.DataFrame(), PAPER_PARAMS) == []


def test_the_one_defender_necessary_period_is_the_sufficient_cycle() -> None:
    p = PAPER_PARAMS
    assert wc.worst_capture_delay(p, 0.0, 720) == pytest.approx(8.4888, abs=1e-3)  # from the centre: sooner
    assert wc.worst_capture_delay(p, p.guaranteed_radius * (1 - 1e-12), 720) == pytest.approx(
        first_capture_time(p), abs=1e-4
    )
    necessary, at = wc.one_defender_necessary_period(p, 11, 360)
    assert at == pytest.approx(p.guaranteed_radius, rel=1e-9)  # the minimum sits at r_g
    assert necessary == pytest.approx(ring.single_defender_cycle(p), abs=1e-3)
    assert necessary <= ring.single_defender_cycle(p) + 1e-9


def test_outside_r_g_some_spawn_is_not_capturable() -> None:
    assert wc.worst_capture_delay(PAPER_PARAMS, PAPER_PARAMS.guaranteed_radius * 1.001) == math.inf


def test_two_defenders_outside_r_g_cover_every_candidate_together() -> None:
    # why the one-defender argument does not carry over: no defender of a team need be inside r_g at a spawn
    p, rs = PAPER_PARAMS, PAPER_PARAMS.spawn_radius
    angles = candidate_angles(wc.CANDIDATES)

    def uncapturable(defender: tuple[float, float]) -> set[int]:
        spawns = [(rs * math.cos(t), rs * math.sin(t)) for t in angles]
        return {k for k, s in enumerate(spawns) if earliest_capture_delay(p, defender, s) == math.inf}

    east, west = uncapturable((4.0, 0.0)), uncapturable((-4.0, 0.0))  # radius 4 > r_g = 2.667
    assert len(east) > 100 and len(west) > 100  # alone, each misses more than a quarter of the circle
    assert not east & west  # together they miss nothing


@pytest.mark.parametrize(("period", "full"), [(10.0, False), (14.8, False), (14.9, True)])
def test_one_defender_threshold_under_adversarial_arrivals(period: float, full: bool) -> None:
    # sharp at the cycle 14.857: below it at most about half the intruders; above it every one
    assert ring.single_defender_cycle(PAPER_PARAMS) == pytest.approx(14.857, abs=1e-3)
    spec = TrialSpec(
        PAPER_PARAMS, PeriodicArrivals(period, AdversarialAngles(359)), make_strategy("weighted_distance", 0.25), 600.0
    )
    s = run_trial(spec, np.random.default_rng(0)).summary
    if full:
        assert s["n_breached"] == s["n_escaped"] == 0
    else:
        assert s["capture_fraction"] <= 0.5 + 1.0 / s["n_arrived"]
