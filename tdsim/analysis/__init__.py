"""Analysis of result tables: summaries with intervals, paired differences, the reproduction's tables."""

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
    "capture_fraction_over_time",
    "cell_summary",
    "default_times",
    "format_summary",
    "game_parameters",
    "load",
    "outcome_shares",
    "paired_differences",
    "period_summary",
    "summarize_over_time",
]
