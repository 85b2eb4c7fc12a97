"""Paper Fig. 6: one trial's defender path and intruder paths, one panel per strategy.

Reads the defender_path and intruders tables (and events, when recorded, for where an
intruder that was not the defender's target left its radial ray).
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
from tdsim.viz.style import DEFENDER_COLOUR, _new_figure, _save, strategy_label

OUTCOME_MARKERS: dict[str, tuple[str, str]] = {
    "captured": ("x", "captured"),
    "breached": ("o", "breached"),
    "escaped": ("s", "escaped"),
    "active": ("^", "active at horizon"),
}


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
