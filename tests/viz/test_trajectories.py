"""tdsim.viz.trajectories: Fig. 6, one trial's paths, and where each intruder left its ray."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from tdsim import analysis
from tdsim.model.params import GameParams
from tdsim.viz import trajectories
from tdsim.viz.trajectories import (
    WindowError,
    _defender_polylines,
    _departure_points,
    _identical_panels,
    _in_window,
    fig_trajectories,
    trajectory_window,
)
from tests.support import synthetic_game as sg
from tests.support.figure_checks import capture_saved, check_files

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


# --- the time window --------------------------------------------------------------------------


def test_trajectory_window_defaults() -> None:
    assert trajectory_window(None, None, 1000.0, 2.0) == (0.0, 20.0)  # ten periods: the paper's t <= 20 at T = 2
    assert trajectory_window(None, None, 15.0, 2.0) == (0.0, 15.0)  # a shorter game: all of it
    assert trajectory_window(500.0, None, 1000.0, 4.0) == (500.0, 540.0)
    assert trajectory_window(995.0, None, 1000.0, 2.0) == (995.0, 1000.0)
    assert trajectory_window(None, None, 1000.0, NAN) == (0.0, 20.0)  # no period: 20 time units
    assert trajectory_window(3.0, 7.5, 20.0, 2.0) == (3.0, 7.5)
    assert trajectory_window(0.0, 20.0, 20.0, 2.0) == (0.0, 20.0)


@pytest.mark.parametrize(
    ("start", "end", "match"),
    [
        (-1.0, None, r"--start=-1\.0: must be a number in \[0, 20\)"),
        (20.0, None, r"--start=20\.0: must be a number in \[0, 20\)"),
        (NAN, None, r"--start=nan"),
        (5.0, 5.0, r"--end=5\.0: must be a number in \(5, 20\] \(after --start"),
        (5.0, 2.0, r"--end=2\.0: must be a number in \(5, 20\]"),
        (None, 20.5, r"--end=20\.5: must be a number in \(0, 20\]"),
        (None, math.inf, r"--end=inf"),
    ],
)
def test_trajectory_window_refuses_bad_windows(start: float | None, end: float | None, match: str) -> None:
    with pytest.raises(WindowError, match=match):
        trajectory_window(start, end, 20.0, 2.0)


def test_defender_path_over_a_window_is_exact(tmp_path: Path) -> None:
    """The clipped path starts and ends at the defender's exact positions and keeps every joint between."""
    out = sg.write(tmp_path / "synthetic")
    path = analysis.load(out, "defender_path")
    for start, end in ((0.0, 20.0), (5.0, 7.0), (4.0, 9.5), (1.0, 3.0)):
        (line,) = _defender_polylines(path, start, end)
        joints = [t for t in path["t_start"] if start < t < end]
        want = [analysis.positions(out, None, None, t).defenders[0] for t in (start, *joints, end)]
        assert np.allclose(line, want, rtol=0.0, atol=1e-12), (start, end)


def test_window_keeps_the_intruders_in_play(tmp_path: Path) -> None:
    intr = analysis.load(sg.write(tmp_path / "synthetic"), "intruders")
    # ends 8, 8.67, 11.39, 12.21, active, active; arrivals 0, 2, 4, 6, 16, 18
    assert _in_window(intr, 0.0, 20.0)["intruder"].tolist() == [0, 1, 2, 3, 4, 5]
    assert _in_window(intr, 8.5, 15.0)["intruder"].tolist() == [1, 2, 3]
    assert _in_window(intr, 12.5, 16.0)["intruder"].tolist() == [4]  # arrives at the window's end
    assert _in_window(intr, 0.0, 1.0)["intruder"].tolist() == [0]


def test_default_window_figure_legend_inside(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A one-panel figure (the narrowest) of a longer game: the default window, the legend inside the figure."""
    out = sg.write(tmp_path / "synthetic")
    seen = capture_saved(monkeypatch, trajectories)
    check_files(fig_trajectories(out, tmp_path / "a", end=12.0), {"fig6_trajectories"})
    check_files(fig_trajectories(out, tmp_path / "b"), {"fig6_trajectories"})
    windowed, whole = seen
    assert windowed["legends"] == 1 and windowed["legends_inside"]
    assert "defender over t = 0 .. 12 of 20" in windowed["suptitle"]
    # arrivals 0, 2, 4, 6; fates by t = 12: the capture at 8, the breaches at 8.67 and 11.39 (the escape is at 12.21)
    assert "t = 0 .. 12: 1 captured, 2 breached of 4 arrived" in windowed["titles"][0]
    assert whole["legends"] == 1 and whole["legends_inside"]
    assert "defender over" not in whole["suptitle"]  # the whole game (ten periods is the horizon 20)


def test_identical_panels_are_named(viz_run: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Nearest Agent and Earliest Breach fly the same game in this run: the figure says so."""
    seen = capture_saved(monkeypatch, trajectories)
    fig_trajectories(viz_run, tmp_path)
    assert len(seen) == 2 and all(s["legends_inside"] for s in seen)
    for s in seen:
        assert "panels w = 1 (Nearest Agent) and w = 0 (Earliest Breach) are identical" in s["suptitle"]


def test_identical_panels_note() -> None:
    a, b = np.array([0.0, 1.0, 2.0]), np.array([0.0, 1.0, 2.5])
    assert _identical_panels(["A"], [a], 20.0) is None
    assert _identical_panels(["A", "B"], [a, b], 20.0) is None  # 0.5 apart: more than 1/200 of 20
    assert _identical_panels(["A", "B"], [a, a.copy()], 20.0) == (
        "panels A and B are identical (same defender path, same intruders and fates)"
    )
    assert "the same within plotting resolution" in str(_identical_panels(["A", "B"], [a, b], 200.0))
    assert _identical_panels(["A", "B"], [a, a[:2]], 20.0) is None  # different intruders drawn


def test_plot_command_window_options(viz_run: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from typer.testing import CliRunner

    from tdsim.cli import app

    dest = tmp_path / "figs"
    bad = CliRunner().invoke(app, ["plot", str(viz_run), "--out", str(dest), "--start", "10", "--end", "4"])
    assert bad.exit_code == 2
    assert "error: --end=4.0: must be a number in (10, 30]" in bad.stderr
    assert not dest.exists()  # refused before any figure is written
    calls: list[dict[str, object]] = []
    monkeypatch.setattr("tdsim.viz.plot_run", lambda out, dest, **kw: calls.append(kw) or [dest / "x.png"])
    good = CliRunner().invoke(app, ["plot", str(viz_run), "--out", str(dest), "--start", "4", "--end", "12"])
    assert good.exit_code == 0, good.stderr
    assert calls == [{"start": 4.0, "end": 12.0}]
    assert str(dest / "x.png") in good.stdout


def test_plot_command_says_when_the_window_has_nothing_to_choose(viz_single: Path, tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from tdsim.cli import app

    res = CliRunner().invoke(app, ["plot", str(viz_single), "--out", str(tmp_path), "--end", "10"])
    assert res.exit_code == 0, res.stderr
    assert "note: --start/--end choose the trajectory figures' window; this run has none" in res.stderr
