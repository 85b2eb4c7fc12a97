"""The team study from result tables: capture fraction per team, paired differences, the smallest team
that captures everybody, and capture against the share of fast intruders (pandas only).

Every function takes a trials frame or a run's output folder. Intervals are the normal 95% intervals
of `tdsim.analysis.summaries` (``mean +- 1.96 sd / sqrt(n)`` over trials, NaN below two trials).

Pairing: `tdsim run` gives trial i of every cell the stream ``SeedSequence(seed, spawn_key=(i,))``,
and the arrival times, angles and capabilities are drawn from it before the game starts. Two cells
that differ only in ``assignment`` (or only in ``contact``) therefore meet the same intruders in
trial i, and their per-trial difference removes the noise of the arrivals. Rows are paired on every
column that describes the game (`CONDITION_COLUMNS` present in the table, the seed and the trial)
except the one compared.

A team *captures everybody* in a cell when no trial has a breach or an escape: intruders still in
play at the horizon are neither captured nor lost, so the capture fraction of such a cell can be
just below 1.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pyarrow.dataset as ds
import yaml

from tdsim.analysis.summaries import _ci, fraction_intervals, load

TEAM_AXES = ("team_size", "assignment", "contact")
"""The team's columns of the trials table."""

CONDITION_COLUMNS = (
    "scenario",
    "strategy",
    "weight",
    "planner",
    "replan",
    "arrivals",
    "period",
    "target_radius",
    "sensing_radius",
    "tsr_width",
    "speed_ratio",
    "idle_radius",
    "decline_threshold",
    "warning_time",
    "warned_idle",
    "horizon",
    *TEAM_AXES,
)
"""Columns that describe a cell's game; those a table holds are the grouping keys."""

STAT_COLUMNS = ("n", "mean", "sd", "ci95", "lo", "hi")


def _trials(trials: pd.DataFrame | str | Path) -> pd.DataFrame:
    df = trials if isinstance(trials, pd.DataFrame) else load(trials, "trials")
    missing = [c for c in TEAM_AXES if c not in df.columns]
    if missing:
        raise ValueError(f"trials table: columns {missing!r} missing: not a table of a team run (tdsim >= teams)")
    return df


def _keys(df: pd.DataFrame, drop: Sequence[str] = ()) -> list[str]:
    return [c for c in CONDITION_COLUMNS if c in df.columns and c not in drop]


def capture_vs_period(trials: pd.DataFrame | str | Path) -> pd.DataFrame:
    """Per condition (team_size, assignment, contact, period and the rest of the game): capture fraction.

    Columns: the condition columns, n (trials), mean, sd, ci95, lo, hi of the per-trial capture
    fraction, arrived, captured, breached, escaped, active (summed over trials) and full_capture
    (no breach and no escape in any trial). Sorted by assignment, contact, team_size, period.
    """
    df = _trials(trials)
    keys = _keys(df)
    g = df.groupby(keys, dropna=False, sort=False)
    res = fraction_intervals(
        g,
        arrived=("n_arrived", "sum"),
        captured=("n_captured", "sum"),
        breached=("n_breached", "sum"),
        escaped=("n_escaped", "sum"),
        active=("n_active", "sum"),
    )
    res["full_capture"] = (res["breached"] == 0) & (res["escaped"] == 0)
    order = [c for c in ("assignment", "contact", "team_size", "period") if c in res.columns]
    return res.sort_values(order, kind="stable").reset_index(drop=True)


def paired_team_differences(
    trials: pd.DataFrame | str | Path, axis: str, minuend: Any, subtrahend: Any
) -> pd.DataFrame:
    """Per condition: capture fraction of ``axis == minuend`` minus ``axis == subtrahend``, paired by trial.

    ``axis`` is a condition column (``assignment``, ``contact``, ...). Rows are paired on the other
    condition columns, the seed and the trial, so each difference is taken on the same intruders.
    Columns: the other condition columns, n (pairs), mean, sd, ci95, lo, hi of the difference, and
    differing (pairs whose two fractions differ). Empty (with these columns) when either level is
    absent: a table without an intersect cell has no pair - intersect difference.
    """
    df = _trials(trials)
    if axis not in df.columns:
        raise ValueError(f"axis={axis!r}: not a column of the trials table")
    keys = _keys(df, drop=(axis,))
    on = [*keys, *(c for c in ("seed", "trial") if c in df.columns)]
    a = df[df[axis] == minuend][[*on, "capture_fraction"]]
    b = df[df[axis] == subtrahend][[*on, "capture_fraction"]]
    cols = [*keys, *STAT_COLUMNS, "differing"]
    if a.empty or b.empty:
        return pd.DataFrame(columns=cols)
    for level, side in ((minuend, a), (subtrahend, b)):
        twice = side[side.duplicated(on, keep=False)]
        if not twice.empty:
            # a cross product would pair trials of different cells without a word
            raise ValueError(
                f"{axis}={level!r}: {len(twice)} rows share the pairing columns {on} (first: "
                f"{twice.iloc[0][on].to_dict()}); the table mixes cells that differ in a column outside "
                f"{list(CONDITION_COLUMNS)}: compare them one run at a time"
            )
    m = a.merge(b, on=on, how="inner", suffixes=("_a", "_b"), validate="one_to_one")
    m["diff"] = m["capture_fraction_a"] - m["capture_fraction_b"]
    m["differs"] = m["diff"] != 0.0
    g = m.groupby(keys, dropna=False, sort=False)
    res = g.agg(n=("diff", "count"), mean=("diff", "mean"), sd=("diff", "std"), differing=("differs", "sum"))
    res = _ci(res.reset_index(), "mean", "sd", "n")
    order = [c for c in ("assignment", "contact", "team_size", "period") if c in res.columns]
    return res[cols].sort_values(order, kind="stable").reset_index(drop=True)


def assignment_differences(trials: pd.DataFrame | str | Path) -> pd.DataFrame:
    """Optimal minus independent assignment, paired by trial (`paired_team_differences`)."""
    return paired_team_differences(trials, "assignment", "optimal", "independent")


def contact_differences(trials: pd.DataFrame | str | Path) -> pd.DataFrame:
    """Pair minus intersect contact rule, paired by trial (`paired_team_differences`)."""
    return paired_team_differences(trials, "contact", "pair", "intersect")


def smallest_full_team(trials: pd.DataFrame | str | Path) -> pd.DataFrame:
    """Per condition without team_size: the smallest team size that captures everybody.

    A size captures everybody when none of its trials has a breach or an escape. Columns: the
    condition columns except team_size, sizes (the sizes run, ascending, as text), smallest (the
    smallest such size, -1 when none of the sizes run does) and mean, ci95 of that size's capture
    fraction (NaN when none).
    """
    cap = capture_vs_period(trials)
    keys = _keys(cap, drop=("team_size",))
    rows = []
    for key, g in cap.groupby(keys, dropna=False, sort=False):
        g = g.sort_values("team_size")
        full = g[g["full_capture"]]
        row = dict(zip(keys, key if isinstance(key, tuple) else (key,), strict=True))
        row["sizes"] = ",".join(str(int(s)) for s in g["team_size"])
        if full.empty:
            row.update(smallest=-1, mean=np.nan, ci95=np.nan)
        else:
            best = full.iloc[0]
            row.update(smallest=int(best["team_size"]), mean=float(best["mean"]), ci95=float(best["ci95"]))
        rows.append(row)
    res = pd.DataFrame(rows, columns=[*keys, "sizes", "smallest", "mean", "ci95"])
    order = [c for c in ("assignment", "contact", "period") if c in res.columns]
    return res.sort_values(order, kind="stable").reset_index(drop=True)


# --------------------------------------------------------------------------------------
# heterogeneous intruders
# --------------------------------------------------------------------------------------


def design_fast_share(out: str | Path, fast_speed: float) -> float:
    """The probability of ``fast_speed`` in the run's ``intruders.speed_ratio`` (from the tables' metadata).

    A number gives 1.0 if it is ``fast_speed`` and 0.0 otherwise; a choice gives the probability
    of that value (0.0 if not listed); anything else (a uniform interval, no such key, a table
    without the scenario metadata) gives NaN.
    """
    meta = ds.dataset(str(Path(out) / "trials"), format="parquet").schema.metadata or {}
    text = meta.get(b"tdsim.scenario")
    if text is None:
        return float("nan")
    spec = (yaml.safe_load(text.decode()) or {}).get("intruders", {}).get("speed_ratio")
    if isinstance(spec, (int, float)) and not isinstance(spec, bool):
        return 1.0 if float(spec) == fast_speed else 0.0
    if isinstance(spec, dict) and spec.get("distribution") == "choice":
        for v, q in zip(spec.get("values", []), spec.get("p", []), strict=False):
            if float(v) == fast_speed:
                return float(q)
        return 0.0
    return float("nan")


def fast_share_summary(outs: Sequence[str | Path], fast_speed: float | None = None) -> pd.DataFrame:
    """Capture fraction against the share of fast intruders, over runs that differ in that share.

    ``outs``: run folders with trials and intruders tables (the intruders table holds each intruder's
    ``speed_ratio``). ``fast_speed``: the speed ratio that counts as fast (default: the largest in
    the tables). ``share`` is the designed probability of a fast intruder (`design_fast_share`),
    or the realized share over the run's intruders where the design gives none.
    Per (share and the condition columns except scenario): n (trials), mean, sd, ci95, lo, hi of the
    per-trial capture fraction, realized (fast intruders / arrivals, pooled), and capture_fast,
    capture_slow (captured / arrived among the fast and among the other intruders, pooled; NaN
    where there are none). Sorted by the condition columns, then share.
    """
    frames = []
    for out in outs:
        tr = _trials(out)
        intr = load(out, "intruders", columns=["cell", "trial", "speed_ratio", "outcome"])
        frames.append((Path(out), tr, intr))
    if not frames:
        raise ValueError("outs: give at least one run folder")
    fast = float(max(float(i["speed_ratio"].max()) for _, _, i in frames)) if fast_speed is None else float(fast_speed)
    parts = []
    for out, tr, intr in frames:
        intr = intr.assign(is_fast=intr["speed_ratio"] >= fast, is_captured=intr["outcome"] == "captured").assign(
            fast_captured=lambda d: d["is_fast"] & d["is_captured"]
        )
        per = intr.groupby(["cell", "trial"]).agg(n_fast=("is_fast", "sum"), n_fast_captured=("fast_captured", "sum"))
        t = tr.merge(per.reset_index(), on=["cell", "trial"], how="left").fillna({"n_fast": 0, "n_fast_captured": 0})
        share = design_fast_share(out, fast)
        if not np.isfinite(share):
            share = float(t["n_fast"].sum() / max(int(t["n_arrived"].sum()), 1))
        parts.append(t.assign(share=share))
    df = pd.concat(parts, ignore_index=True)
    keys = [*_keys(df, drop=("scenario",)), "share"]
    g = df.groupby(keys, dropna=False, sort=False)
    res = fraction_intervals(
        g,
        arrived=("n_arrived", "sum"),
        captured=("n_captured", "sum"),
        fast=("n_fast", "sum"),
        fast_captured=("n_fast_captured", "sum"),
    )
    slow = res["arrived"] - res["fast"]
    res["realized"] = res["fast"] / res["arrived"].where(res["arrived"] > 0)
    res["capture_fast"] = res["fast_captured"] / res["fast"].where(res["fast"] > 0)
    res["capture_slow"] = (res["captured"] - res["fast_captured"]) / slow.where(slow > 0)
    return res.sort_values(keys, kind="stable").reset_index(drop=True)
