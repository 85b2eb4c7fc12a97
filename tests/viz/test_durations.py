"""tdsim.viz.durations: Fig. 4, capture fraction against the game duration."""

from __future__ import annotations

from pathlib import Path

from tdsim.viz.durations import fig_capture_vs_duration
from tests.support.figure_checks import check_files


def test_one_panel_per_period_at_given_times(viz_run: Path, tmp_path: Path) -> None:
    paths = fig_capture_vs_duration(viz_run, tmp_path, times=[1.0, 5.0, 30.0], stem="fig4_given_times")
    check_files(paths, {"fig4_given_times"})
