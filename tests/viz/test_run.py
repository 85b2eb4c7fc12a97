"""tdsim.viz.run: plot_run draws what a run's tables support; the package's exports and old paths."""

from __future__ import annotations

import importlib
import inspect
import pkgutil
import warnings
from pathlib import Path
from typing import Any

import pytest

import tdsim.viz
from tdsim.model.params import GameParams
from tdsim.viz import plot_run
from tests.support.figure_checks import check_files, no_pyplot_figures


def test_plot_run_draws_what_the_tables_support(viz_run: Path, tmp_path: Path) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a bound that cannot be drawn only warns
        paths = plot_run(viz_run, tmp_path / "figs")
    check_files(
        paths,
        {
            "fig4_capture_vs_duration",
            "fig5_capture_vs_period",
            "fig5_paired_differences",
            "fig6_trajectories_T2",
            "fig6_trajectories_T4",
        },
    )
    no_pyplot_figures()


def test_plot_run_single_period_no_path(viz_single: Path, tmp_path: Path) -> None:
    check_files(plot_run(viz_single, tmp_path), {"fig4_capture_vs_duration"})


def test_plot_run_geometry_for_the_runs_game_and_smallest_period(
    viz_single: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    calls: list[tuple[GameParams, Any]] = []

    def record(params: GameParams, dest: Path, *, period: float) -> list[Path]:
        calls.append((params, period))
        return []

    monkeypatch.setattr("tdsim.viz.run.fig_geometry", record)
    monkeypatch.setattr("tdsim.viz.run.fig_capture_vs_duration", lambda out, dest: [])  # not under test here
    plot_run(viz_single, tmp_path, geometry=True)
    assert len(calls) == 1
    params, period = calls[0]
    assert (params.target_radius, params.sensing_radius, params.tsr_width, params.speed_ratio) == (4, 1, 5, 0.75)
    assert period == 2.0


def test_plot_run_rejects_non_results(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError, match="trials"):
        plot_run(tmp_path, tmp_path / "figs")


def test_the_package_exports_every_figure() -> None:
    """Every public fig_* of the figure modules (and plot_run) is importable from tdsim.viz."""
    drawn = set()
    for info in pkgutil.iter_modules(tdsim.viz.__path__):
        if info.name == "figures":
            continue  # the old path, an alias of the package
        mod = importlib.import_module(f"tdsim.viz.{info.name}")
        drawn |= {n for n, f in inspect.getmembers(mod, inspect.isfunction) if f.__module__ == mod.__name__}
    figures = {n for n in drawn if n.startswith("fig_")} | {"plot_run"}
    assert figures == {
        "fig_capturable_disagreement",
        "fig_capture_vs_duration",
        "fig_capture_vs_period",
        "fig_differences_vs_period",
        "fig_fast_share",
        "fig_geometry",
        "fig_sequential_fig5",
        "fig_sequential_map",
        "fig_smallest_team",
        "fig_study_periods",
        "fig_team_capture_vs_period",
        "fig_team_differences",
        "fig_trajectories",
        "fig_value_of_information",
        "plot_run",
    }
    assert figures <= set(tdsim.viz.__all__)
    assert all(hasattr(tdsim.viz, n) for n in tdsim.viz.__all__)


# the public names of the single module tdsim.plotting was before the split
OLD_PUBLIC = [
    "BOUND_COLOUR",
    "CAPTURE_CIRCLE_COLOUR",
    "DEFENDER_COLOUR",
    "DPI",
    "FIG5_W1_COLOUR",
    "OUTCOME_MARKERS",
    "TARGET_FACE",
    "TSR_EDGE",
    "TSR_FACE",
    "WEIGHTED_FAMILY",
    "WEIGHT_COLOURS",
    "arrival_kind",
    "fig_capture_vs_duration",
    "fig_capture_vs_period",
    "fig_differences_vs_period",
    "fig_geometry",
    "fig_trajectories",
    "plot_run",
    "strategy_label",
    "theta_max_profile",
    "weight_colour",
]


def test_the_package_keeps_the_old_module_s_names() -> None:
    # the old paths tdsim.plotting and tdsim.viz.figures give this package (tests/test_old_paths.py)
    assert [n for n in OLD_PUBLIC if not hasattr(tdsim.viz, n)] == []
