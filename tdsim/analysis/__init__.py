"""Analysis of result tables: summaries with intervals, paired differences, the reproduction's tables,
exact positions of every body at any instant."""

from tdsim.analysis.positions import Paths, PathsError, Positions, load_paths, positions
from tdsim.analysis.summaries import (
    CELL_COLUMNS,
    GAME_COLUMNS,
    LABELS,
    OUTCOMES,
    capture_fraction_over_time,
    cell_summary,
    default_times,
    format_summary,
    game_parameters,
    load,
    outcome_shares,
    paired_differences,
    period_summary,
    summarize_over_time,
)

__all__ = [
    "CELL_COLUMNS",
    "GAME_COLUMNS",
    "LABELS",
    "OUTCOMES",
    "Paths",
    "PathsError",
    "Positions",
    "capture_fraction_over_time",
    "cell_summary",
    "default_times",
    "format_summary",
    "game_parameters",
    "load",
    "load_paths",
    "outcome_shares",
    "paired_differences",
    "period_summary",
    "positions",
    "summarize_over_time",
]
