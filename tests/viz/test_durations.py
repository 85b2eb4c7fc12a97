"""tdsim.viz.durations: Fig. 4, capture fraction against the game duration."""

from __future__ import annotations

from pathlib import Path

import pytest

from tdsim.viz import durations
from tdsim.viz.durations import fig_capture_vs_duration
from tests.support.figure_checks import capture_saved, check_files


def test_one_panel_per_period_at_given_times(viz_run: Path, tmp_path: Path) -> None:
    paths = fig_capture_vs_duration(viz_run, tmp_path, times=[1.0, 5.0, 30.0], stem="fig4_given_times")
    check_files(paths, {"fig4_given_times"})


def test_coinciding_curves_are_named(viz_run: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Nearest Agent and Earliest Breach give the same curves in this run: the figure names them, once."""
    seen = capture_saved(monkeypatch, durations)
    fig_capture_vs_duration(viz_run, tmp_path)
    (fig,) = seen
    assert fig["legends"] == 1 and fig["legends_inside"]
    assert "in every panel: identical curves: w = 0 (Earliest Breach) and w = 1 (Nearest Agent)" in fig["suptitle"]
    assert fig["texts"] == []  # said under the title, not in each panel


def test_distinct_curves_get_no_note(viz_games: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    seen = capture_saved(monkeypatch, durations)
    fig_capture_vs_duration(viz_games, tmp_path)
    (fig,) = seen
    assert fig["legends_inside"]
    assert fig["texts"] == [] and "identical" not in fig["suptitle"] and "resolution" not in fig["suptitle"]
