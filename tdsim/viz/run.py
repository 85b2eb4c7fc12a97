"""`plot_run`: every figure the tables of one run folder support (``tdsim plot OUT``)."""

from __future__ import annotations

from pathlib import Path

from tdsim.analysis import summaries as analysis
from tdsim.model.params import GameParams
from tdsim.viz.durations import fig_capture_vs_duration
from tdsim.viz.geometry import fig_geometry
from tdsim.viz.periods import fig_capture_vs_period, fig_differences_vs_period
from tdsim.viz.trajectories import fig_trajectories, trajectory_window


def _has(out: Path, table: str) -> bool:
    d = out / table
    return d.is_dir() and any(not f.name.startswith((".", "_")) for f in d.glob("*.parquet"))


def plot_run(
    out: str | Path,
    dest: str | Path,
    *,
    bound: bool = True,
    geometry: bool = False,
    start: float | None = None,
    end: float | None = None,
) -> list[Path]:
    """Draw every figure the tables in ``out`` support into ``dest``; returns the written files.

    * intruders table: Fig. 4 (capture fraction vs duration);
    * more than one arrival period: Fig. 5 (capture fraction vs period, with the bound) and,
      when Earliest Breach is among the strategies, the paired differences against it;
    * defender_path table: Fig. 6 (trajectories of trial 0 over the window ``start`` .. ``end``,
      `tdsim.viz.trajectories.trajectory_window`; a bad window raises `WindowError` before any
      figure is written).
    ``geometry=True`` adds Figs. 2-3 for the run's game parameters (if it has one set)
    and its smallest period.
    """
    root = Path(out)
    if not _has(root, "trials"):
        raise FileNotFoundError(f"results folder {str(root)!r} has no 'trials' table: not a tdsim results folder")
    written: list[Path] = []
    tr = analysis.load(root, "trials")
    trajectories = _has(root, "defender_path") and _has(root, "intruders")
    if trajectories:
        longest = tr.groupby("period")["horizon"].max()
        for period, horizon in zip(longest.index.to_numpy(float), longest.to_numpy(float), strict=True):
            trajectory_window(start, end, float(horizon), float(period))  # a bad window: nothing written
    if _has(root, "intruders"):
        written += fig_capture_vs_duration(root, dest)
    if tr["period"].nunique() > 1:
        written += fig_capture_vs_period(root, dest, bound=bound)
        written += fig_differences_vs_period(root, dest)
    if trajectories:
        written += fig_trajectories(root, dest, start=start, end=end)
    if geometry:
        params = analysis.game_parameters(root)
        if len(params) == 1:
            written += fig_geometry(
                GameParams(**params[0], check_assumption=False),
                dest,
                period=float(tr["period"].min()),
            )
    return written
