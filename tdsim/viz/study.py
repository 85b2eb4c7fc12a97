"""The issue-17 study figure: capture fraction against the period for Earliest Breach, the best
waiting radius and the best declining threshold (95% error bars), with the Lemma 1-2 lower bound."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure


def fig_study_periods(tables: dict[str, pd.DataFrame], path: Path) -> Path:
    """Draw the study's capture fraction against T from `tdsim.studies.study.study_tables`."""
    fig = Figure(figsize=(7.0, 4.5))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    series = (
        ("earliest_breach", "Earliest Breach", -0.15),
        ("wait_best", "best idle radius", 0.0),
        ("decline_best", "best declining threshold", 0.15),
    )
    for key, label, dx in series:
        tab = tables[key]
        ax.errorbar(tab["period"] + dx, tab["mean"], yerr=tab["ci95"], marker="o", ms=3, capsize=2, label=label)
    low = tables["lower_bound"]
    ax.plot(low["period"], low["bound"], "k--", lw=1, label="lower bound (Lemmas 1-2)")
    ax.set_xlabel("arrival period T")
    ax.set_ylabel("capture fraction")
    ax.set_ylim(0, 1.02)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120, bbox_inches="tight")
    return path
