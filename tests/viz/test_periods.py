"""tdsim.viz.periods: Fig. 5 (capture fraction against the period, with the bound) and the paired differences."""

from __future__ import annotations

import warnings
from pathlib import Path

import pytest

from tdsim.model import bounds
from tdsim.model.params import PAPER_PARAMS
from tdsim.viz import periods
from tdsim.viz.periods import _bound_curves, fig_capture_vs_period, fig_differences_vs_period
from tests.support.figure_checks import capture_saved, check_files


def test_fig_capture_vs_period_without_bound(viz_run: Path, tmp_path: Path) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # bound=False: nothing to warn about
        paths = fig_capture_vs_period(viz_run, tmp_path, bound=False)
    check_files(paths, {"fig5_capture_vs_period"})


def test_bound_curves_both_readings() -> None:
    curves = _bound_curves(PAPER_PARAMS.as_dict(), [4.0, 2.0, 2.0])
    assert [(c[0], c[3]) for c in curves] == [("full", "--"), ("literal", ":")]
    for reading, ts, vals, _ in curves:
        assert list(ts) == [2.0, 4.0]  # sorted, each period once
        for t, v in zip(ts, vals, strict=True):
            assert v == bounds.capture_fraction_lower_bound(PAPER_PARAMS, t, reading=reading)


def test_a_bound_that_cannot_be_evaluated_is_left_out_with_a_warning(monkeypatch: pytest.MonkeyPatch) -> None:
    real = bounds.capture_fraction_lower_bound

    def only_full(p: object, t: float, reading: str = "full") -> float:
        if reading == "literal":
            raise ValueError("no literal reading here")
        return real(p, t, reading=reading)  # type: ignore[arg-type]

    monkeypatch.setattr(bounds, "capture_fraction_lower_bound", only_full)
    with pytest.warns(UserWarning, match=r"reading='literal'.*no literal reading here"):
        curves = _bound_curves(PAPER_PARAMS.as_dict(), [2.0])
    assert [c[0] for c in curves] == ["full"]


def test_paired_differences_figure_needs_a_reference(viz_single: Path, tmp_path: Path) -> None:
    """Without Earliest Breach among the strategies there is nothing to pair against."""
    assert fig_differences_vs_period(viz_single, tmp_path) == []
    assert list(tmp_path.iterdir()) == []


def test_coinciding_series_are_named(viz_run: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    seen = capture_saved(monkeypatch, periods)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        fig_capture_vs_period(viz_run, tmp_path)
        fig_differences_vs_period(viz_run, tmp_path)
    means, diffs = seen
    assert means["legends_inside"] and diffs["legends_inside"]
    assert means["texts"] == ["identical series: w = 0 (Earliest Breach) and w = 1 (Nearest Agent)"]
    # zero differences lie on the reference line
    assert diffs["texts"] == ["identical series: Earliest Breach (reference) and w = 1 (Nearest Agent)"]


def test_distinct_series_get_no_note(viz_games: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    seen = capture_saved(monkeypatch, periods)
    fig_capture_vs_period(viz_games, tmp_path, bound=False)
    (fig,) = seen
    assert fig["legends_inside"] and fig["texts"] == []
