"""Markdown tables of the paper reproduction, from the result tables alone.

`reproduction_tables(out)` reads the folders `tdsim paper` writes (``OUT/paper-fig4``,
``OUT/paper-fig5``, ``OUT/paper-planner-ablation``, ``OUT/paper-replan-hypothesis``) and
returns the tables docs/papers/reproducing.md quotes; `tdsim paper` writes them to ``OUT/tables.md``.
A folder that is missing is skipped with a note, so the function also serves a partial run.
Intervals are the 95% normal intervals of `tdsim.analysis`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Any, cast

import numpy as np

from tdsim.analysis import summaries as analysis
from tdsim.model.bounds import capture_fraction_lower_bound
from tdsim.model.params import GameParams


def _fmt(mean: Any, ci: Any, digits: int = 4) -> str:
    m, c = float(mean), float(ci)
    return f"{m:.{digits}f} ± {c:.{digits}f}" if math.isfinite(c) else f"{m:.{digits}f}"


def _table(header: list[str], rows: list[list[str]]) -> str:
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(out)


def _params(out: Path) -> GameParams:
    p = analysis.game_parameters(out)[0]
    return GameParams(
        target_radius=p["target_radius"],
        sensing_radius=p["sensing_radius"],
        tsr_width=p["tsr_width"],
        speed_ratio=p["speed_ratio"],
    )


def fig4_tables(out: Path, durations: tuple[float, ...] = (20.0, 100.0, 1000.0, 1e4)) -> str:
    """Capture fraction at the horizon per weight, and at a few game durations."""
    s = analysis.cell_summary(out)
    rows = [
        [f"{r.weight:g}", str(r.trials), _fmt(r.capture_fraction, r.ci95), str(r.arrived), f"{r.us_per_intruder:.0f}"]
        for r in s.itertuples(index=False)
    ]
    parts = [_table(["w", "trials", "capture fraction (95% CI)", "arrivals", "µs/intruder"], rows)]
    curves = analysis.summarize_over_time(analysis.capture_fraction_over_time(out, np.array(durations)))
    piv = curves.pivot_table(index="weight", columns="t", values="mean")
    rows = [[f"{w:g}", *(f"{piv.loc[w, t]:.4f}" for t in piv.columns)] for w in piv.index]
    parts.append("Capture fraction at game durations (mean over trials):")
    parts.append(_table(["w", *(f"t={t:g}" for t in piv.columns)], rows))
    return "\n\n".join(parts)


def fig5_table(out: Path) -> str:
    """Capture fraction per period and weight, with the lower bound in both readings."""
    s = analysis.period_summary(out)
    params = _params(out)
    weights = sorted(s["weight"].unique())
    rows = []
    for key, d in s.groupby("period", sort=True):
        period = float(cast(Any, key))
        by_w = {r.weight: r for r in d.itertuples(index=False)}
        cells = [_fmt(by_w[w].mean, by_w[w].ci95) if w in by_w else "-" for w in weights]
        spread = d["mean"].max() - d["mean"].min()
        b_full = capture_fraction_lower_bound(params, period, reading="full")
        b_lit = capture_fraction_lower_bound(params, period, reading="literal")
        rows.append([f"{period:g}", *cells, f"{spread:.4f}", str(int(d["n"].min())), f"{b_full:.4f}", f"{b_lit:.4f}"])
    header = ["T", *(f"w={w:g}" for w in weights), "spread", "trials", "bound (θmax/π)", "bound (φ/2π)"]
    return _table(header, rows)


def differences_table(out: Path) -> str:
    """Paired differences against Earliest Breach (same trials), per period, for each replan rule.

    Only periods where some difference is non-zero get a row; the rest are counted.
    """
    d = analysis.paired_differences(out)
    if d.empty:
        return "(no Earliest Breach cell to pair against)"
    parts = []
    for rule, dr in d.groupby("replan", sort=True):
        weights = sorted(dr["weight"].unique())
        rows, same = [], []
        for key, dp in dr.groupby("period", sort=True):
            period = float(cast(Any, key))
            if (dp["mean"] == 0.0).all() and (dp["sd"].fillna(0.0) == 0.0).all():
                same.append(f"{period:g}")
                continue
            by_w = {r.weight: r for r in dp.itertuples(index=False)}
            cells = [_fmt(by_w[w].mean, by_w[w].ci95, 5) if w in by_w else "-" for w in weights]
            rows.append([f"{period:g}", *cells])
        n = int(dr["n"].min())
        head = f"replan = {rule}, {n} paired trials per cell: capture fraction minus Earliest Breach's (95% CI)"
        body = _table(["T", *(f"w={w:g}" for w in weights)], rows) if rows else "(no difference at any period)"
        tail = f"Identical to Earliest Breach in every trial at T = {', '.join(same)}." if same else ""
        parts += [head, body] + ([tail] if tail else [])
    return "\n\n".join(parts)


def ablation_table(out: Path) -> str:
    """Sensing-safe planner against Eq. (8) as written, per period and strategy."""
    tr = analysis.load(out, "trials")
    g = tr.groupby(["period", "strategy", "planner"])
    a = g.agg(
        cf=("capture_fraction", "mean"),
        sd=("capture_fraction", "std"),
        n=("trial", "size"),
        esc=("n_escaped", "sum"),
        dev=("plan_deviations", "sum"),
        arr=("n_arrived", "sum"),
    ).reset_index()
    a["ci"] = analysis.Z95 * a["sd"] / np.sqrt(a["n"])
    pairs = [(s, p) for s in ("earliest_breach", "nearest_agent") for p in ("safe", "eq8")]
    names = {"earliest_breach": "EB", "nearest_agent": "NA"}
    rows = []
    for period, d in a.groupby("period", sort=True):
        cells = []
        for strat, planner in pairs:
            r = d[(d["strategy"] == strat) & (d["planner"] == planner)]
            cells.append(_fmt(float(r["cf"].iloc[0]), float(r["ci"].iloc[0])) if len(r) else "-")
        e = d[(d["strategy"] == "earliest_breach") & (d["planner"] == "eq8")]
        per = "-"
        if len(e):
            arr = float(e["arr"].iloc[0])
            per = f"{1000 * float(e['esc'].iloc[0]) / arr:.1f} / {1000 * float(e['dev'].iloc[0]) / arr:.1f}"
        rows.append([f"{period:g}", *cells, per])
    header = ["T", *(f"{names[s]} {p}" for s, p in pairs), "EB eq8: escapes / deviations per 1000 arrivals"]
    n, horizon = int(a["n"].min()), float(tr["horizon"].iloc[0])
    return _table(header, rows) + f"\n\n({n} trials per cell, horizon {horizon:g})"


def replan_tables(out: Path) -> str:
    """The replan hypothesis: capture fraction per period and weight, for each replan rule."""
    s = analysis.period_summary(out)
    parts = []
    for rule, d in s.groupby("replan", sort=True):
        piv = d.pivot_table(index="period", columns="weight", values="mean")
        weights = list(piv.columns)
        rows = []
        for period in piv.index:
            row = piv.loc[period]
            best = ", ".join(f"{w:g}" for w in weights if row[w] == row.max())
            rows.append([f"{period:g}", *(f"{row[w]:.4f}" for w in weights), f"{row.max() - row.min():.4f}", best])
        n, horizon = int(d["n"].min()), float(d["horizon"].iloc[0])
        parts.append(f"replan = {rule} ({n} trials per cell, horizon {horizon:g}); spread = max - min over the weights")
        parts.append(_table(["T", *(f"w={w:g}" for w in weights), "spread", "best w"], rows))
    return "\n\n".join(parts)


SECTIONS: tuple[tuple[str, str, Callable[[Path], str]], ...] = (
    ("paper-fig4", "Fig. 4: capture fraction vs game duration (T = 2)", fig4_tables),
    ("paper-fig5", "Fig. 5: capture fraction vs period, with the lower bound", fig5_table),
    ("paper-fig5", "Fig. 5: paired differences against Earliest Breach", differences_table),
    ("paper-planner-ablation", "Sensing-safe planner vs Eq. (8) as written", ablation_table),
    ("paper-replan-hypothesis", "Replan hypothesis (re-decide at arrivals while approaching)", replan_tables),
    ("paper-replan-hypothesis", "Replan hypothesis: paired differences against Earliest Breach", differences_table),
)


def reproduction_tables(out: str | Path) -> str:
    """Every table of the reproduction report that the results in ``out`` allow."""
    root = Path(out)
    parts = [f"# tdsim reproduction tables (from {root})"]
    for name, title, fn in SECTIONS:
        parts.append(f"## {title}")
        try:
            parts.append(fn(root / name))
        except FileNotFoundError as e:
            parts.append(f"(not available: {e})")
    wt = root / "wall_times.txt"
    if wt.exists():
        parts.append("## Wall times\n\n```\n" + wt.read_text().rstrip() + "\n```")
    return "\n\n".join(parts) + "\n"
