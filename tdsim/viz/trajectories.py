"""Paper Fig. 6: one trial's defender path and intruder paths over a time window, one panel per strategy.

Reads the defender_path and intruders tables (and events, when recorded, for where an
intruder that was not the defender's target left its radial ray).

The window [start, end] keeps a long trial readable: the defender's path is drawn exactly over
the window (its segments have constant velocity), and every intruder in play at some time of
the window is drawn from its arrival to its fate; one whose fate comes after the window's end is
drawn dashed and pale.
The default window holds ten arrival periods (`DEFAULT_WINDOW_PERIODS`), the paper's t <= 20 at
T = 2, or the whole trial when it is shorter.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from matplotlib.axes import Axes
from matplotlib.lines import Line2D

from tdsim.analysis import summaries as analysis
from tdsim.model.params import GameParams
from tdsim.viz.arena import _draw_arena
from tdsim.viz.style import (
    DEFENDER_COLOUR,
    PLOT_RESOLUTION,
    _and,
    _fit_legend,
    _gap,
    _linked_groups,
    _new_figure,
    _save,
    strategy_label,
)

OUTCOME_MARKERS: dict[str, tuple[str, str]] = {
    "captured": ("x", "captured"),
    "breached": ("o", "breached"),
    "escaped": ("s", "escaped"),
    "active": ("^", "active at horizon"),
}

DEFAULT_WINDOW_PERIODS = 10
"""The default window's length in arrival periods (20 time units at T = 2, as the paper's Fig. 6)."""
PALE = 0.5
"""Opacity of an intruder whose fate comes after the window's end (its path is also dashed)."""
LATE_STYLE = (0, (3.0, 2.0))


class WindowError(ValueError):
    """A trajectory window that cannot be drawn (names the option, its value and the rule)."""


def trajectory_window(start: float | None, end: float | None, horizon: float, period: float) -> tuple[float, float]:
    """The window [start, end] of a trajectory figure, checked against the trial's [0, horizon].

    ``start`` None: 0. ``end`` None: ``start`` plus `DEFAULT_WINDOW_PERIODS` arrival periods
    (20 time units when the period is not a positive number), at most the horizon.
    """
    s = 0.0 if start is None else float(start)
    if not (math.isfinite(s) and 0.0 <= s < horizon):
        raise WindowError(f"--start={start!r}: must be a number in [0, {horizon:g}) (the trial's horizon)")
    if end is None:
        step = period if math.isfinite(period) and period > 0 else 2.0
        return s, min(horizon, s + DEFAULT_WINDOW_PERIODS * step)
    e = float(end)
    if not (math.isfinite(e) and s < e <= horizon):
        raise WindowError(f"--end={end!r}: must be a number in ({s:g}, {horizon:g}] (after --start, up to the horizon)")
    return s, e


def _params_of(row: dict[str, Any]) -> GameParams:
    return GameParams(**{c: float(row[c]) for c in analysis.GAME_COLUMNS}, check_assumption=False)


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


def _position(seg: dict[str, np.ndarray], t: float) -> tuple[float, float]:
    """A body's exact position at t on its constant-velocity segments (`tdsim.analysis.positions`' rule)."""
    t0 = seg["t_start"]
    if t <= t0[0]:
        return float(seg["x_start"][0]), float(seg["y_start"][0])
    k = int(np.searchsorted(t0, t, side="right")) - 1  # the last segment with t_start <= t
    dt = min(t, float(seg["t_end"][k])) - float(t0[k])
    return float(seg["x_start"][k] + seg["vx"][k] * dt), float(seg["y_start"][k] + seg["vy"][k] * dt)


def _defender_polylines(path: pd.DataFrame, start: float, end: float) -> list[np.ndarray]:
    """Each defender's exact path over [start, end]: the positions at both ends and every joint between."""
    out = []
    groups = path.groupby("defender") if "defender" in path.columns else [(0, path)]
    for _, rows in groups:
        rows = rows.sort_values("seg")
        seg = {c: rows[c].to_numpy(float) for c in ("t_start", "t_end", "x_start", "y_start", "vx", "vy")}
        joints = [
            (float(x), float(y))
            for t, x, y in zip(seg["t_start"], seg["x_start"], seg["y_start"], strict=True)
            if start < t < end
        ]
        out.append(np.array([_position(seg, start), *joints, _position(seg, end)], dtype=float))
    return out


def _in_window(intr: pd.DataFrame, start: float, end: float) -> pd.DataFrame:
    """The intruders in play at some time of [start, end] (an active one is in play to the horizon)."""
    t_end = intr["t_end"].to_numpy(float)
    live = (intr["t_arrival"].to_numpy(float) <= end) & (np.isnan(t_end) | (t_end >= start))
    return intr[live]


def _draw_trial(
    ax: Axes,
    p: GameParams,
    intr: pd.DataFrame,
    path: pd.DataFrame | None,
    events: pd.DataFrame | None,
    window: tuple[float, float],
    whole: bool,
) -> tuple[list[Any], np.ndarray]:
    """Draw one panel; returns its legend handles and what it drew (to tell identical panels)."""
    start, end = window
    handles = _draw_arena(ax, p)
    rs = p.spawn_radius
    intr = _in_window(intr, start, end).sort_values("intruder")
    from matplotlib import colormaps

    # tab10 without its gray (the capture circle's colour), and black; cycled: the numbers tell intruders apart
    palette: list[Any] = [colormaps["tab10"](i) for i in range(10) if i != 7] + ["#000000"]
    deps = _departure_points(intr, events, p)
    placed: list[tuple[float, float]] = []
    drawn: list[np.ndarray] = []
    late = False
    for k, (r, dep) in enumerate(zip(_records(intr), deps, strict=True)):
        col = palette[k % len(palette)]
        t_end = float(r["t_end"])
        after = not whole and not t_end <= end
        alpha = PALE if after else 1.0
        late = late or after
        th = float(r["theta_arrival"])
        sx, sy = rs * math.cos(th), rs * math.sin(th)
        xs, ys = [sx], [sy]
        if dep is not None:
            xs.append(dep[0])
            ys.append(dep[1])
        xs.append(float(r["x_end"]))
        ys.append(float(r["y_end"]))
        drawn.append(np.array([float(r["intruder"]), *xs, *ys]))
        ax.plot(xs, ys, color=col, lw=1.2, ls=LATE_STYLE if after else "-", alpha=0.9 * alpha, zorder=4)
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
            alpha=alpha,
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
            alpha=alpha,
            fontsize=9,
            fontweight="bold",
            ha="center",
            va="center",
            zorder=7,
        )
    if path is not None and not path.empty:
        for line in _defender_polylines(path, start, end):
            drawn.append(line.ravel())
            ax.plot(line[:, 0], line[:, 1], color=DEFENDER_COLOUR, lw=2.0, zorder=5)
            ax.plot([line[0, 0]], [line[0, 1]], marker="o", color=DEFENDER_COLOUR, ms=6, zorder=8)
            ax.plot([line[-1, 0]], [line[-1, 1]], marker="D", color=DEFENDER_COLOUR, mec="k", ms=6, zorder=8)
        ends = "◆ at horizon" if whole else f"● at t = {start:g}, ◆ at t = {end:g}"
        handles.append(
            Line2D([], [], color=DEFENDER_COLOUR, lw=2.0, marker="D", ms=5, mec="k", label=f"defender ({ends})")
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
    if late:
        handles.append(
            Line2D([], [], color="0.3", lw=1.2, ls=LATE_STYLE, alpha=PALE, label=f"dashed: fate after t = {end:g}")
        )
    lim = max(1.17 * rs, max((math.hypot(x, y) for x, y in placed), default=0.0) + 0.06 * rs)
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    return handles, (np.concatenate(drawn) if drawn else np.zeros(0))


def _window_counts(intr: pd.DataFrame, start: float, end: float) -> str:
    """'a arrived, c captured, b breached' over [start, end] (fates by their time)."""
    t_arr, t_end = intr["t_arrival"].to_numpy(float), intr["t_end"].to_numpy(float)
    in_w = (t_end >= start) & (t_end <= end)
    arrived = int(((t_arr >= start) & (t_arr <= end)).sum())
    captured = int((in_w & (intr["outcome"] == "captured").to_numpy()).sum())
    breached = int((in_w & (intr["outcome"] == "breached").to_numpy()).sum())
    return f"{captured} captured, {breached} breached of {arrived} arrived"


def _identical_panels(titles: list[str], drawn: list[np.ndarray], span: float) -> str | None:
    """Say which panels show the same picture (to 1e-12, or within plotting resolution)."""
    if len(titles) < 2:
        return None
    gaps = np.array([[_gap(a, b) for b in drawn] for a in drawn])
    notes = []
    for group in _linked_groups(titles, gaps <= PLOT_RESOLUTION * span):
        idx = [titles.index(t) for t in group]
        exact = all(gaps[i, j] <= 1e-12 for i in idx for j in idx)
        how = "identical" if exact else "the same within plotting resolution"
        notes.append(f"panels {_and(group)} are {how} (same defender path, same intruders and fates)")
    return "; ".join(notes) if notes else None


def fig_trajectories(
    out: str | Path,
    dest: str | Path,
    trial: int | None = 0,
    stem: str = "fig6_trajectories",
    *,
    start: float | None = None,
    end: float | None = None,
) -> list[Path]:
    """Defender and intruder paths of one trial over a time window, one panel per cell (Nearest Agent left).

    Needs the ``defender_path`` table (and ``intruders``; ``events`` refines where an
    intruder left its radial run when it was not the defender's target). One
    figure per arrival period (stem suffixed ``_T<period>`` when there are several).
    ``trial=None`` or a trial not recorded: the lowest recorded trial. The window is
    `trajectory_window` (``start``/``end`` None: its defaults); a bad one raises `WindowError`
    before anything is drawn. Panels that show the same picture are named in a note.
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
    windows = {
        period: trajectory_window(start, end, float(cells[cells["period"] == period]["horizon"].max()), float(period))
        for period in periods
    }  # every window checked before the first figure is drawn
    written: list[Path] = []
    for period in periods:
        cs = cells[cells["period"] == period]
        window = windows[period]
        horizon = float(cs["horizon"].max())
        whole = window[0] <= 0.0 and window[1] >= horizon
        n = len(cs)
        ncols = min(n, 3)
        nrows = math.ceil(n / ncols)
        fig = _new_figure(max(5.0 * ncols, 6.4), 5.1 * nrows + 0.9)
        axes = fig.subplots(nrows, ncols, squeeze=False)
        handles: dict[str, Any] = {}
        titles: list[str] = []
        pictures: list[np.ndarray] = []
        span = 0.0
        for ax, row in zip(axes.flat, _records(cs), strict=False):
            p = _params_of(row)
            cell = row["cell"]
            sel_i = intr_all[(intr_all["cell"] == cell) & (intr_all["trial"] == t_sel)]
            sel_p = paths[(paths["cell"] == cell) & (paths["trial"] == t_sel)]
            sel_e = None
            if events_all is not None:
                sel_e = events_all[(events_all["cell"] == cell) & (events_all["trial"] == t_sel)]
            drawn_handles, picture = _draw_trial(ax, p, sel_i, sel_p, sel_e, window, whole)
            for h in drawn_handles:
                handles.setdefault(h.get_label(), h)
            pictures.append(picture)
            span = max(span, float(np.diff(ax.get_xlim())[0]))
            ttl = strategy_label(str(row["strategy"]), float(row["weight"]))
            if len(set(cells["planner"])) > 1:
                ttl += f", planner {row['planner']}"
            if len(set(cells["replan"])) > 1:
                ttl += f", replan {row['replan']}"
            titles.append(ttl)
            if whole:
                counts = (
                    f"{int(row['n_captured'])} captured, {int(row['n_breached'])} breached of "
                    f"{int(row['n_arrived'])} arrived (t ≤ {float(row['horizon']):g})"
                )
            else:
                counts = f"t = {window[0]:g} .. {window[1]:g}: {_window_counts(sel_i, *window)}"
            ax.set_title(f"{ttl}\n{counts}", fontsize=10)
        for ax in axes.flat[n:]:
            ax.set_visible(False)
        head = f"Trajectories, trial {t_sel}, T = {period:g} (intruders numbered in order of arrival)"
        if not whole:
            head += (
                f"\ndefender over t = {window[0]:g} .. {window[1]:g} of {horizon:g}; "
                "intruders in play then, from arrival to fate"
            )
        same = _identical_panels(titles, pictures, span)
        if same:
            head += f"\n{same}"
        fig.suptitle(head, fontsize=10.5)
        _fit_legend(fig, list(handles.values()), fontsize=8.5, most=4)
        s = stem if len(periods) == 1 else f"{stem}_T{period:g}"
        written += _save(fig, dest, s)
    return written
