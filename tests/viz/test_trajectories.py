"""tdsim.viz.trajectories: Fig. 6, one trial's paths, and where each intruder left its ray."""

from __future__ import annotations

import math
from pathlib import Path

import pandas as pd
import pytest

from tdsim.model.params import GameParams
from tdsim.viz.trajectories import _departure_points, fig_trajectories
from tests.support.figure_checks import check_files

NAN = float("nan")


def test_fig_trajectories_trial_fallback(viz_run: Path, tmp_path: Path) -> None:
    paths = fig_trajectories(viz_run, tmp_path, trial=99)  # not recorded: lowest trial
    check_files(paths, {"fig6_trajectories_T2", "fig6_trajectories_T4"})


def test_departure_points() -> None:
    """Engaged: on its ray at the engagement; sensed: the last sensed event, else the first contact."""
    p = GameParams(target_radius=4.0, sensing_radius=1.0, tsr_width=5.0, speed_ratio=0.75)
    rs = p.spawn_radius
    rows = [
        # intruder, theta_arrival, t_arrival, t_sensed, t_engaged, x_end, y_end
        (0, 0.0, 0.0, NAN, NAN, 4.0, 0.0),  # breached straight down its ray
        (1, math.pi / 2, 1.0, 2.0, 3.0, 1.0, 4.0),  # the defender's target, engaged at t = 3
        (2, math.pi, 0.0, 1.0, NAN, -4.0, 1.0),  # sensed twice: the later event wins
        (3, -math.pi / 2, 0.0, 2.0, NAN, 0.5, -4.0),  # sensed, no event log entry
        (4, 0.5, 0.0, NAN, NAN, NAN, NAN),  # no end point
        (5, 0.5, 0.0, NAN, NAN, 1.0, 1.0),  # off its ray with no contact recorded
    ]
    cols = ["intruder", "theta_arrival", "t_arrival", "t_sensed", "t_engaged", "x_end", "y_end"]
    intr = pd.DataFrame(rows, columns=cols)
    events = pd.DataFrame(
        {
            "kind": ["sensed", "captured", "sensed"],
            "intruder": [2, 1, 2],
            "t": [3.0, 4.0, 2.0],
            "x": [-5.5, 0.0, -6.0],
            "y": [0.7, 0.0, 0.5],
        }
    )
    got = _departure_points(intr, events, p)
    assert got[0] is None and got[4] is None and got[5] is None
    r1 = rs - 0.75 * (3.0 - 1.0)
    assert got[1] == pytest.approx((r1 * math.cos(math.pi / 2), r1))
    assert got[2] == (-5.5, 0.7)
    assert got[3] == pytest.approx((0.0, -(rs - 0.75 * 2.0)))
    # without the event log the first contact stands in for the last one
    r2 = rs - 0.75 * 1.0
    assert _departure_points(intr, None, p)[2] == pytest.approx((-r2, r2 * math.sin(math.pi)))
