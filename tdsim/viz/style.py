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


PLOT_RESOLUTION = 1.0 / 200.0
"""Two curves closer than this share of their axis' span (about 2.5 pixels on a 500-pixel axis,
less than a drawn line's width) coincide on the page."""

_EXACT = 1e-12


def _gap(a: np.ndarray, b: np.ndarray) -> float:
    """The largest difference between two curves (inf when their shapes or NaNs differ)."""
    if a.shape != b.shape or not np.array_equal(np.isnan(a), np.isnan(b)):
        return math.inf
    d = np.abs(a - b)[~np.isnan(a)]
    return float(d.max()) if d.size else 0.0


def _linked_groups(names: list[str], close: np.ndarray) -> list[list[str]]:
    """Groups of two or more names joined by ``close[i, j]`` (single linkage), in first-name order."""
    parent = list(range(len(names)))

    def root(i: int) -> int:
        while parent[i] != i:
            i = parent[i]
        return i

    for i in range(len(names)):
        for j in range(i + 1, len(names)):
            if close[i, j]:
                parent[root(j)] = root(i)
    groups: dict[int, list[str]] = {}
    for i, n in enumerate(names):
        groups.setdefault(root(i), []).append(n)
    return [g for g in groups.values() if len(g) > 1]


def _and(names: list[str]) -> str:
    return names[0] if len(names) == 1 else ", ".join(names[:-1]) + " and " + names[-1]


def coincidence_note(curves: dict[str, np.ndarray], span: float, *, what: str = "curves") -> str | None:
    """Which curves coincide, as a note for the figure (None when no two do).

    ``curves`` maps a legend label to its drawn values (x and y stacked; NaN where nothing is
    drawn). Curves within ``PLOT_RESOLUTION * span`` of each other everywhere coincide on the page;
    the note says which are identical (to 1e-12) and which agree only within that resolution, so a
    reader who sees fewer lines than the legend lists knows which lie on top of which.
    """
    names = list(curves)
    if len(names) < 2:
        return None
    arrays = [np.asarray(curves[n], dtype=float) for n in names]
    gaps = np.array([[_gap(a, b) for b in arrays] for a in arrays])
    tol = PLOT_RESOLUTION * span
    near = _linked_groups(names, gaps <= tol)
    if not near:
        return None
    exact = _linked_groups(names, gaps <= _EXACT)
    if len(names) > 3 and len(exact) == 1 and len(exact[0]) == len(names):
        return f"all {len(names)} {what} are identical"
    lines = []
    for group in near:
        inside = [e for e in exact if set(e) <= set(group)]
        if len(inside) == 1 and len(inside[0]) == len(group):
            lines.append(f"identical {what}: {_and(group)}")
            continue
        idx = [names.index(n) for n in group]
        largest = max(gaps[i, j] for i in idx for j in idx if i != j and gaps[i, j] <= tol)
        lines.append(f"{what} within plotting resolution (≤ {largest:.2g}): {_and(group)}")
        lines += [f"  of which identical: {_and(e)}" for e in inside]
    return "\n".join(lines)


def _wrap(text: str, width_inches: float, fontsize: float) -> str:
    """Wrap each line of ``text`` to about ``width_inches`` at ``fontsize`` (rough text metrics)."""
    import textwrap

    chars = max(20, int(width_inches * 72.0 / (0.5 * fontsize)))
    return "\n".join(
        textwrap.fill(line, chars, subsequent_indent="  ", drop_whitespace=False) if len(line) > chars else line
        for line in text.split("\n")
    )


_CORNERS = ("upper left", "upper right", "lower left", "lower right")


def _drawn_points(ax: Axes) -> np.ndarray:
    """Points along every line of the axes (and the legend's corners), in axes fractions."""
    to_axes = ax.transData + ax.transAxes.inverted()
    pts = []
    for line in ax.lines:
        xy = np.asarray(line.get_xydata(), dtype=float)
        xy = xy[np.isfinite(xy).all(axis=1)]
        if len(xy) == 0:
            continue
        if ax.get_xscale() == "log":
            xy = xy[xy[:, 0] > 0]
        a = to_axes.transform(xy) if len(xy) else np.zeros((0, 2))
        if len(a) > 1:  # sample along each segment: a line may cross a corner between its points
            u = np.linspace(0.0, 1.0, 24)[:, None, None]
            a = (a[:-1][None] * (1 - u) + a[1:][None] * u).reshape(-1, 2)
        pts.append(a)
    legend = ax.get_legend()
    if legend is not None:
        renderer = ax.get_figure(root=True).canvas.get_renderer()  # type: ignore[union-attr]
        box = legend.get_window_extent(renderer).transformed(ax.transAxes.inverted())
        gx, gy = np.meshgrid(np.linspace(box.x0, box.x1, 12), np.linspace(box.y0, box.y1, 6))
        pts.append(np.column_stack([gx.ravel(), gy.ravel()]))
    return np.concatenate(pts) if pts else np.zeros((0, 2))


def _note(ax: Axes, text: str | None, *, corner: str = "auto", fontsize: float = 7.5) -> None:
    """Write a coincidence note in a corner of the axes (nothing when ``text`` is None).

    ``corner="auto"``: the corner whose note would cover the fewest points of the drawn lines and
    of the axes' legend. Wrapped to the axes' width and kept out of the layout, so a long note never
    squeezes the panels. Call it after the lines and the legend are drawn.
    """
    if not text:
        return
    fig = ax.get_figure(root=True)
    width = 0.92 * ax.get_position().width * (fig.get_figwidth() if fig is not None else 6.4)
    wrapped = _wrap(text, width, fontsize)
    points = _drawn_points(ax) if corner == "auto" else np.zeros((0, 2))
    best: tuple[int, Any] | None = None
    for where in _CORNERS if corner == "auto" else (corner,):
        top, left = where.startswith("upper"), where.endswith("left")
        note = ax.text(
            0.02 if left else 0.98,
            0.97 if top else 0.03,
            wrapped,
            transform=ax.transAxes,
            ha="left" if left else "right",
            va="top" if top else "bottom",
            fontsize=fontsize,
            color="0.25",
            style="italic",
            bbox={"boxstyle": "round,pad=0.3", "fc": "white", "ec": "0.8", "alpha": 0.85},
            zorder=20,
            in_layout=False,
        )
        if corner != "auto":
            return
        renderer = fig.canvas.get_renderer()  # type: ignore[union-attr]
        box = note.get_window_extent(renderer).transformed(ax.transAxes.inverted()).expanded(1.15, 1.25)
        x, y = points[:, 0], points[:, 1]
        inside = int(((x >= box.x0) & (x <= box.x1) & (y >= box.y0) & (y <= box.y1)).sum())
        if best is None or inside < best[0]:
            if best is not None:
                best[1].remove()
            best = (inside, note)
        else:
            note.remove()


def _fit_legend(fig: Figure, handles: list[Any], *, fontsize: float, most: int = 5, **kw: Any) -> Any:
    """A figure legend below the axes with as many columns (at most ``most``) as fit the figure's width.

    The legend is drawn and measured: a column count whose legend is wider than the figure is
    dropped for one column fewer, so no entry is clipped at the figure's edges.
    """
    labels = [h.get_label() for h in handles]
    ncols = _legend_columns(fig, labels, fontsize, most)
    while True:
        leg = fig.legend(handles=handles, loc="outside lower center", ncols=ncols, fontsize=fontsize, **kw)
        fig.canvas.draw()
        box, frame = leg.get_window_extent(), fig.bbox
        if ncols == 1 or (box.x0 >= frame.x0 - 0.5 and box.x1 <= frame.x1 + 0.5):
            return leg
        leg.remove()
        ncols -= 1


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
