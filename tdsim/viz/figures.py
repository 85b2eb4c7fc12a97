"""Figures of the paper's section VI from a run's result tables (PNG and PDF).

Every ``fig_*`` function writes ``DEST/<stem>.png`` and ``DEST/<stem>.pdf`` and
returns the written paths. Figures are drawn on bare `matplotlib.figure.Figure`
objects with the Agg canvas: pyplot and its global figure registry are never
touched, so nothing stays open and importing this module does not change the
user's backend.

The result figures read only result tables (through `tdsim.analysis`):

* `fig_capture_vs_duration` (paper Fig. 4): capture fraction up to time t
  against t (log axis), one line per weight with a 95% band over trials; one
  panel per arrival period.
* `fig_capture_vs_period` (Fig. 5): capture fraction at the horizon against the
  arrival period, per weight, with 95% error bars and the Lemma 1/2 lower bound of
  `tdsim.bounds` (both arc-probability readings) when that module is importable.
* `fig_trajectories` (Fig. 6): one trial's defender path and intruder paths, one
  panel per strategy (highest weight, i.e. Nearest Agent, on the left).

`fig_geometry` (Figs. 2 and 3) draws pure geometry from `tdsim.geometry`.
`plot_run` draws whatever the tables of a run support (``tdsim plot OUT``).
"""

from __future__ import annotations

import math
import re
import warnings
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Wedge

from tdsim.analysis import summaries as analysis
from tdsim.model import geometry as geo
from tdsim.model.params import GameParams

# --------------------------------------------------------------------------------------
# style
# --------------------------------------------------------------------------------------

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
_PLANNER_STYLES = ("-", "--", ":", "-.")
_PLANNER_MARKERS = ("o", "s", "^", "v")
OUTCOME_MARKERS: dict[str, tuple[str, str]] = {
    "captured": ("x", "captured"),
    "breached": ("o", "breached"),
    "escaped": ("s", "escaped"),
    "active": ("^", "active at horizon"),
}
_SERIES_ATTRS = ("strategy", "weight", "planner", "replan", "arrivals", *analysis.GAME_COLUMNS)
_GAME_SYMBOLS = {
    "target_radius": "r_T",
    "sensing_radius": "ρ_A",
    "tsr_width": "ρ_T",
    "speed_ratio": "ν",
}

DPI = 150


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


def _cell_attrs(out: str | Path) -> pd.DataFrame:
    tr = analysis.load(out, "trials")
    df = tr[["cell", "period", *_SERIES_ATTRS]].drop_duplicates("cell").reset_index(drop=True)
    df["arrivals"] = df["arrivals"].map(arrival_kind).astype("str")
    return df


class _Series:
    """The lines of a figure: cells grouped by everything but the period."""

    def __init__(self, attrs: pd.DataFrame) -> None:
        dims = ("planner", "replan", "arrivals", *analysis.GAME_COLUMNS)
        self.vary = [c for c in dims if attrs[c].nunique(dropna=False) > 1]
        # line style and marker tell planners (and replan rules) apart
        self.planners = sorted(set(zip(attrs["planner"], attrs["replan"], strict=True)))
        keys = attrs[list(_SERIES_ATTRS)].drop_duplicates()
        fam = keys["strategy"].map(_is_weighted)
        keys = keys.assign(_fam=~fam).sort_values(
            ["_fam", "weight", "strategy", "planner", "replan"], na_position="last"
        )
        self.keys = [tuple(r) for r in keys[list(_SERIES_ATTRS)].itertuples(index=False)]
        others = [k for k in self.keys if not (_is_weighted(k[0]) and not math.isnan(k[1]))]
        self._other_index = {k[0]: i for i, k in enumerate(dict.fromkeys(k for k in others))}

    def label(self, key: tuple[Any, ...]) -> str:
        row = dict(zip(_SERIES_ATTRS, key, strict=True))
        s = strategy_label(row["strategy"], row["weight"])
        extra = []
        for c in self.vary:
            if c in ("planner", "replan"):
                extra.append(f"{c} {row[c]}")
            elif c == "arrivals":
                extra.append(str(row[c]))
            else:
                extra.append(f"{_GAME_SYMBOLS[c]} = {row[c]:g}")
        return s + (f" [{', '.join(extra)}]" if extra else "")

    def style(self, key: tuple[Any, ...], *, fig5: bool = False) -> dict[str, Any]:
        """Colour by weight (or strategy), line style and marker by planner.

        Fig. 4 draws solid lines for the first planner, Fig. 5 dashed ones (as the paper).
        """
        strategy, weight, planner = key[0], key[1], (key[2], key[3])
        colour = weight_colour(strategy, weight, fig5=fig5, index=self._other_index.get(strategy, 0))
        styles = _PLANNER_STYLES[1:] + _PLANNER_STYLES[:1] if fig5 else _PLANNER_STYLES
        i = self.planners.index(planner) if planner in self.planners else 0
        return {
            "color": colour,
            "linestyle": styles[i % len(styles)],
            "marker": _PLANNER_MARKERS[i % len(_PLANNER_MARKERS)],
        }

    def select(self, df: pd.DataFrame, key: tuple[Any, ...]) -> pd.DataFrame:
        m = np.ones(len(df), dtype=bool)
        for c, v in zip(_SERIES_ATTRS, key, strict=True):
            col = df[c]
            if isinstance(v, float) and math.isnan(v):
                m &= col.isna().to_numpy()
            else:
                m &= (col == v).to_numpy()
        return df[m]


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


# --------------------------------------------------------------------------------------
# Fig. 4: capture fraction vs game duration
# --------------------------------------------------------------------------------------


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
    same = True
    for ax, period in zip(axes.flat, periods, strict=False):
        sub = summ[summ["period"] == period]
        means: list[np.ndarray] = []
        for key in series.keys:
            s = series.select(sub, key).sort_values("t")
            if s.empty:
                continue
            means.append(s[["t", "mean"]].to_numpy(dtype=float))
            st = series.style(key)
            st.pop("marker")
            (line,) = ax.plot(s["t"], s["mean"], lw=1.6, drawstyle="steps-post", label=series.label(key), **st)
            if s["ci95"].notna().any():
                ax.fill_between(s["t"], s["lo"], s["hi"], color=st["color"], alpha=0.18, lw=0, step="post")
            handles.setdefault(series.label(key), line)
        _log_time_axis(ax, float(sub["t"].min()), float(sub["t"].max()))
        same = same and _coincide(means)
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
    if same and len(series.keys) > 1:
        axes[0, 0].text(
            0.02,
            0.97,
            "all strategies give identical curves",
            transform=axes[0, 0].transAxes,
            ha="left",
            va="top",
            fontsize=8,
            color="0.3",
            style="italic",
        )
    horizon = float(summ["t"].max())
    ntr = _ntrials_text(analysis.load(out, "trials").groupby("cell").size())
    if summ["ci95"].notna().any():
        ntr += ", mean ± 95% CI"
    if single:
        title = f"Capture fraction vs game duration (T = {periods[0]:g}, {ntr})"
        axes[0, 0].set_title(title, fontsize=10)
        axes[0, 0].legend(handles=list(handles.values()), fontsize=8, loc="lower right", framealpha=0.9)
    else:
        fig.suptitle(f"Capture fraction vs game duration, horizon {horizon:g} ({ntr})", fontsize=11)
        fig.legend(
            handles=list(handles.values()),
            loc="outside lower center",
            ncols=_legend_columns(fig, list(handles), 8.0),
            fontsize=8,
        )
    return _save(fig, dest, stem)


# --------------------------------------------------------------------------------------
# Fig. 5: capture fraction vs arrival period, with the lower bound
# --------------------------------------------------------------------------------------


def _bound_curves(params: dict[str, float], periods: Sequence[float]) -> list[tuple[str, np.ndarray, np.ndarray, str]]:
    """(reading, periods, bound, linestyle) for every reading tdsim.bounds offers."""
    try:
        from tdsim.model import bounds
    except ImportError:
        return []
    readings = getattr(bounds, "READINGS", ("full", "literal"))
    gp = GameParams(**params, check_assumption=False)
    ts = np.asarray(sorted(set(float(t) for t in periods)), dtype=float)
    out = []
    styles = {"full": "--", "literal": ":"}
    reading: Any
    for reading in readings:
        try:
            vals = np.array([float(bounds.capture_fraction_lower_bound(gp, float(t), reading=reading)) for t in ts])
        except Exception as exc:  # a bound that cannot be evaluated must not cost the data figure
            warnings.warn(f"lower bound (reading={reading!r}) not drawn: {exc}", stacklevel=2)
            continue
        out.append((str(reading), ts, vals, styles.get(str(reading), "-.")))
    return out


_READING_TEXT = {
    "full": "reading 'full': arc prob. θ_max/π",
    "literal": "reading 'literal': arc prob. φ_i/2π as printed",
}


def fig_capture_vs_period(
    out: str | Path, dest: str | Path, bound: bool = True, stem: str = "fig5_capture_vs_period"
) -> list[Path]:
    """Mean capture fraction at the horizon vs arrival period, per weight, with 95% error bars.

    With ``bound=True`` and a single game-parameter set, the Earliest Breach lower
    bound of `tdsim.bounds` (Lemmas 1-2) is drawn in blue for each reading it
    supports ('full' dashed, 'literal' dotted), if that module is importable.
    """
    ps = analysis.period_summary(out)
    ps["arrivals"] = ps["arrivals"].map(arrival_kind).astype("str")
    attrs = _cell_attrs(out)
    series = _Series(attrs)
    periods = sorted(ps["period"].unique())
    nser = len(series.keys)
    dodge = _dodge_step(periods, nser, 0.12)
    fig = _new_figure(7.2, 4.8)
    ax = fig.add_subplot()
    means: list[np.ndarray] = []
    for i, key in enumerate(series.keys):
        s = series.select(ps, key).sort_values("period")
        if s.empty:
            continue
        means.append(s[["period", "mean"]].to_numpy(dtype=float))
        _errorbar_by_period(ax, s, (i - (nser - 1) / 2.0) * dodge, series.style(key, fig5=True), series.label(key), 1.3)
    if bound:
        params = analysis.game_parameters(out)
        kinds = set(attrs["arrivals"])
        if kinds != {"periodic"}:
            warnings.warn(
                f"lower bound not drawn: it is for periodic arrivals, the run has {sorted(kinds)}",
                stacklevel=2,
            )
        elif len(params) == 1:
            for reading, ts, vals, ls in _bound_curves(params[0], periods):
                ax.plot(
                    ts,
                    vals,
                    color=BOUND_COLOUR,
                    ls=ls,
                    lw=1.8,
                    marker=".",
                    ms=5,
                    label=f"EB lower bound, {_READING_TEXT.get(reading, reading)}",
                )
        else:
            warnings.warn("lower bound not drawn: the run has several game-parameter sets", stacklevel=2)
    ax.set_xlabel("arrival period T")
    horizon = float(ps["horizon"].max())
    ax.set_ylabel(f"capture fraction at t = {horizon:g}")
    ax.set_ylim(0.0, 1.05)
    if len(periods) <= 20:
        ax.set_xticks(periods)
        ax.set_xticklabels([f"{p:g}" for p in periods])
    ax.grid(True, alpha=0.35)
    ax.set_title(
        f"Capture fraction vs arrival period (horizon {horizon:g}, {_ntrials_text(ps['n'])}, mean ± 95% CI)",
        fontsize=10,
    )
    if _coincide(means):
        ax.text(
            0.99,
            0.02,
            "all strategies give identical values",
            transform=ax.transAxes,
            ha="right",
            va="bottom",
            fontsize=8,
            color="0.3",
            style="italic",
        )
    fig.legend(loc="outside lower center", ncols=2, fontsize=7.5)
    return _save(fig, dest, stem)


def fig_differences_vs_period(out: str | Path, dest: str | Path, stem: str = "fig5_paired_differences") -> list[Path]:
    """Capture fraction minus Earliest Breach's per period, paired by trial, with 95% error bars.

    Fig. 5's curves lie within a few thousandths of each other; this panel shows whether
    any strategy really beats Earliest Breach (`analysis.paired_differences`: same
    arrivals, so the shared noise cancels). Returns [] when the run has no pair.
    """
    diff = analysis.paired_differences(out)
    if diff.empty:
        return []
    diff["arrivals"] = diff["arrivals"].map(arrival_kind).astype("str")
    attrs = _cell_attrs(out)
    series = _Series(attrs)
    periods = sorted(attrs["period"].unique())
    fig = _new_figure(7.2, 4.4)
    ax = fig.add_subplot()
    ax.axhline(0.0, color="0.35", lw=1.0, label="Earliest Breach (reference)")
    drawn = [k for k in series.keys if not series.select(diff, k).empty]
    nser = len(drawn)
    dodge = _dodge_step(periods, nser, 0.3)
    for i, key in enumerate(drawn):
        s = series.select(diff, key).sort_values("period")
        _errorbar_by_period(ax, s, (i - (nser - 1) / 2.0) * dodge, series.style(key, fig5=True), series.label(key), 1.1)
    ax.set_xlabel("arrival period T")
    ax.set_ylabel("capture fraction minus Earliest Breach's")
    if len(periods) <= 20:
        ax.set_xticks(periods)
        ax.set_xticklabels([f"{p:g}" for p in periods])
    ax.grid(True, alpha=0.35)
    n = _ntrials_text(diff["n"])
    ax.set_title(f"Paired differences against Earliest Breach\n({n}, same arrivals, mean ± 95% CI)", fontsize=10)
    fig.legend(loc="outside lower center", ncols=2, fontsize=7.5)
    return _save(fig, dest, stem)


# --------------------------------------------------------------------------------------
# arena drawing shared by Figs. 2, 3 and 6
# --------------------------------------------------------------------------------------


def _draw_arena(ax: Axes, p: GameParams, *, capture_circle: bool = True) -> list[Any]:
    """Target disc, TSR annulus and boundary, capture circle; returns legend handles."""
    rt, rs = p.target_radius, p.spawn_radius
    ax.add_patch(
        Wedge(
            (0, 0),
            rs,
            0,
            360,
            width=rs - rt,
            facecolor=TSR_FACE,
            edgecolor="none",
            alpha=0.45,
            zorder=0,
        )
    )
    ax.add_patch(Circle((0, 0), rt, facecolor=TARGET_FACE, edgecolor="#3d8b3d", lw=1.0, alpha=0.8, zorder=1))
    ax.add_patch(Circle((0, 0), rs, facecolor="none", edgecolor=TSR_EDGE, lw=1.4, zorder=1))
    handles: list[Any] = [
        Line2D([], [], marker="o", ls="none", ms=9, mfc=TARGET_FACE, mec="#3d8b3d", label="target"),
        Line2D([], [], color=TSR_EDGE, lw=1.4, label="TSR boundary"),
    ]
    if capture_circle:
        ax.add_patch(
            Circle(
                (0, 0),
                p.capture_radius,
                facecolor="none",
                edgecolor=CAPTURE_CIRCLE_COLOUR,
                lw=2.0,
                zorder=2,
            )
        )
        handles.append(Line2D([], [], color=CAPTURE_CIRCLE_COLOUR, lw=2.0, label="capture circle"))
    ax.plot([0], [0], marker="+", color="0.3", ms=6, zorder=3)
    ax.set_aspect("equal")
    return handles


def _params_of(row: dict[str, Any]) -> GameParams:
    return GameParams(**{c: float(row[c]) for c in analysis.GAME_COLUMNS}, check_assumption=False)


# --------------------------------------------------------------------------------------
# Fig. 6: trajectories of one trial
# --------------------------------------------------------------------------------------


def _departure_points(
    intr: pd.DataFrame, events: pd.DataFrame | None, p: GameParams
) -> list[tuple[float, float] | None]:
    """Where each intruder left its radial ray (None if it never did)."""
    rs, nu = p.spawn_radius, p.speed_ratio
    sensed: dict[int, tuple[float, float]] = {}
    if events is not None and not events.empty:
        ev = events[events["kind"] == "sensed"].sort_values("t")
        for e in _records(ev):
            sensed[int(e["intruder"])] = (float(e["x"]), float(e["y"]))  # the last one wins
    out: list[tuple[float, float] | None] = []
    for r in _records(intr):
        th = float(r["theta_arrival"])
        c, s = math.cos(th), math.sin(th)
        ex, ey = float(r["x_end"]), float(r["y_end"])
        if not (math.isfinite(ex) and math.isfinite(ey)) or abs(-s * ex + c * ey) <= 1e-6 * rs:
            out.append(None)  # ended on its ray: a purely radial path
            continue
        t_engaged, t_sensed = float(r["t_engaged"]), float(r["t_sensed"])
        if math.isfinite(t_engaged):  # the defender's target: left its ray at the engagement
            rad = rs - nu * (t_engaged - float(r["t_arrival"]))
            out.append((rad * c, rad * s))
        elif int(r["intruder"]) in sensed:  # last contact (from the event log)
            out.append(sensed[int(r["intruder"])])
        elif math.isfinite(t_sensed):  # first contact
            rad = rs - nu * (t_sensed - float(r["t_arrival"]))
            out.append((rad * c, rad * s))
        else:
            out.append(None)
    return out


def _records(df: pd.DataFrame) -> list[dict[str, Any]]:
    return [{str(k): v for k, v in row.items()} for row in df.to_dict("records")]


def _draw_trial(
    ax: Axes,
    p: GameParams,
    intr: pd.DataFrame,
    path: pd.DataFrame | None,
    events: pd.DataFrame | None,
) -> list[Any]:
    handles = _draw_arena(ax, p)
    rs = p.spawn_radius
    intr = intr.sort_values("intruder")
    n = len(intr)
    from matplotlib import colormaps

    # tab10 / tab20 without their grays (gray is the capture circle's colour)
    tab10 = [colormaps["tab10"](i) for i in range(10)]
    tab20 = [colormaps["tab20"](i) for i in range(20)]
    palette: list[Any] = [c for i, c in enumerate(tab10) if i != 7] + ["#000000"]
    if n > len(palette):
        palette = [c for i, c in enumerate(tab20) if i not in (14, 15)]
    deps = _departure_points(intr, events, p)
    placed: list[tuple[float, float]] = []
    for k, (r, dep) in enumerate(zip(_records(intr), deps, strict=True)):
        col = palette[k % len(palette)]
        th = float(r["theta_arrival"])
        sx, sy = rs * math.cos(th), rs * math.sin(th)
        xs, ys = [sx], [sy]
        if dep is not None:
            xs.append(dep[0])
            ys.append(dep[1])
        xs.append(float(r["x_end"]))
        ys.append(float(r["y_end"]))
        ax.plot(xs, ys, color=col, lw=1.2, alpha=0.9, zorder=4)
        mk = OUTCOME_MARKERS.get(str(r["outcome"]), ("d", str(r["outcome"])))[0]
        filled = mk not in ("x",)
        ax.plot(
            [xs[-1]],
            [ys[-1]],
            marker=mk,
            ms=8 if mk == "x" else 6,
            mew=2.0 if mk == "x" else 1.0,
            color=col,
            mfc=col if filled else "none",
            mec="k" if filled else col,
            ls="none",
            zorder=6,
        )
        lr = 1.09 * rs
        while any(math.hypot(lr * math.cos(th) - x, lr * math.sin(th) - y) < 0.055 * rs for x, y in placed):
            lr += 0.055 * rs  # stagger numbers of intruders that arrived at nearly the same angle
        lx, ly = lr * math.cos(th), lr * math.sin(th)
        placed.append((lx, ly))
        ax.text(
            lx,
            ly,
            str(int(r["intruder"]) + 1),
            color=col,
            fontsize=9,
            fontweight="bold",
            ha="center",
            va="center",
            zorder=7,
        )
    if path is not None and not path.empty:
        seg = path.sort_values("seg")
        x0, y0 = seg["x_start"].to_numpy(float), seg["y_start"].to_numpy(float)
        x1, y1 = seg["x_end"].to_numpy(float), seg["y_end"].to_numpy(float)
        joined = np.allclose(x1[:-1], x0[1:], atol=1e-9) and np.allclose(y1[:-1], y0[1:], atol=1e-9)
        if joined:
            ax.plot(np.r_[x0[:1], x1], np.r_[y0[:1], y1], color=DEFENDER_COLOUR, lw=2.0, zorder=5)
        else:
            for a, b, c, d in zip(x0, y0, x1, y1, strict=True):
                ax.plot([a, c], [b, d], color=DEFENDER_COLOUR, lw=2.0, zorder=5)
        ax.plot([x0[0]], [y0[0]], marker="o", color=DEFENDER_COLOUR, ms=6, zorder=8)
        ax.plot([x1[-1]], [y1[-1]], marker="D", color=DEFENDER_COLOUR, mec="k", ms=6, zorder=8)
        handles.append(
            Line2D(
                [],
                [],
                color=DEFENDER_COLOUR,
                lw=2.0,
                marker="D",
                ms=5,
                mec="k",
                label="defender (◆ at horizon)",
            )
        )
    present = set(intr["outcome"].astype(str))
    for o, (mk, text) in OUTCOME_MARKERS.items():
        if o in present:
            filled = mk != "x"
            handles.append(
                Line2D(
                    [],
                    [],
                    marker=mk,
                    ls="none",
                    color="0.3",
                    mfc="0.6" if filled else "none",
                    mec="k" if filled else "0.3",
                    mew=2.0 if mk == "x" else 1.0,
                    ms=7,
                    label=text,
                )
            )
    lim = max(1.17 * rs, max((math.hypot(x, y) for x, y in placed), default=0.0) + 0.06 * rs)
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    return handles


def fig_trajectories(
    out: str | Path, dest: str | Path, trial: int | None = 0, stem: str = "fig6_trajectories"
) -> list[Path]:
    """Defender and intruder paths of one trial, one panel per cell (Nearest Agent left).

    Needs the ``defender_path`` table (and ``intruders``; ``events`` refines where an
    intruder left its radial run when it was not the defender's target). One
    figure per arrival period (stem suffixed ``_T<period>`` when there are several).
    ``trial=None`` or a trial not recorded: the lowest recorded trial.
    """
    paths = analysis.load(out, "defender_path")
    intr_all = analysis.load(out, "intruders")
    tr = analysis.load(out, "trials")
    try:
        events_all: pd.DataFrame | None = analysis.load(out, "events")
    except FileNotFoundError:
        events_all = None
    have = sorted(set(paths["trial"]))
    t_sel = trial if (trial is not None and trial in have) else have[0]
    tr = tr[tr["trial"] == t_sel]
    cells = tr[tr["cell"].isin(set(paths["cell"]))].copy()
    cells["_w"] = cells["weight"].fillna(-1.0)
    cells = cells.sort_values(["period", "_w", "strategy", "planner"], ascending=[True, False, True, True])
    periods = sorted(cells["period"].unique())
    written: list[Path] = []
    for period in periods:
        cs = cells[cells["period"] == period]
        n = len(cs)
        ncols = min(n, 3)
        nrows = math.ceil(n / ncols)
        fig = _new_figure(5.0 * ncols, 5.1 * nrows + 0.6)
        axes = fig.subplots(nrows, ncols, squeeze=False)
        handles: dict[str, Any] = {}
        for ax, row in zip(axes.flat, _records(cs), strict=False):
            p = _params_of(row)
            cell = row["cell"]
            sel_i = intr_all[(intr_all["cell"] == cell) & (intr_all["trial"] == t_sel)]
            sel_p = paths[(paths["cell"] == cell) & (paths["trial"] == t_sel)]
            sel_e = None
            if events_all is not None:
                sel_e = events_all[(events_all["cell"] == cell) & (events_all["trial"] == t_sel)]
            for h in _draw_trial(ax, p, sel_i, sel_p, sel_e):
                handles.setdefault(h.get_label(), h)
            ttl = strategy_label(str(row["strategy"]), float(row["weight"]))
            if len(set(cells["planner"])) > 1:
                ttl += f", planner {row['planner']}"
            if len(set(cells["replan"])) > 1:
                ttl += f", replan {row['replan']}"
            ax.set_title(
                f"{ttl}\n{int(row['n_captured'])} captured, {int(row['n_breached'])} breached of "
                f"{int(row['n_arrived'])} arrived (t ≤ {float(row['horizon']):g})",
                fontsize=10,
            )
        for ax in axes.flat[n:]:
            ax.set_visible(False)
        fig.suptitle(
            f"Trajectories, trial {t_sel}, T = {period:g} (intruders numbered in order of arrival)",
            fontsize=11,
        )
        fig.legend(
            handles=list(handles.values()),
            loc="outside lower center",
            ncols=min(len(handles), 5),
            fontsize=8.5,
        )
        s = stem if len(periods) == 1 else f"{stem}_T{period:g}"
        written += _save(fig, dest, s)
    return written


# --------------------------------------------------------------------------------------
# Figs. 2 and 3: engagement surface and the capturable set (pure geometry)
# --------------------------------------------------------------------------------------


def _orbit_count(p: GameParams, period: float) -> int:
    x = p.tsr_width / (period * p.speed_ratio)
    return max(1, math.ceil(x - 1e-9 * max(1.0, x)))


def theta_max_profile(p: GameParams, r_defender: float, radii: np.ndarray) -> np.ndarray:
    """theta_max(r_defender, r) over intruder radii (NaN where nothing is capturable)."""
    vals = [geo.max_angular_separation(p, r_defender, float(r)) for r in radii]
    return np.array([np.nan if v is None else v for v in vals], dtype=float)


_ARC_POINTS = 120


def _capturable_polygons(radii: np.ndarray, tm: np.ndarray, n_arc: int = _ARC_POINTS) -> list[np.ndarray]:
    """Outlines of {(r, theta): |theta| <= tm(r)}, one polygon per run of finite tm.

    In polar coordinates the set lies between theta = -tm(r) and +tm(r); its outline is
    the upper curve outwards, the outer arc, the lower curve inwards and the inner arc.
    """
    polys = []
    fin = np.isfinite(tm)
    i, n = 0, len(radii)
    while i < n:
        if not fin[i]:
            i += 1
            continue
        j = i
        while j + 1 < n and fin[j + 1]:
            j += 1
        r, t = radii[i : j + 1], tm[i : j + 1]
        outer = np.linspace(t[-1], -t[-1], n_arc)
        inner = np.linspace(-t[0], t[0], n_arc)
        xs = np.concatenate([r * np.cos(t), r[-1] * np.cos(outer), r[::-1] * np.cos(-t[::-1]), r[0] * np.cos(inner)])
        ys = np.concatenate([r * np.sin(t), r[-1] * np.sin(outer), r[::-1] * np.sin(-t[::-1]), r[0] * np.sin(inner)])
        polys.append(np.column_stack([xs, ys]))
        i = j + 1
    return polys


def fig_geometry(
    params: GameParams,
    dest: str | Path,
    *,
    period: float = 2.0,
    intruder_angle: float = math.pi / 2,
    example_phi: float = 0.6 * math.pi,
    n_radii: int = 240,
) -> list[Path]:
    """Fig. 2 (engagement surface) and Fig. 3 (Omega_cap with the orbits' capturable arcs).

    Fig. 2: the engagement surface of an intruder that just arrived on the TSR
    boundary at ``intruder_angle`` (both branches, `geometry.surface_point` over
    phi), with one example engagement at offset ``example_phi``: the intruder's
    sensing circle, the defender's engagement point, the Apollonius circle tangent to
    the target and the capture point on the capture circle.
    Fig. 3: Omega_cap for a defender on the capture circle at angle 0
    (`geometry.max_angular_separation`, the paper's straight-reach Eq. 6-8) over
    ``n_radii`` intruder radii, and the capturable arcs of the orbits
    r_T + rho_T - i T nu, i = 0..k-1, for arrival period ``period``.
    """
    written = _fig_surface(params, dest, intruder_angle, example_phi)
    written += _fig_capturable(params, dest, period, n_radii)
    return written


def _fig_surface(p: GameParams, dest: str | Path, theta_a: float, example_phi: float) -> list[Path]:
    rs = p.spawn_radius
    xa0 = (rs * math.cos(theta_a), rs * math.sin(theta_a))
    lo, hi = p.surface_radial_range
    phi_min = 0.0 if rs >= hi else geo.surface_phi(p, rs)
    fig = _new_figure(13.6, 5.9)
    ax_full, ax_zoom = fig.subplots(1, 2)
    branches = []
    for sign in (1.0, -1.0):
        phis = sign * np.linspace(phi_min, math.pi, 400)
        pts = [geo.surface_point(p, xa0, float(f))[2] for f in phis]
        branches.append(np.array(pts))
    ex_tau, ex_xa, ex_xd = geo.surface_point(p, xa0, example_phi)
    cx, cy, rc = geo.apollonius_circle(p, ex_xa, ex_xd)
    xp = geo.capture_point(p, ex_xa, ex_xd)
    u = (math.cos(theta_a), math.sin(theta_a))
    for ax, zoom in ((ax_full, False), (ax_zoom, True)):
        handles = _draw_arena(ax, p)
        ax.plot(
            [xa0[0], p.target_radius * u[0]],
            [xa0[1], p.target_radius * u[1]],
            color="#b03030",
            ls=(0, (4, 3)),
            lw=1.0,
            zorder=3,
        )
        ax.plot(
            [lo * u[0], hi * u[0]],
            [lo * u[1], hi * u[1]],
            color="#b03030",
            lw=3.0,
            alpha=0.5,
            solid_capstyle="butt",
            zorder=3,
        )
        ax.plot(*branches[0].T, color="#00b4c8", lw=2.2, zorder=5)
        ax.plot(*branches[1].T, color="#007f8f", lw=2.2, ls="--", zorder=5)
        ax.plot([xa0[0]], [xa0[1]], marker="o", color="#d62728", ms=7, mec="k", zorder=7)
        ax.add_patch(
            Circle(
                ex_xa,
                p.sensing_radius,
                facecolor="none",
                edgecolor="#d62728",
                ls=":",
                lw=1.2,
                zorder=6,
            )
        )
        ax.add_patch(
            Circle(
                (cx, cy),
                rc,
                facecolor=(0.48, 0.31, 0.78, 0.12),
                edgecolor="#7b4fc8",
                lw=1.4,
                zorder=4,
            )
        )
        ax.plot([ex_xa[0]], [ex_xa[1]], marker="o", color="#d62728", ms=5, zorder=7)
        ax.plot([ex_xd[0]], [ex_xd[1]], marker="D", color=DEFENDER_COLOUR, mec="k", ms=6, zorder=7)
        ax.plot([xp[0]], [xp[1]], marker="x", color="k", ms=8, mew=2, zorder=7)
        ax.plot([ex_xd[0], xp[0]], [ex_xd[1], xp[1]], color=DEFENDER_COLOUR, lw=1.0, zorder=6)
        ax.plot([ex_xa[0], xp[0]], [ex_xa[1], xp[1]], color="#d62728", lw=1.0, zorder=6)
        if zoom:
            allp = np.vstack([*branches, np.array([ex_xa, ex_xd, xp])])
            cxm, cym = 0.5 * (allp.min(axis=0) + allp.max(axis=0))
            half = 0.62 * max(np.ptp(allp[:, 0]), np.ptp(allp[:, 1])) + 0.3 * p.sensing_radius
            ax.set_xlim(cxm - half, cxm + half)
            ax.set_ylim(cym - half, cym + half)
            ax.set_title(
                f"zoom: example engagement at φ = {example_phi / math.pi:.2g}π (τ = {ex_tau:.2f})",
                fontsize=10,
            )
            handles += [
                Line2D([], [], color="#00b4c8", lw=2.2, label="engagement surface, φ > 0"),
                Line2D([], [], color="#007f8f", lw=2.2, ls="--", label="engagement surface, φ < 0"),
                Line2D([], [], color="#b03030", lw=3.0, alpha=0.5, label="intruder radii at engagement"),
                Line2D(
                    [],
                    [],
                    marker="o",
                    color="#d62728",
                    ls="none",
                    mec="k",
                    label="intruder (arrival, at τ)",
                ),
                Line2D([], [], color="#d62728", ls=":", label="intruder sensing circle at τ"),
                Line2D(
                    [],
                    [],
                    marker="D",
                    color=DEFENDER_COLOUR,
                    mec="k",
                    ls="none",
                    label="defender engagement point",
                ),
                Line2D([], [], color="#7b4fc8", lw=1.2, label="Apollonius circle (tangent to target)"),
                Line2D([], [], marker="x", color="k", mew=2, ls="none", label="capture point"),
            ]
            fig.legend(handles=handles, fontsize=8, loc="outside right center")
        else:
            lim = 1.08 * rs
            ax.set_xlim(-lim, lim)
            ax.set_ylim(-lim, lim)
            ax.set_title("engagement surface of an intruder arriving on the TSR boundary", fontsize=10)
        ax.set_xlabel("x")
        ax.set_ylabel("y")
    fig.suptitle(
        f"Engagement surface (Eq. 4): r_T = {p.target_radius:g}, ρ_A = {p.sensing_radius:g}, "
        f"ρ_T = {p.tsr_width:g}, ν = {p.speed_ratio:g}",
        fontsize=11,
    )
    return _save(fig, dest, "fig2_engagement_surface")


def _fig_capturable(p: GameParams, dest: str | Path, period: float, n_radii: int) -> list[Path]:
    rs, rd = p.spawn_radius, p.capture_radius
    lo, _ = p.surface_radial_range
    radii = np.linspace(lo, rs, n_radii)
    tm = theta_max_profile(p, rd, radii)
    fig = _new_figure(9.4, 7.0)
    ax = fig.add_subplot()
    handles = _draw_arena(ax, p)
    ok = np.isfinite(tm)
    if ok.any():
        for poly in _capturable_polygons(radii, tm):
            ax.fill(poly[:, 0], poly[:, 1], facecolor="#9ecae1", edgecolor="none", zorder=2)
            ax.plot(poly[-_ARC_POINTS:, 0], poly[-_ARC_POINTS:, 1], color="#1f77b4", lw=1.0, zorder=3)
        edge = np.where(tm < math.pi - 1e-9, tm, np.nan)  # the set's angular boundary
        for sgn in (1.0, -1.0):
            ax.plot(radii * np.cos(sgn * edge), radii * np.sin(sgn * edge), color="#1f77b4", lw=1.0, zorder=3)
        handles.append(Line2D([], [], marker="s", ls="none", ms=10, mfc="#9ecae1", mec="#1f77b4", label="Ω_cap"))
    k = _orbit_count(p, period)
    orbit_r = [rs - i * period * p.speed_ratio for i in range(k)]
    circ = np.linspace(0.0, 2.0 * math.pi, 400)
    n_arcs = 0
    for i, r in enumerate(orbit_r, start=1):
        ax.plot(r * np.cos(circ), r * np.sin(circ), color="0.35", lw=0.8, ls=(0, (2, 2)), zorder=3)
        t = geo.max_angular_separation(p, rd, r)
        lab_th = -0.5 * math.pi + 0.12 * (i - 1)
        if t is not None and t > 0.0:
            a = np.linspace(-t, t, 200)
            ax.plot(
                r * np.cos(a),
                r * np.sin(a),
                color="#0b2fa0",
                lw=3.2,
                zorder=5,
                solid_capstyle="butt",
            )
            n_arcs += 1
            lab_th = min(t + 0.12, 0.8 * math.pi)  # saturated arcs: label at 144 degrees
            ax.text(
                r * math.cos(lab_th),
                r * math.sin(lab_th),
                f"$o_{{{i}}}$ {math.degrees(t):.0f}°",
                fontsize=8,
                ha="center",
                va="center",
                color="#0b2fa0",
                zorder=8,
                bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.7},
            )
        else:
            ax.text(
                r * math.cos(lab_th),
                r * math.sin(lab_th),
                f"$o_{{{i}}}$",
                fontsize=8,
                ha="center",
                va="center",
                color="0.3",
                zorder=8,
                bbox={"boxstyle": "round,pad=0.1", "fc": "white", "ec": "none", "alpha": 0.7},
            )
    handles.append(Line2D([], [], color="0.35", lw=0.8, ls=(0, (2, 2)), label=f"orbits $o_i$ (T = {period:g})"))
    if n_arcs:
        handles.append(Line2D([], [], color="#0b2fa0", lw=3.2, label="capturable arcs (±θ_max)"))
    ax.plot([rd], [0.0], marker="o", color="#1010ff", mec="k", ms=8, zorder=9)
    handles.append(Line2D([], [], marker="o", color="#1010ff", mec="k", ls="none", label="defender"))
    lim = 1.06 * rs
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    fig.legend(handles=handles, fontsize=8.5, loc="outside right center")
    ax.set_title(
        f"Capturable set Ω_cap of a defender on the capture circle (r = {rd:.3g}, θ_D = 0)\n"
        f"straight reach (Eq. 6-8); orbits r_T + ρ_T − iTν for T = {period:g}, k = {k}",
        fontsize=10,
    )
    return _save(fig, dest, "fig3_capturable_set")


# --------------------------------------------------------------------------------------
# everything a run supports
# --------------------------------------------------------------------------------------


def _has(out: Path, table: str) -> bool:
    d = out / table
    return d.is_dir() and any(not f.name.startswith((".", "_")) for f in d.glob("*.parquet"))


def plot_run(out: str | Path, dest: str | Path, *, bound: bool = True, geometry: bool = False) -> list[Path]:
    """Draw every figure the tables in ``out`` support into ``dest``; returns the written files.

    * intruders table: Fig. 4 (capture fraction vs duration);
    * more than one arrival period: Fig. 5 (capture fraction vs period, with the bound) and,
      when Earliest Breach is among the strategies, the paired differences against it;
    * defender_path table: Fig. 6 (trajectories of trial 0).
    ``geometry=True`` adds Figs. 2-3 for the run's game parameters (if it has one set)
    and its smallest period.
    """
    root = Path(out)
    if not _has(root, "trials"):
        raise FileNotFoundError(f"results folder {str(root)!r} has no 'trials' table: not a tdsim results folder")
    written: list[Path] = []
    tr = analysis.load(root, "trials")
    if _has(root, "intruders"):
        written += fig_capture_vs_duration(root, dest)
    if tr["period"].nunique() > 1:
        written += fig_capture_vs_period(root, dest, bound=bound)
        written += fig_differences_vs_period(root, dest)
    if _has(root, "defender_path") and _has(root, "intruders"):
        written += fig_trajectories(root, dest)
    if geometry:
        params = analysis.game_parameters(root)
        if len(params) == 1:
            written += fig_geometry(
                GameParams(**params[0], check_assumption=False),
                dest,
                period=float(tr["period"].min()),
            )
    return written
