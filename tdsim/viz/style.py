"""The look shared by every figure: colours, labels, bare Agg figures and how they are saved, axes helpers.

Figures are drawn on bare `matplotlib.figure.Figure` objects with the Agg canvas: pyplot and
its global figure registry are never touched, so nothing stays open and importing a figure
module does not change the user's backend. `_save` writes ``DEST/<stem>.png`` and
``DEST/<stem>.pdf`` with fixed metadata (no creation date), so the same tables give the same bytes.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

WEIGHT_COLOURS: dict[float, str] = {
    0.0: "#00b4c8",  # cyan: Earliest Breach
    0.25: "#2ca02c",  # green
    0.5: "#e0a800",  # yellow / gold
    0.75: "#000000",  # black
    1.0: "#d62728",  # red: Nearest Agent (Fig. 4)
}
"""The paper's colours per weight (Fig. 4; Fig. 5 draws w = 1 in magenta)."""

FIG5_W1_COLOUR = "#c000c0"
BOUND_COLOUR = "#1f3fbf"
DEFENDER_COLOUR = "#1f5fd0"
CAPTURE_CIRCLE_COLOUR = "0.55"
TARGET_FACE = "#9ed99e"
TSR_FACE = "#e8d6bf"
TSR_EDGE = "#8c6a3f"

WEIGHTED_FAMILY = ("weighted_distance", "nearest_agent", "earliest_breach")
_OTHER_COLOURS = ("#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf")

DPI = 150


def _new_figure(width: float, height: float) -> Figure:
    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _save(fig: Figure, dest: str | Path, stem: str) -> list[Path]:
    """Write DEST/stem.png and DEST/stem.pdf; returns both paths."""
    d = Path(dest)
    d.mkdir(parents=True, exist_ok=True)
    paths = []
    for ext in ("png", "pdf"):
        p = d / f"{stem}.{ext}"
        meta: dict[str, Any] = {"Creator": "tdsim"} if ext == "png" else {"Creator": "tdsim", "CreationDate": None}
        fig.savefig(p, dpi=DPI, metadata=meta)
        paths.append(p)
    fig.clear()
    return paths


def _is_weighted(strategy: str) -> bool:
    return strategy in WEIGHTED_FAMILY


def strategy_label(strategy: str, weight: float) -> str:
    """'w = 0 (Earliest Breach)', 'w = 0.25', 'w = 1 (Nearest Agent)' or the strategy's name."""
    if _is_weighted(strategy) and not math.isnan(weight):
        s = f"w = {weight:g}"
        if weight == 0.0:
            s += " (Earliest Breach)"
        elif weight == 1.0:
            s += " (Nearest Agent)"
        return s
    name = strategy.replace("_", " ")
    return name if math.isnan(weight) else f"{name} (w = {weight:g})"


def weight_colour(strategy: str, weight: float, *, fig5: bool = False, index: int = 0) -> str:
    """The paper's colour for a weight; other weights on a cool-warm ramp; others by index."""
    if _is_weighted(strategy) and not math.isnan(weight):
        if fig5 and weight == 1.0:
            return FIG5_W1_COLOUR
        if weight in WEIGHT_COLOURS:
            return WEIGHT_COLOURS[weight]
        from matplotlib import colormaps

        r, g, b, _ = colormaps["viridis"](float(weight))
        return f"#{int(r * 255):02x}{int(g * 255):02x}{int(b * 255):02x}"
    return _OTHER_COLOURS[index % len(_OTHER_COLOURS)]


def arrival_kind(label: str) -> str:
    """The arrival process without its period or rate: 'periodic(T=2)' -> 'periodic'."""
    m = re.fullmatch(r"\s*([A-Za-z_]+)\((.*)\)\s*", str(label))
    if not m:
        return str(label)
    rest = [a for a in m.group(2).split(",") if a.strip() and not re.match(r"\s*(T|rate)\s*=", a)]
    return m.group(1) + (f"({','.join(rest)})" if rest else "")


def _legend_columns(fig: Figure, labels: list[str], fontsize: float, most: int = 5) -> int:
    """Columns for a figure legend so that it fits the figure's width (rough text metrics)."""
    width_pt = fig.get_figwidth() * 72.0
    longest = max((len(x) for x in labels), default=10)
    per = 0.55 * fontsize * longest + 3.5 * fontsize
    return max(1, min(most, len(labels), int(width_pt // per)))


def _log_time_axis(ax: Axes, t0: float, t1: float) -> None:
    """Log x axis on [t0, t1] with plain-number tick labels (2, 10, 200, ...)."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    ax.set_xscale("log")
    ax.set_xlim(t0, t1)
    plain = FuncFormatter(lambda v, _: f"{v:g}")
    ax.xaxis.set_major_locator(LogLocator(base=10.0))
    ax.xaxis.set_major_formatter(plain)
    if t1 / t0 < 100.0:  # at most two decades: label 2 and 5 between the powers of ten
        ax.xaxis.set_minor_locator(LogLocator(base=10.0, subs=(2.0, 5.0)))
        ax.xaxis.set_minor_formatter(plain)
    else:
        ax.xaxis.set_minor_formatter(NullFormatter())
    ax.grid(True, which="major", alpha=0.35)


def _coincide(curves: list[np.ndarray]) -> bool:
    """Do at least two curves exist and agree exactly (same x, same y, NaN equal to NaN)?"""
    if len(curves) < 2:
        return False
    a = curves[0]
    return all(c.shape == a.shape and np.allclose(c, a, rtol=0.0, atol=1e-12, equal_nan=True) for c in curves[1:])


def _ntrials_text(ns: Iterable[int]) -> str:
    vals = sorted(set(int(n) for n in ns))
    if not vals:
        return "no trials"
    if len(vals) == 1:
        return f"{vals[0]} trial{'s' if vals[0] != 1 else ''} per cell"
    return f"{vals[0]}-{vals[-1]} trials per cell"


def _dodge_step(periods: list[float], n_series: int, share: float) -> float:
    """Horizontal offset between neighbouring series at one period: ``share`` of the period spacing."""
    spacing = float(np.min(np.diff(periods))) if len(periods) > 1 else 1.0
    return share * spacing / max(1, n_series - 1) if n_series > 1 else 0.0


def _errorbar_by_period(ax: Axes, s: pd.DataFrame, shift: float, style: dict[str, Any], label: str, lw: float) -> None:
    """One series of means with their 95% bars against the period, shifted by ``shift``."""
    ax.errorbar(
        s["period"].to_numpy(dtype=float) + shift,
        s["mean"],
        yerr=s["ci95"].fillna(0.0).to_numpy(dtype=float),
        color=style["color"],
        linestyle=style["linestyle"],
        marker=style["marker"],
        ms=4,
        lw=lw,
        capsize=2.5,
        elinewidth=0.9,
        label=label,
    )
