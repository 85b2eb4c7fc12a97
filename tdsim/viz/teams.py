"""The team study's figures, from result tables (`tdsim.analysis.teams`) and the ring argument's closed forms.

* `fig_team_capture_vs_period`: capture fraction against T per team size and assignment rule, with
  95% bands (one panel per contact rule);
* `fig_team_differences`: optimal - independent per team size, and pair - intersect when the tables
  hold both contact rules, paired by trial, with 95% error bars;
* `fig_smallest_team`: the smallest team that captured everybody at each T against the ring
  argument's sufficient team sizes (`tdsim.model.ring`);
* `fig_fast_share`: capture fraction against the share of fast intruders.

Each writes ``DEST/<stem>.png`` and ``DEST/<stem>.pdf`` and returns the paths ([] when the tables
hold nothing to draw).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from matplotlib.axes import Axes

from tdsim.analysis import teams
from tdsim.model import ring
from tdsim.model.params import GameParams
from tdsim.viz.style import _new_figure, _note, _save, coincidence_note

SIZE_COLOURS = ("#00b4c8", "#2ca02c", "#e0a800", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f")
ASSIGNMENT_STYLES = {"independent": ("--", "o"), "optimal": ("-", "s")}


def _colour(size: Any) -> str:
    return SIZE_COLOURS[(int(size) - 1) % len(SIZE_COLOURS)]


def _team(size: Any) -> str:
    return f"{int(size)} defender{'s' if int(size) > 1 else ''}"


def _style(assignment: str) -> tuple[str, str]:
    return ASSIGNMENT_STYLES.get(assignment, (":", "^"))


def _period_axis(ax: Axes, periods: Sequence[float]) -> None:
    ax.set_xlabel("arrival period T")
    if len(periods) <= 20:
        ax.set_xticks(list(periods))
        ax.set_xticklabels([f"{p:g}" for p in periods])
    ax.grid(True, alpha=0.35)


def _trials_text(ns: pd.Series) -> str:
    vals = sorted(set(int(n) for n in ns))
    return f"{vals[0]} trials" if len(vals) == 1 else f"{vals[0]}-{vals[-1]} trials"


def fig_team_capture_vs_period(
    out: str | Path | pd.DataFrame, dest: str | Path, stem: str = "team_capture_vs_period"
) -> list[Path]:
    """Capture fraction at the horizon against T: a line per (team size, assignment), 95% band around it."""
    cap = teams.capture_vs_period(out)
    if cap.empty:
        return []
    contacts = sorted(cap["contact"].unique())
    fig = _new_figure(7.4 * len(contacts), 5.0)
    axes = fig.subplots(1, len(contacts), squeeze=False)[0]
    periods = sorted(cap["period"].unique())
    notes: list[tuple[Axes, str | None]] = []
    for ax, contact in zip(axes, contacts, strict=True):
        d = cap[cap["contact"] == contact]
        drawn: dict[str, np.ndarray] = {}
        for (size, assignment), s in d.groupby(["team_size", "assignment"], sort=True):
            s = s.sort_values("period")
            ls, mk = _style(str(assignment))
            x, m = s["period"].to_numpy(float), s["mean"].to_numpy(float)
            half = s["ci95"].fillna(0.0).to_numpy(float)
            label = f"{_team(size)}, {assignment}"
            ax.plot(x, m, color=_colour(size), ls=ls, marker=mk, ms=3.5, lw=1.3, label=label)
            drawn[label] = np.column_stack([x, m])
            ax.fill_between(x, m - half, np.minimum(m + half, 1.0), color=_colour(size), alpha=0.15, lw=0)
        _period_axis(ax, periods)
        ax.set_ylim(0.0, 1.03)
        ax.set_ylabel(f"capture fraction at t = {float(d['horizon'].max()):g}")
        ax.set_title(f"contact: {contact} ({_trials_text(d['n'])} per cell, mean and 95% band)", fontsize=10)
        notes.append((ax, coincidence_note(drawn, 1.03, what="lines")))
    axes[0].legend(loc="lower right", fontsize=7.5, ncols=2)
    for ax, note in notes:
        _note(ax, note)
    return _save(fig, dest, stem)


def fig_team_differences(
    out: str | Path | pd.DataFrame, dest: str | Path, stem: str = "team_paired_differences"
) -> list[Path]:
    """Optimal - independent per team size (and pair - intersect if present) against T, paired by trial."""
    panels = [
        ("optimal - independent", teams.assignment_differences(out), "contact"),
        ("pair - intersect", teams.contact_differences(out), "assignment"),
    ]
    panels = [p for p in panels if not p[1].empty]
    if not panels:
        return []
    fig = _new_figure(7.4 * len(panels), 4.6)
    axes = fig.subplots(1, len(panels), squeeze=False)[0]
    for ax, (title, d, other) in zip(axes, panels, strict=True):
        periods = sorted(d["period"].unique())
        groups = list(d.groupby(["team_size", other], sort=True))
        step = 0.5 / max(1, len(groups))
        drawn = {}
        for k, ((size, level), s) in enumerate(groups):
            s = s.sort_values("period")
            ls, mk = _style(str(level)) if other == "assignment" else ("-", "o")
            shift = (k - (len(groups) - 1) / 2) * step
            ax.errorbar(
                s["period"].to_numpy(float) + shift,
                s["mean"],
                yerr=s["ci95"].fillna(0.0).to_numpy(float),
                color=_colour(size),
                ls=ls,
                marker=mk,
                ms=3.5,
                lw=1.1,
                capsize=2.0,
                elinewidth=0.8,
                label=f"{_team(size)}, {other} {level}",
            )
            drawn[f"{_team(size)}, {other} {level}"] = s[["period", "mean"]].to_numpy(float)
        ax.axhline(0.0, color="0.35", lw=0.9)
        _period_axis(ax, periods)
        ax.set_ylabel(f"capture fraction, {title}")
        ax.set_title(f"{title}, paired by trial ({_trials_text(d['n'])}, mean ± 95% CI)", fontsize=10)
        ax.legend(loc="best", fontsize=7.5)
        if drawn:  # a difference of zero everywhere lies on the zero line
            zero = next(iter(drawn.values())).copy()
            zero[:, 1] = 0.0
            lo, hi = ax.get_ylim()
            note = coincidence_note({"zero (no difference)": zero, **drawn}, hi - lo, what="series")
            _note(ax, note)
    return _save(fig, dest, stem)


def _params(cap: pd.DataFrame) -> GameParams | None:
    cols = ["target_radius", "sensing_radius", "tsr_width", "speed_ratio"]
    if any(c not in cap.columns for c in cols):
        return None
    uniq = cap[cols].drop_duplicates()
    if len(uniq) != 1:
        return None
    r = uniq.iloc[0]
    return GameParams(
        target_radius=float(r["target_radius"]),
        sensing_radius=float(r["sensing_radius"]),
        tsr_width=float(r["tsr_width"]),
        speed_ratio=float(r["speed_ratio"]),
        check_assumption=False,
    )


def fig_smallest_team(
    out: str | Path | pd.DataFrame,
    dest: str | Path,
    stem: str = "team_smallest_full",
    station_availability: float | None = None,
) -> list[Path]:
    """The smallest simulated team with no breach or escape in any trial, per T and assignment, against
    the ring argument: ``ceil(A/T)`` for the closed-form bound A and, when given,
    ``station_availability`` (A for an engagement from a station: `tdsim.model.ring.station_availability`,
    which solves engagements, so the caller computes it and the view only draws)."""
    small = teams.smallest_full_team(out)
    if small.empty:
        return []
    fig = _new_figure(7.2, 4.6)
    ax = fig.add_subplot()
    periods = sorted(small["period"].unique())
    largest = int(max(int(s) for sizes in small["sizes"] for s in sizes.split(",")))
    groups = list(small.groupby(["assignment", "contact"], sort=True))
    for k, ((assignment, contact), s) in enumerate(groups):
        s = s.sort_values("period")
        y = s["smallest"].to_numpy(float)
        y = np.where(y < 0, largest + 1, y)  # none of the sizes run: drawn above the largest
        ls, mk = _style(str(assignment))
        shift = (k - (len(groups) - 1) / 2) * 0.12
        ax.plot(s["period"] + shift, y, ls="none", marker=mk, ms=6, label=f"simulated, {assignment}, {contact}")
    params = _params(teams.capture_vs_period(out))
    if params is not None:
        ts = np.linspace(min(periods), max(periods), 400)
        curves = [(ring.availability_bound(params), "sufficient: ceil(A/T), A = T1 + ρA/(1-ν) + √(rc²-rg²)", "--")]
        if station_availability is not None:
            curves.append((station_availability, "ceil(A_station/T), engagements from a station", ":"))
        for a, label, ls in curves:
            ax.step(ts, [min(ring.smallest_sufficient_team(params, float(t), a), largest + 1) for t in ts],
                    where="post", ls=ls, color="0.3", lw=1.2, label=label)  # fmt: skip
    ax.axhline(largest + 1, color="0.8", lw=0.8)
    ax.text(
        max(periods), largest + 1.12, f"{largest + 1}: none of the teams run", ha="right", fontsize=7.5, color="0.4"
    )
    _period_axis(ax, periods)
    ax.set_ylabel("smallest team capturing everybody")
    ax.set_yticks(range(1, largest + 2))
    ax.set_ylim(0.5, largest + 1.6)
    ax.set_title("Smallest team with no breach or escape: simulation vs the ring argument", fontsize=10)
    fig.legend(loc="outside lower center", ncols=2, fontsize=7.5)
    return _save(fig, dest, stem)


def fig_fast_share(
    outs: Sequence[str | Path] | pd.DataFrame, dest: str | Path, stem: str = "team_fast_share"
) -> list[Path]:
    """Capture fraction against the share of fast intruders, per team size, one panel per period;
    ``outs`` is a list of run folders or a frame from `tdsim.analysis.teams.fast_share_summary`."""
    s = outs if isinstance(outs, pd.DataFrame) else teams.fast_share_summary(outs)
    if s.empty:
        return []
    periods = sorted(s["period"].unique())
    fig = _new_figure(5.2 * len(periods), 4.4)
    axes = fig.subplots(1, len(periods), squeeze=False)[0]
    for ax, period in zip(axes, periods, strict=True):
        d = s[s["period"] == period]
        drawn = {}
        for (size, assignment), g in d.groupby(["team_size", "assignment"], sort=True):
            g = g.sort_values("share")
            ls, mk = _style(str(assignment))
            ax.errorbar(
                g["share"], g["mean"], yerr=g["ci95"].fillna(0.0), color=_colour(size), ls=ls, marker=mk,
                ms=4, lw=1.2, capsize=2.0, label=f"{_team(size)}, {assignment}",
            )  # fmt: skip
            drawn[f"{_team(size)}, {assignment}"] = g[["share", "mean"]].to_numpy(float)
        ax.set_xlabel("share of fast intruders")
        ax.set_ylabel("capture fraction")
        ax.set_ylim(0.0, 1.03)
        ax.grid(True, alpha=0.35)
        ax.set_title(f"T = {period:g} ({_trials_text(d['n'])} per point, mean ± 95% CI)", fontsize=10)
        ax.legend(loc="lower left", fontsize=7.5)
        _note(ax, coincidence_note(drawn, 1.03, what="series"))
    return _save(fig, dest, stem)


__all__ = [
    "fig_fast_share",
    "fig_smallest_team",
    "fig_team_capture_vs_period",
    "fig_team_differences",
]
