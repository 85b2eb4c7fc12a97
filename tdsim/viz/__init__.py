"""Views: the figures of the paper's section VI, from result tables (and the model's closed forms), never a live game.

Every ``fig_*`` function writes ``DEST/<stem>.png`` and ``DEST/<stem>.pdf`` and returns the
written paths. One module per figure family:

* `tdsim.viz.durations`: `fig_capture_vs_duration` (paper Fig. 4), capture fraction up to
  time t against t;
* `tdsim.viz.periods`: `fig_capture_vs_period` (Fig. 5, with the Lemma 1/2 lower bound) and
  `fig_differences_vs_period` (each strategy minus Earliest Breach, paired by trial);
* `tdsim.viz.trajectories`: `fig_trajectories` (Fig. 6), one trial's paths over a time window;
* `tdsim.viz.geometry`: `fig_geometry` (Figs. 2 and 3), the engagement surface and Omega_cap;
* `tdsim.viz.capturable`: `fig_capturable_disagreement`, Omega_cap as Eq. (7)'s interval against
  the solvers' capturability;
* `tdsim.viz.teams`: the team study: `fig_team_capture_vs_period`, `fig_team_differences`,
  `fig_smallest_team` (against the ring argument of `tdsim.model.ring`), `fig_fast_share`;
* `tdsim.viz.sequential`: the sequential-arrivals paper: `fig_sequential_fig5` (its Fig. 5 against
  eq. 13) and `fig_sequential_map` (Figs. 6 and 7, closed form and simulation);
* `tdsim.viz.run`: `plot_run`, whatever the tables of a run folder support (``tdsim plot OUT``).

Seeing one game from its recorded paths: `tdsim.viz.animate` (``tdsim animate``: GIF or MP4, each
frame at its exact instant) and `tdsim.viz.replay` (``tdsim replay``: the self-contained HTML page).

Shared helpers: `tdsim.viz.style` (colours, labels, figure creation and saving, axes),
`tdsim.viz.series` (the lines of a result figure), `tdsim.viz.arena` (target, TSR, capture circle).
A figure whose curves coincide says which (`tdsim.viz.style.coincidence_note`).
"""

from tdsim.viz.capturable import fig_capturable_disagreement
from tdsim.viz.durations import fig_capture_vs_duration
from tdsim.viz.geometry import fig_geometry, theta_max_profile
from tdsim.viz.periods import fig_capture_vs_period, fig_differences_vs_period
from tdsim.viz.run import plot_run
from tdsim.viz.sequential import fig_sequential_fig5, fig_sequential_map
from tdsim.viz.study import fig_study_periods, fig_value_of_information
from tdsim.viz.style import (
    BOUND_COLOUR,
    CAPTURE_CIRCLE_COLOUR,
    DEFENDER_COLOUR,
    DPI,
    FIG5_W1_COLOUR,
    TARGET_FACE,
    TSR_EDGE,
    TSR_FACE,
    WEIGHT_COLOURS,
    WEIGHTED_FAMILY,
    arrival_kind,
    strategy_label,
    weight_colour,
)
from tdsim.viz.teams import fig_fast_share, fig_smallest_team, fig_team_capture_vs_period, fig_team_differences
from tdsim.viz.trajectories import OUTCOME_MARKERS, fig_trajectories

__all__ = [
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
    "strategy_label",
    "theta_max_profile",
    "weight_colour",
]
