"""tdsim.viz.teams: the team figures name the lines that coincide (a team of one assigns the same way)."""

from __future__ import annotations

import math
from pathlib import Path

import pandas as pd
import pytest

from tdsim.viz import teams as views
from tests.support.figure_checks import capture_saved


def _trials(captures: dict[tuple[int, str], list[int]], period: float = 2.0) -> pd.DataFrame:
    """A trials table: for each (team size, assignment) one row per trial with that many captures of 10."""
    rows = []
    for (size, assignment), per_trial in captures.items():
        for trial, captured in enumerate(per_trial):
            rows.append(
                {
                    "scenario": "s", "cell": f"{size}-{assignment}", "strategy": "weighted_distance", "weight": 0.25,
                    "period": period, "trial": trial, "seed": 7, "planner": "safe", "replan": "capture",
                    "arrivals": f"periodic(T={period:g})", "target_radius": 4.0, "sensing_radius": 1.0,
                    "tsr_width": 5.0, "speed_ratio": 0.75, "team_size": size, "assignment": assignment,
                    "contact": "pair", "idle_radius": math.nan, "decline_threshold": math.nan, "horizon": 100.0,
                    "n_arrived": 10, "n_captured": captured, "n_breached": 10 - captured, "n_escaped": 0,
                    "n_active": 0, "capture_fraction": captured / 10,
                }
            )  # fmt: skip
    return pd.DataFrame(rows)


def test_a_team_of_one_assigns_the_same_way_and_the_figure_says_so(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    same = {
        (1, "independent"): [4, 6, 5],
        (1, "optimal"): [4, 6, 5],
        (2, "independent"): [8, 9, 9],
        (2, "optimal"): [9, 10, 10],
    }
    tab = pd.concat([_trials(same, 2.0), _trials(same, 4.0)], ignore_index=True)
    seen = capture_saved(monkeypatch, views)
    views.fig_team_capture_vs_period(tab, tmp_path)
    views.fig_team_differences(tab, tmp_path)
    capture, differences = seen
    assert capture["texts"] == ["identical lines: 1 defender, independent and 1 defender, optimal"]
    assert differences["texts"] == [
        "identical series: zero (no difference) and 1 defender, contact pair"
    ]  # on the zero line


def test_distinct_team_lines_get_no_note(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    other = {
        (1, "independent"): [4, 6, 5],
        (1, "optimal"): [6, 6, 9],
        (2, "independent"): [8, 9, 9],
        (2, "optimal"): [9, 10, 10],
    }
    tab = pd.concat([_trials(other, 2.0), _trials(other, 4.0)], ignore_index=True)
    seen = capture_saved(monkeypatch, views)
    views.fig_team_capture_vs_period(tab, tmp_path)
    views.fig_team_differences(tab, tmp_path)
    assert [s["texts"] for s in seen] == [[], []]
