"""Paper Fig. 4: capture fraction up to time t against the game duration t, from the intruders table.

One line per weight (log time axis) with a 95% band over trials; one panel per arrival period.
Curves that lie on top of each other are named in a note on their panel (`style.coincidence_note`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.lines import Line2D

from tdsim.analysis import summaries as analysis
from tdsim.viz.series import _cell_attrs, _Series
from tdsim.viz.style import (
    _fit_legend,
    _log_time_axis,
    _new_figure,
    _note,
    _ntrials_text,
    _save,
    _wrap,
    coincidence_note,
)


def fig_capture_vs_duration(
    out: str | Path,
    dest: str | Path,
    times: Sequence[float] | np.ndarray | None = None,
    stem: str = "fig4_capture_vs_duration",
) -> list[Path]:
    """Capture fraction up to time t vs game duration t (log axis), one line per weight.

    Mean over trials with a 95% band (`analysis.summarize_over_time`); one panel
    per arrival period.
    """
    attrs = _cell_attrs(out)
    summ = analysis.summarize_over_time(analysis.capture_fraction_over_time(out, times))
    summ = summ.merge(attrs.drop(columns=["strategy", "weight", "period", "planner", "replan"]), on="cell", how="left")
    series = _Series(attrs)
    periods = sorted(summ["period"].unique())
    ncols = min(len(periods), 4)
    nrows = math.ceil(len(periods) / ncols)
    single = len(periods) == 1
    fig = _new_figure(6.4 if single else 3.6 * ncols, 4.4 if single else 2.9 * nrows + 0.9)
    axes = fig.subplots(nrows, ncols, squeeze=False, sharey=True)
    handles: dict[str, Line2D] = {}
    means_by_panel: list[dict[str, np.ndarray]] = []
    for ax, period in zip(axes.flat, periods, strict=False):
        sub = summ[summ["period"] == period]
        means: dict[str, np.ndarray] = {}
        for key in series.keys:
            s = series.select(sub, key).sort_values("t")
            if s.empty:
                continue
            means[series.label(key)] = s[["t", "mean"]].to_numpy(dtype=float)
            st = series.style(key)
            st.pop("marker")
            (line,) = ax.plot(s["t"], s["mean"], lw=1.6, drawstyle="steps-post", label=series.label(key), **st)
            if s["ci95"].notna().any():
                ax.fill_between(s["t"], s["lo"], s["hi"], color=st["color"], alpha=0.18, lw=0, step="post")
            handles.setdefault(series.label(key), line)
        _log_time_axis(ax, float(sub["t"].min()), float(sub["t"].max()))
        means_by_panel.append(means)
        if not single:
            ax.set_title(f"T = {period:g}", fontsize=10)
    for ax in axes.flat[len(periods) :]:
        ax.set_visible(False)
    ymax = float(np.nanmax(summ[["mean", "hi"]].to_numpy())) if summ["mean"].notna().any() else 1.0
    top = min(1.02, max(0.1, 1.1 * ymax))
    for ax in axes.flat[: len(periods)]:
        ax.set_ylim(0.0, top)
    for ax in axes[-1, :]:
        ax.set_xlabel("game duration t")
    for ax in axes[:, 0]:
        ax.set_ylabel("capture fraction up to t")
    notes = [coincidence_note(means, top, what="curves") for means in means_by_panel]
    shared = notes[0] if not single and len(set(notes)) == 1 else None  # said once, under the title
    horizon = float(summ["t"].max())
    ntr = _ntrials_text(analysis.load(out, "trials").groupby("cell").size())
    if summ["ci95"].notna().any():
        ntr += ", mean ± 95% CI"
    if single:
        title = f"Capture fraction vs game duration (T = {periods[0]:g}, {ntr})"
        axes[0, 0].set_title(title, fontsize=10)
        axes[0, 0].legend(handles=list(handles.values()), fontsize=8, loc="lower right", framealpha=0.9)
    else:
        head = f"Capture fraction vs game duration, horizon {horizon:g} ({ntr})"
        if shared:
            head += "\nin every panel: " + _wrap(shared, fig.get_figwidth(), 9.0)
        fig.suptitle(head, fontsize=11 if not shared else 10)
        _fit_legend(fig, list(handles.values()), fontsize=8.0)
    if shared is None:
        for ax, note in zip(axes.flat, notes, strict=False):
            _note(ax, note)  # after the legend: the note takes the emptiest corner
    return _save(fig, dest, stem)
