"""The study figures: capture fraction against the period for Earliest Breach, the tuned
waiting radius, the tuned declining threshold and rollout (95% error bars), with the chain upper
bound and the Lemma 1-2 lower bound (policies whose means coincide are named in a note); and the
value of information, capture fraction against warning time."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from tdsim.viz.style import _note, coincidence_note


def fig_study_periods(tables: dict[str, Any], path: Path) -> Path:
    """Draw the study's capture fraction against T from `tdsim.studies.study.study_tables`."""
    fig = Figure(figsize=(7.0, 4.5))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    series = (
        ("earliest_breach", "Earliest Breach", -0.2),
        ("best_wait", "tuned idle radius", -0.07),
        ("best_decline", "tuned declining threshold", 0.07),
        ("rollout", "rollout", 0.2),
    )
    periodic: dict[str, pd.DataFrame] = tables["periodic"]
    drawn: dict[str, np.ndarray] = {}
    for key, label, dx in series:
        tab = periodic.get(key)
        if tab is None or tab.empty:
            continue
        ax.errorbar(tab["period"] + dx, tab["mean"], yerr=tab["ci95"], marker="o", ms=3, capsize=2, label=label)
        drawn[label] = tab[["period", "mean"]].to_numpy(dtype=float)
    up = periodic.get("upper_bound")
    if up is not None and not up.empty:
        ax.errorbar(up["period"], up["mean"], yerr=up["ci95"], fmt="k:", lw=1, capsize=2, label="upper bound (chain)")
    low = tables["lower_bound"]
    ax.plot(low["period"], low["bound"], "k--", lw=1, label="lower bound (Lemmas 1-2)")
    ax.set_xlabel("arrival period T")
    ax.set_ylabel("capture fraction")
    ax.set_ylim(0, 1.02)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    _note(ax, coincidence_note(drawn, 1.02, what="policies"))
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120, bbox_inches="tight")
    return path


def fig_value_of_information(information: pd.DataFrame, path: Path) -> Path:
    """Capture fraction against warning time (in multiples of T) from
    `tdsim.studies.study_offline.value_of_information`: Earliest Breach solid, rollout dashed, one
    colour per period (at most six periods, spread over the range), 95% error bars. Without warning
    time in the game only the points at 0 are drawn, and the figure says so."""
    fig = Figure(figsize=(7.0, 4.5))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    periods = sorted(set(information["period"])) if not information.empty else []
    if len(periods) > 6:
        # the periods with rollout first, then others spread over the range
        chosen = sorted(set(information.loc[information["label"] == "rollout", "period"]))[:6]
        rest = [t for t in periods if t not in chosen]
        k = 6 - len(chosen)
        chosen += [rest[round(i * (len(rest) - 1) / max(1, k - 1))] for i in range(k)] if k > 0 and rest else []
        periods = sorted(set(chosen))
    for i, t in enumerate(periods):
        colour = f"C{i}"
        for label, style, name in (("earliest_breach", "-", "Earliest Breach"), ("rollout", "--", "rollout")):
            g = information[(information["period"] == t) & (information["label"] == label)].sort_values("warning")
            if g.empty:
                continue
            ax.errorbar(
                g["warning"],
                g["mean"],
                yerr=g["ci95"],
                fmt=style,
                color=colour,
                marker="o",
                ms=3,
                capsize=2,
                label=f"T = {t:g}, {name}",
            )
    ax.set_xlabel("warning time w / T")
    ax.set_ylabel("capture fraction")
    ax.set_ylim(0, 1.02)
    ax.grid(alpha=0.3)
    if periods:
        ax.legend(loc="center left", bbox_to_anchor=(1.02, 0.5), fontsize=7)
    if information.empty or information["warning"].max() == 0:
        _note(ax, "no warning time in this game: only w = 0")
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120, bbox_inches="tight")
    return path
