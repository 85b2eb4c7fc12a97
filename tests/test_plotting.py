"""tdsim.viz: every figure is written (PNG and PDF, non-empty) from a tiny run."""

from __future__ import annotations

import warnings
from pathlib import Path

import pytest

from tdsim import viz as plotting
from tdsim.io.runner import execute
from tdsim.io.scenario import parse_scenario
from tdsim.model.params import PAPER_PARAMS
from tdsim.viz.geometry import _capturable_polygons
from tdsim.viz.periods import _bound_curves

SCENARIO = """
name: test-plotting
game: {target_radius: 4, sensing_radius: 1, tsr_width: 5, speed_ratio: 0.75}
arrivals: {process: periodic, period: [2, 4]}
defender: {strategy: [nearest_agent, earliest_breach]}
run: {horizon: 30, trials: 2, seed: 5}
record: [trials, intruders, defender_path, events]
"""

SINGLE = """
name: test-plotting-single
game: {target_radius: 4, sensing_radius: 1, tsr_width: 5, speed_ratio: 0.75}
arrivals: {process: periodic, period: 2}
defender: {strategy: weighted_distance, weight: [0.25, 0.5]}
run: {horizon: 30, trials: 2, seed: 5}
"""


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("plotting") / "run"
    execute(parse_scenario(SCENARIO), out, workers=1, progress=False)
    return out


@pytest.fixture(scope="module")
def single(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("plotting") / "single"
    execute(parse_scenario(SINGLE), out, workers=1, progress=False)
    return out


def _check_files(paths: list[Path], stems: set[str]) -> None:
    assert {p.stem for p in paths} == stems
    assert {p.suffix for p in paths} == {".png", ".pdf"}
    for p in paths:
        data = p.read_bytes()
        assert len(data) > 2000, p
        assert data.startswith(b"\x89PNG" if p.suffix == ".png" else b"%PDF"), p


def _no_pyplot_figures() -> None:
    import matplotlib.pyplot as plt

    assert plt.get_fignums() == []


def test_plot_run_draws_what_the_tables_support(run: Path, tmp_path: Path) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a missing tdsim.bounds only warns
        paths = plotting.plot_run(run, tmp_path / "figs")
    _check_files(
        paths,
        {
            "fig4_capture_vs_duration",
            "fig5_capture_vs_period",
            "fig5_paired_differences",
            "fig6_trajectories_T2",
            "fig6_trajectories_T4",
        },
    )
    _no_pyplot_figures()


def test_paired_differences_figure_needs_a_reference(single: Path, tmp_path: Path) -> None:
    """Without Earliest Breach among the strategies there is nothing to pair against."""
    assert plotting.fig_differences_vs_period(single, tmp_path) == []


def test_plot_run_single_period_no_path(single: Path, tmp_path: Path) -> None:
    paths = plotting.plot_run(single, tmp_path)
    _check_files(paths, {"fig4_capture_vs_duration"})


def test_plot_run_rejects_non_results(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError, match="trials"):
        plotting.plot_run(tmp_path, tmp_path / "figs")


def test_fig_capture_vs_period_without_bound(run: Path, tmp_path: Path) -> None:
    _check_files(plotting.fig_capture_vs_period(run, tmp_path, bound=False), {"fig5_capture_vs_period"})


def test_bound_curves_both_readings(run: Path) -> None:
    bounds = pytest.importorskip("tdsim.bounds")
    curves = _bound_curves(PAPER_PARAMS.as_dict(), [2.0, 4.0])
    assert [c[0] for c in curves] == ["full", "literal"]
    for reading, ts, vals, _ in curves:
        assert list(ts) == [2.0, 4.0]
        for t, v in zip(ts, vals, strict=True):
            assert v == pytest.approx(bounds.capture_fraction_lower_bound(PAPER_PARAMS, t, reading=reading))


def test_fig_trajectories_trial_fallback(run: Path, tmp_path: Path) -> None:
    paths = plotting.fig_trajectories(run, tmp_path, trial=99)  # not recorded: lowest trial
    _check_files(paths, {"fig6_trajectories_T2", "fig6_trajectories_T4"})


def test_fig_geometry(tmp_path: Path) -> None:
    paths = plotting.fig_geometry(PAPER_PARAMS, tmp_path, period=2.0, n_radii=40)
    _check_files(paths, {"fig2_engagement_surface", "fig3_capturable_set"})
    _no_pyplot_figures()


def test_capturable_polygons_split_on_gaps() -> None:
    import numpy as np

    r = np.linspace(1.0, 2.0, 6)
    tm = np.array([np.nan, 0.2, 0.3, np.nan, 0.4, 0.5])
    polys = _capturable_polygons(r, tm, n_arc=5)
    assert len(polys) == 2
    assert all(p.shape[1] == 2 for p in polys)


def test_labels_and_colours() -> None:
    assert plotting.strategy_label("weighted_distance", 0.0) == "w = 0 (Earliest Breach)"
    assert plotting.strategy_label("nearest_agent", 1.0) == "w = 1 (Nearest Agent)"
    assert plotting.strategy_label("earliest_engagement", float("nan")) == "earliest engagement"
    assert plotting.weight_colour("weighted_distance", 1.0) == plotting.WEIGHT_COLOURS[1.0]
    assert plotting.weight_colour("weighted_distance", 1.0, fig5=True) == plotting.FIG5_W1_COLOUR
    assert plotting.arrival_kind("periodic(T=2)") == "periodic"
    assert plotting.arrival_kind("batch(T=2,n=3)") == "batch(n=3)"
    assert plotting.arrival_kind("poisson(rate=0.5)") == "poisson"
