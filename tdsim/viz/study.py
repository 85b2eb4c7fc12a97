"""The study figure: capture fraction against the period for Earliest Breach, the tuned
waiting radius, the tuned declining threshold and rollout (95% error bars), with the chain upper
bound and the Lemma 1-2 lower bound; policies whose means coincide are named in a note."""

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
