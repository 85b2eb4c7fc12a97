"""Result tables to tidy summaries (pandas only, no plotting).

Every function takes a run's output folder (``OUT/trials``, ``OUT/intruders``, ...)
and reads the Parquet tables written by `tdsim.io.runner.execute`. Frames keep the
label columns (cell, strategy, weight, period, planner, replan, trial) so they can be
grouped and merged; ``cell`` identifies a grid point of the scenario uniquely, the
other labels describe it.

Definitions
-----------
Capture fraction over time (`capture_fraction_over_time`), per trial and time t:

* ``arrived(t)``  = number of intruders with ``t_arrival <= t`` (an intruder that
  arrives at t counts at t; with periodic arrivals at 0, T, 2T, ... this is
  ``floor(t/T) + 1``, one more than the paper's denominator ``floor(t/T)``);
* ``captured(t)`` = number of intruders with ``outcome == 'captured'`` and
  ``t_end <= t`` (a capture counts from the instant it happens);
* ``breached(t)`` = the same for ``outcome == 'breached'``;
* ``capture_fraction(t) = captured(t) / arrived(t)``, NaN when nothing has arrived.

At the horizon this is exactly the trials table's ``capture_fraction``
(``n_captured / n_arrived``; intruders still active at the horizon count as
arrived and not captured).

Intervals over trials are normal 95% intervals: ``mean +- 1.96 sd / sqrt(n)`` with
the sample standard deviation (``ddof=1``); with fewer than two trials sd and the
interval are NaN.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pyarrow.parquet as pq

from tdsim.io.integrity import IntegrityError, TableWarning, checked_table, stem_range
from tdsim.io.records import FILL_FOR_OLDER_TABLES, TABLES

Z95 = 1.96
"""Normal quantile of the 95% intervals."""

LABELS = ("scenario", "cell", "strategy", "weight", "period", "trial")
"""Label columns carried by every table."""

GAME_COLUMNS = ("target_radius", "sensing_radius", "tsr_width", "speed_ratio")
"""The game parameters, stored per trial in the trials table."""

CELL_COLUMNS = ("cell", "strategy", "weight", "period", "planner", "replan")
"""Columns describing a cell in the summaries (``cell`` alone identifies it)."""

OUTCOMES = ("captured", "breached", "escaped", "active")

SIDE_COLUMNS = ("angles", "angle_candidates", "capture_point")
"""The intruders' side of a cell (the angle distribution, the adversarial angles' candidate count, the
capture-point rule): summarised apart; the distribution and the rule are printed when a cell leaves the
default (uniform angles, the farthest capture point), the candidate count when it differs between cells."""

_SIDE_DEFAULTS = {"angles": "uniform", "capture_point": "farthest"}

_STRING_COLUMNS = ("scenario", "cell", "strategy", "planner", "replan", "arrivals", "outcome", "mode", "kind")
_FLOAT_COLUMNS = ("weight", "period")
_INT_COLUMNS = ("trial", "intruder", "seg", "target", "captured_by", "defender", "angle_candidates")


# --------------------------------------------------------------------------------------
# loading
# --------------------------------------------------------------------------------------


def load(out: str | Path, table: str, columns: Sequence[str] | None = None, *, partial: bool = False) -> pd.DataFrame:
    """One result table of the run in ``out`` as a DataFrame (all its files).

    ``columns`` reads only those columns (the intruders table of a long run is large).

    Strings have pandas' string dtype, ``weight`` and ``period`` are float64 (weight
    NaN for strategies without one), ``trial``/``intruder``/``seg``/``target`` int64;
    ``trials.angle_candidates`` is int64 when every trial has adversarial angles, else float64
    with NaN for the others. Columns added after a table was first written
    (`tdsim.io.records.FILL_FOR_OLDER_TABLES`: ``intruders.captured_by``, ``defender_path.defender``,
    ``events.defender``, ``trials.angle_candidates``, ...) are filled with the value older tables
    mean (NaN: not recorded), so analysis code can rely on them.

    Every file is checked first against the folder's chunk records (size, sha256, row count),
    with or without the folder's manifest, and its rows must be the cell and trials its name
    says. A table whose run has tasks still to do (a run is writing it, or was interrupted)
    raises `tdsim.io.integrity.PartialTable` saying how many tasks are complete; with
    ``partial=True`` the complete tasks are read, a `TableWarning` says the table is partial,
    and ``df.attrs["partial"]`` holds ``{"tasks", "complete", "incomplete"}``. A folder without a
    manifest is read when its files agree with their records, with a `TableWarning` (its
    completeness cannot be told). Raises `tdsim.io.integrity.IntegrityError` naming the files
    that disagree, ValueError for an unknown table name and FileNotFoundError naming the folder
    and table when the table was not recorded (or holds no file).
    """
    if table not in TABLES:
        raise ValueError(f"table={table!r}: must be one of {', '.join(TABLES)}")
    root = Path(out)
    path = root / table
    if not root.is_dir():
        raise FileNotFoundError(f"results folder {str(root)!r} does not exist (looking for table {table!r})")
    checked = checked_table(root, table, partial=partial)
    files = checked.files
    if files is None:  # no manifest and no chunk records to check against: every visible file
        files = sorted(p for p in path.glob("*.parquet") if not p.name.startswith((".", "_"))) if path.is_dir() else []
    if not files:
        raise FileNotFoundError(
            f"results folder {str(root)!r} has no {table!r} table (no {table}/*.parquet); "
            "tables are recorded per the scenario's record: list"
            + ("" if checked.note is None else f" ({checked.note})")
        )
    if checked.note is not None:
        warnings.warn(checked.note, TableWarning, stacklevel=2)
    fill = FILL_FOR_OLDER_TABLES.get(table, {})
    parts = []
    for f in files:
        have = pq.read_schema(f).names
        want = have if columns is None else [c for c in columns if c in have]
        missing = [c for c in (fill if columns is None else [c for c in columns if c in fill]) if c not in have]
        part = pq.read_table(f, columns=want).to_pandas()
        if checked.files is not None:
            _check_rows_match_name(f, part if {"cell", "trial"} <= set(part.columns) else None, table)
        for c in missing:
            part[c] = fill[c]
        parts.append(part)
    df = pd.concat(parts, ignore_index=True) if len(parts) > 1 else parts[0]
    unknown = [c for c in (columns or []) if c not in df.columns]
    if unknown:
        raise ValueError(f"columns={unknown!r}: not in the {table} table of {str(root)!r}")
    if columns is not None:
        df = df[list(columns)]
    for c, v in fill.items():
        if c in df.columns and df[c].isna().any():  # written as nulls before the engine filled it
            df[c] = df[c].fillna(v)
    if table == "trials" and columns is None:
        df = _with_replan(df)
    df = _fix_dtypes(df)
    if checked.incomplete:
        df.attrs["partial"] = {"tasks": checked.tasks, "complete": checked.complete, "incomplete": checked.incomplete}
    return df


def _check_rows_match_name(path: Path, part: pd.DataFrame | None, table: str) -> None:
    """A chunk's rows are the cell and trial range its name says (a file copied over another is caught
    even where its record was rewritten to match)."""
    span = stem_range(path.stem)
    if span is None:
        return
    if part is None:
        part = pq.read_table(path, columns=["cell", "trial"]).to_pandas()
    key, start, stop = span
    cells = set(part["cell"].astype(str))
    trials = part["trial"].to_numpy()
    wrong = cells - {key} or (len(trials) and (trials.min() < start or trials.max() >= stop))
    if not wrong and table == "trials" and sorted(trials.tolist()) != list(range(start, stop)):
        wrong = True
    if wrong:
        raise IntegrityError(
            f"{path}: holds rows of cell(s) {sorted(cells)} trials {int(trials.min()) if len(trials) else '-'}.."
            f"{int(trials.max()) if len(trials) else '-'}, its name says cell {key} trials {start}..{stop - 1} "
            "(a file copied over another?); rerun the same `tdsim run` after deleting its chunk record "
            f"_tdsim_chunks/{path.stem}.json"
        )


def _with_replan(trials: pd.DataFrame) -> pd.DataFrame:
    """Trials written before tdsim recorded the replan rule get replan = 'n/a'."""
    return trials if "replan" in trials.columns else trials.assign(replan="n/a")


def _fix_dtypes(df: pd.DataFrame) -> pd.DataFrame:
    df = df.copy()
    for c in _STRING_COLUMNS:
        if c in df.columns:
            df[c] = df[c].astype("str")
    for c in _FLOAT_COLUMNS:
        if c in df.columns:
            df[c] = df[c].astype("float64")
    for c in _INT_COLUMNS:
        if c in df.columns and not df[c].isna().any():
            df[c] = df[c].astype("int64")
    return df.reset_index(drop=True)


def _trials(out: str | Path) -> pd.DataFrame:
    return load(out, "trials").sort_values(["cell", "trial"], kind="stable").reset_index(drop=True)


def sample_half_width(x: np.ndarray) -> float:
    """The normal 95% half-width ``Z95 sd / sqrt(n)`` of the mean of the sample ``x`` (sd with one degree of
    freedom taken; NaN below two values)."""
    return Z95 * float(x.std(ddof=1)) / math.sqrt(len(x)) if len(x) > 1 else math.nan


def mean_ci95(x: pd.Series) -> tuple[float, float, int]:
    """Mean, normal 95% half-width (NaN below two values) and count of the values of ``x`` that are not NaN."""
    n = int(x.count())
    sd = float(x.std()) if n > 1 else math.nan
    return float(x.mean()), Z95 * sd / math.sqrt(n) if n > 1 else math.nan, n


def _ci(df: pd.DataFrame, mean: str, sd: str, n: str) -> pd.DataFrame:
    sd_v = df[sd].where(df[n] >= 2)
    df[sd] = sd_v
    half = Z95 * sd_v / np.sqrt(df[n].where(df[n] > 0))
    df["ci95"] = half
    df["lo"] = df[mean] - half
    df["hi"] = df[mean] + half
    return df


def fraction_intervals(groups: Any, **sums: tuple[str, str]) -> pd.DataFrame:
    """Per group of trials: n, mean, sd, ci95, lo, hi of the per-trial capture fraction (normal 95%
    interval), plus the named aggregations ``sums`` (pandas ``agg`` pairs), one row per group."""
    res = groups.agg(
        n=("capture_fraction", "count"),
        mean=("capture_fraction", "mean"),
        sd=("capture_fraction", "std"),
        **sums,
    ).reset_index()
    return _ci(res, "mean", "sd", "n")


# --------------------------------------------------------------------------------------
# capture fraction as a function of game duration (Fig. 4)
# --------------------------------------------------------------------------------------


def default_times(out: str | Path, n: int = 60) -> np.ndarray:
    """~n log-spaced times from the smallest period to the horizon (both included)."""
    tr = load(out, "trials")
    horizon = float(tr["horizon"].max())
    t0 = float(tr["period"].min())
    if not np.isfinite(t0) or t0 <= 0.0 or t0 >= horizon:
        t0 = horizon / 100.0
    return np.unique(np.geomspace(t0, horizon, n))


def capture_fraction_over_time(out: str | Path, times: Sequence[float] | np.ndarray | None = None) -> pd.DataFrame:
    """Capture fraction up to each time t, per trial (see the module docstring).

    Returns one row per (cell, trial, t) with columns cell, strategy, weight,
    period, planner, replan, trial, t, arrived, captured, breached, capture_fraction.
    Trials without any intruder row (possible with Poisson arrivals) give
    arrived = 0 and a NaN fraction. Default times: `default_times`.
    """
    ts = default_times(out) if times is None else np.sort(np.asarray(times, dtype=float))
    if ts.ndim != 1 or ts.size == 0:
        raise ValueError("times: give a non-empty 1-d sequence of times")
    tr = _trials(out)
    intr = load(out, "intruders", columns=["cell", "trial", "t_arrival", "outcome", "t_end"])
    groups = {k: g for k, g in intr.groupby(["cell", "trial"], sort=False)}
    rows_keys = tr[[*CELL_COLUMNS, "trial"]]
    nt = ts.size
    arrived = np.zeros((len(rows_keys), nt), dtype=np.int64)
    captured = np.zeros_like(arrived)
    breached = np.zeros_like(arrived)
    for i, (cell, trial) in enumerate(zip(rows_keys["cell"], rows_keys["trial"], strict=True)):
        g = groups.get((cell, trial))
        if g is None:
            continue
        ta = np.sort(g["t_arrival"].to_numpy(dtype=float))
        arrived[i] = np.searchsorted(ta, ts, side="right")
        out_v = g["outcome"].to_numpy()
        te = g["t_end"].to_numpy(dtype=float)
        captured[i] = np.searchsorted(np.sort(te[out_v == "captured"]), ts, side="right")
        breached[i] = np.searchsorted(np.sort(te[out_v == "breached"]), ts, side="right")
    res = rows_keys.loc[rows_keys.index.repeat(nt)].reset_index(drop=True)
    res["t"] = np.tile(ts, len(rows_keys))
    res["arrived"] = arrived.ravel()
    res["captured"] = captured.ravel()
    res["breached"] = breached.ravel()
    res["capture_fraction"] = res["captured"] / res["arrived"].where(res["arrived"] > 0).astype(float)
    return res


def summarize_over_time(curves: pd.DataFrame | str | Path, times: Sequence[float] | None = None) -> pd.DataFrame:
    """Per cell and time: mean capture fraction over trials with a 95% interval.

    ``curves`` is a frame from `capture_fraction_over_time` or a results folder.
    Columns: cell, strategy, weight, period, planner, replan, t, n (trials with a defined
    fraction), mean, sd, ci95 (half-width), lo, hi, arrived and captured (means
    over trials).
    """
    df = curves if isinstance(curves, pd.DataFrame) else capture_fraction_over_time(curves, times)
    keys = [*CELL_COLUMNS, "t"]
    g = df.groupby(keys, dropna=False, sort=True)
    res = g.agg(
        n=("capture_fraction", "count"),
        mean=("capture_fraction", "mean"),
        sd=("capture_fraction", "std"),
        arrived=("arrived", "mean"),
        captured=("captured", "mean"),
    ).reset_index()
    return _ci(res, "mean", "sd", "n")


# --------------------------------------------------------------------------------------
# per-cell summaries (Fig. 5)
# --------------------------------------------------------------------------------------


def period_summary(out: str | Path) -> pd.DataFrame:
    """Per cell (strategy, weight, period, planner, replan): capture fraction at the horizon over trials.

    Columns: cell, strategy, weight, period, planner, replan, arrivals, the four game
    parameters, horizon, n (trials), mean, sd, ci95, lo, hi (normal 95% interval
    over trials of the per-trial capture fraction), arrivals_mean (mean intruders
    arrived per trial), captured_mean, warning_time, warned_idle, angles, angle_candidates and
    capture_point (those the trials have). Sorted by strategy, weight, planner, replan, period.
    Grouping is by cell, so grids over game parameters are never pooled.
    """
    tr = _trials(out)
    sides = [c for c in SIDE_COLUMNS if c in tr.columns]
    keys = [*CELL_COLUMNS, "arrivals", *GAME_COLUMNS, "horizon", "warning_time", "warned_idle", *sides]
    g = tr.groupby(keys, dropna=False, sort=False)
    res = fraction_intervals(g, arrivals_mean=("n_arrived", "mean"), captured_mean=("n_captured", "mean"))
    order = ["strategy", "weight", "planner", "replan", "period", "cell"]
    return res.sort_values(order, kind="stable").reset_index(drop=True)


def cell_summary(trials: pd.DataFrame | str | Path) -> pd.DataFrame:
    """Per cell: the run's summary (what `tdsim run` prints), from a trials frame or a folder.

    Columns: the cell columns, warning_time, warned_idle, angles, angle_candidates and capture_point
    (those the trials have), trials, capture_fraction (mean over trials), ci95 (normal
    95% half-width, NaN below two trials), arrived, captured, breached, escaped,
    deviations (summed), events_per_s and us_per_intruder (over the cell's trials'
    ``wall_seconds``: the engine's speed, or, for cells run in lockstep, what the cell cost
    as its share of the shared games). Sorted by strategy, weight, planner, replan, period.
    """
    tr = _with_replan(trials) if isinstance(trials, pd.DataFrame) else _trials(trials)
    apart = [c for c in ("warning_time", "warned_idle", *SIDE_COLUMNS) if c in tr.columns]
    g = tr.groupby([*CELL_COLUMNS, *apart], dropna=False, sort=False)
    df = g.agg(
        trials=("trial", "size"),
        capture_fraction=("capture_fraction", "mean"),
        sd=("capture_fraction", "std"),
        arrived=("n_arrived", "sum"),
        captured=("n_captured", "sum"),
        breached=("n_breached", "sum"),
        escaped=("n_escaped", "sum"),
        deviations=("plan_deviations", "sum"),
        events=("events", "sum"),
        wall=("wall_seconds", "sum"),
    ).reset_index()
    df = _ci(df, "capture_fraction", "sd", "trials").drop(columns=["sd", "lo", "hi"])
    df["events_per_s"] = df["events"] / df["wall"]
    df["us_per_intruder"] = 1e6 * df["wall"] / df["arrived"]
    order = ["strategy", "weight", "planner", "replan", "period", *apart, "cell"]
    return df.sort_values(order, kind="stable").reset_index(drop=True)


def _is_reference(strategy: pd.Series, weight: pd.Series) -> pd.Series:
    """Earliest Breach: the preset, or weighted_distance with w = 0."""
    return (strategy == "earliest_breach") | ((strategy == "weighted_distance") & (weight == 0.0))


def paired_differences(out: str | Path) -> pd.DataFrame:
    """Per cell: capture fraction minus Earliest Breach's, paired by trial (same arrivals).

    The reference is the Earliest Breach cell (``earliest_breach``, or ``weighted_distance`` with
    w = 0) with the same period, planner, replan, arrivals, game parameters, horizon, warning time,
    angle distribution (and candidate count) and capture-point rule. Trial i of both cells meets the
    same arrivals, so the per-trial differences remove the arrival noise the two means share.
    Columns: the cell columns, arrivals, the game parameters, horizon, warning_time, warned_idle,
    angles, angle_candidates and capture_point (those the trials have), ref_cell, n (paired trials),
    mean, sd, ci95, lo, hi of the difference. Cells without a reference (or the reference itself)
    are left out.
    """
    tr = _trials(out)
    sides = [c for c in SIDE_COLUMNS if c in tr.columns]  # a lure cell is paired with a lure reference
    group = ["period", "planner", "replan", "warning_time", "warned_idle", *sides, "arrivals", *GAME_COLUMNS, "horizon"]
    is_ref = _is_reference(tr["strategy"], tr["weight"])
    ref = tr[is_ref][[*group, "trial", "cell", "capture_fraction"]].rename(
        columns={"cell": "ref_cell", "capture_fraction": "ref_cf"}
    )
    warned = ["warning_time", "warned_idle", *sides]
    if ref.empty:
        cols = [*CELL_COLUMNS, "arrivals", *GAME_COLUMNS, "horizon", *warned, "ref_cell"]
        return pd.DataFrame(columns=[*cols, "n", "mean", "sd", "ci95", "lo", "hi"])
    m = tr[~is_ref].merge(ref, on=[*group, "trial"], how="inner")
    m["diff"] = m["capture_fraction"] - m["ref_cf"]
    g = m.groupby([*CELL_COLUMNS, "arrivals", *GAME_COLUMNS, "horizon", *warned, "ref_cell"], dropna=False, sort=False)
    res = g.agg(n=("diff", "count"), mean=("diff", "mean"), sd=("diff", "std")).reset_index()
    res = _ci(res, "mean", "sd", "n")
    return res.sort_values(["strategy", "weight", "planner", "replan", "period"], kind="stable").reset_index(drop=True)


def outcome_shares(out: str | Path) -> pd.DataFrame:
    """Per cell: pooled counts and shares of captured / breached / escaped / active intruders.

    Counts are summed over the cell's trials (from the trials table) and divided by
    the summed arrivals, so the four shares add up to 1. Columns: cell, strategy,
    weight, period, planner, replan, trials, arrived, captured, breached, escaped, active,
    share_captured, share_breached, share_escaped, share_active.
    """
    tr = _trials(out)
    g = tr.groupby(list(CELL_COLUMNS), dropna=False, sort=False)
    res = g.agg(
        trials=("trial", "size"),
        arrived=("n_arrived", "sum"),
        captured=("n_captured", "sum"),
        breached=("n_breached", "sum"),
        escaped=("n_escaped", "sum"),
        active=("n_active", "sum"),
    ).reset_index()
    denom = res["arrived"].where(res["arrived"] > 0).astype(float)
    for o in OUTCOMES:
        res[f"share_{o}"] = res[o] / denom
    order = ["strategy", "weight", "planner", "replan", "period", "cell"]
    return res.sort_values(order, kind="stable").reset_index(drop=True)


def game_parameters(out: str | Path) -> list[dict[str, float]]:
    """The distinct game parameter sets of the run (from the trials table)."""
    tr = load(out, "trials")
    uniq = tr[list(GAME_COLUMNS)].drop_duplicates()
    return [{str(k): float(v) for k, v in row.items()} for row in uniq.to_dict("records")]


def format_summary(df: pd.DataFrame) -> str:
    """The summary table as text; a replan column appears when a cell re-decides at arrivals, a
    warning-time column when a cell has one, angle and capture-point columns when a cell's
    intruders leave the defaults (uniform angles, the farthest point), an angle-candidates column
    when the cells' adversarial candidate counts differ ('-': angles that are not adversarial)."""
    show_replan = "replan" in df.columns and bool((df["replan"] != "capture").any())
    rp_h = f" {'replan':>7}" if show_replan else ""
    sides = [c for c in SIDE_COLUMNS if c in df.columns and _shows_side(df[c], _SIDE_DEFAULTS.get(c))]
    texts = {c: [_side_text(v) for v in df[c]] for c in sides}
    widths = {c: max(len(c), *(len(t) for t in texts[c])) for c in sides}
    rp_h += "".join(f" {c.replace('_', ' '):>{widths[c]}}" for c in sides)
    show_warning = "warning_time" in df.columns and bool((df["warning_time"] != 0).any())
    show_rule = show_warning and "warned_idle" in df.columns and bool((df["warned_idle"] != "waiting_point").any())
    wt_h = (f" {'warning':>7}" if show_warning else "") + (f" {'warned idle':>13}" if show_rule else "")
    lines = [
        f"{'strategy':<18} {'w':>5} {'T':>6} {'planner':>7}{rp_h}{wt_h} {'trials':>6} {'capture fraction':>22} "
        f"{'arrived':>9} {'capt':>7} {'breach':>7} {'esc':>5} {'dev':>4} {'ev/s':>8} {'us/intr':>8}"
    ]
    for i, r in enumerate(df.itertuples(index=False)):
        w = "-" if pd.isna(r.weight) else f"{r.weight:g}"
        rp = (f" {r.replan:>7}" if show_replan else "") + "".join(f" {texts[c][i]:>{widths[c]}}" for c in sides)
        wt = (f" {r.warning_time:>7g}" if show_warning else "") + (f" {r.warned_idle:>13}" if show_rule else "")
        ci = "n/a" if pd.isna(r.ci95) else f"{r.ci95:.4f}"
        lines.append(
            f"{r.strategy:<18} {w:>5} {r.period:>6g} {r.planner:>7}{rp}{wt} {r.trials:>6d} "
            f"{r.capture_fraction:>12.4f} ± {ci:<7} {r.arrived:>9d} {r.captured:>7d} {r.breached:>7d} "
            f"{r.escaped:>5d} {r.deviations:>4d} {r.events_per_s:>8.0f} {r.us_per_intruder:>8.1f}"
        )
    return "\n".join(lines)


def _shows_side(values: pd.Series, default: str | None) -> bool:
    """A side column is printed when a cell leaves its default, or (no default: the candidate count)
    when the cells differ in it (NA, for angles that are not adversarial, counts as one value)."""
    if default is None:
        return values.nunique(dropna=False) > 1
    return bool((values != default).any())


def _side_text(value: Any) -> str:
    """A side column's value as printed: '-' for NA, counts as integers."""
    if pd.isna(value):
        return "-"
    if isinstance(value, (float, np.floating)) and float(value).is_integer():
        return str(int(value))
    return str(value)
