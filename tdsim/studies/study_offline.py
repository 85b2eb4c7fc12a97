"""The defender study's short instances: the offline optimum, the online and warned policies on the
same arrivals, the bound, and the online/offline gap decomposed.

An instance is trial i of seed `SEED` at period T with a horizon of n T (``arrivals``: n
arrivals), short enough for the free-motion search to prove its optimum in seconds. On each:

- **the free-motion offline optimum** (`tdsim.studies.clairvoyant.clairvoyant` with
  ``motion="free"``): the most captures of a defender that knows every arrival and may fly ahead
  to waiting points on the next arrival's ray, idle to any of the study's stop radii and engage
  the first intruder by the paper's rule, every non-target contact played by the game's rule
  (its plans are plays of the game); a cut search gives its best plan and a bound;
- **the best of the strategy API** (``motion="api"``, the historical yardstick, contacts played
  alike): a class inside the free one, so the reported optimum ``offline`` is the larger of the
  two (they differ only where the free search was cut);
- **the chain upper bound** (`capture_chain_bound`) of the same arrivals;
- **the policies** (`tdsim.studies.study_rows`), played by the engine on the same arrivals and
  horizon: the online ones (no warning) and, where the game has warning time, Earliest Breach and
  rollout with every arrival announced w = T, 2T, 4T before it spawns.

`gap_table` turns them into the per-T table (online, best online, best warned per w, offline,
bound, with intervals), the competitive ratios against the free-motion optimum and the gap
decomposition: offline - best online = (best warned at 4T - best online), what warning time
recovers, + (offline - best warned at 4T), what remains.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from tdsim.analysis.summaries import mean_ci95

SEED = 2023
"""The evaluation seed (the study's)."""
WARNINGS = (0.0, 1.0, 2.0, 4.0)
"""The study's warning times, in multiples of T."""
CONTACTS = "play"
"""How the searches treat non-target contacts (written with each row: a resume reuses only rows of it)."""


def instance_horizon(period: float, arrivals: int) -> float:
    """The horizon of an instance with ``arrivals`` arrivals at ``period`` (at 0, T, ..., (n-1) T)."""
    return arrivals * period


def _log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def offline_table(
    path: Path,
    periods: Sequence[float],
    arrivals: int,
    trials: int,
    limit: float,
    log: Callable[[str], None] | None = None,
) -> pd.DataFrame:
    """Per instance: Earliest Breach's captures (the engine), the api and free-motion searches and
    the chain bound. Rows already in ``path`` (same period, trial, horizon, limit) are kept, so a
    rerun resumes; ``log`` receives a line per instance (default: stderr)."""
    from tdsim.engine import EngineOptions, TrialSpec, run_trial
    from tdsim.io.trial_specs import trial_rng
    from tdsim.model.arrivals import PeriodicArrivals
    from tdsim.model.capture_rate_bound import capture_chain_bound
    from tdsim.model.params import PAPER_PARAMS
    from tdsim.strategies import make_strategy
    from tdsim.studies.clairvoyant import clairvoyant

    say = log or _log
    old = pd.read_csv(path) if path.exists() else pd.DataFrame()
    # rows of another decision class (written before contacts were played) are searched again
    rows: list[dict[str, Any]] = [
        {str(k): v for k, v in r.items()} for r in old.to_dict("records") if r.get("contacts") == CONTACTS
    ]
    have = {(r["period"], r["trial"], r["horizon"], r["limit"]) for r in rows}
    for period in periods:
        horizon = instance_horizon(period, arrivals)
        for trial in range(trials):
            if (period, trial, horizon, limit) in have:
                continue
            schedule = PeriodicArrivals(period).schedule(horizon, trial_rng(SEED, trial))
            spec = TrialSpec(
                PAPER_PARAMS, PeriodicArrivals(period), make_strategy("earliest_breach"), horizon, EngineOptions()
            )
            online = int(run_trial(spec, trial_rng(SEED, trial)).summary["n_captured"])
            # the api class lies inside the free class: a cut free search is never reported below it
            api = clairvoyant(PAPER_PARAMS, schedule, horizon, time_limit=limit)
            free = clairvoyant(PAPER_PARAMS, schedule, horizon, motion="free", time_limit=limit)
            chain = capture_chain_bound(PAPER_PARAMS, schedule, horizon).captures
            rows.append(
                {
                    "period": period,
                    "trial": trial,
                    "horizon": horizon,
                    "limit": limit,
                    "arrivals": len(schedule),
                    "online": online,
                    "contacts": CONTACTS,
                    "api": api.captures,
                    "api_proven": api.proven,
                    "free": free.captures,
                    "free_bound": free.bound,
                    "free_proven": free.proven,
                    "free_nodes": free.nodes,
                    "offline": max(free.captures, api.captures),
                    "chain_bound": chain,
                    "seconds": api.seconds + free.seconds,
                }
            )
            say(
                f"offline T={period:g} trial {trial}: online {online}, api {api.captures}, free {free.captures} "
                f"({'proven' if free.proven else f'not proven, bound {free.bound}'}, {free.seconds:.1f} s), "
                f"chain bound {chain}"
            )
            pd.DataFrame(rows).to_csv(path, index=False)
    df = pd.DataFrame(rows)
    if df.empty:
        return df
    wanted = [(t, instance_horizon(t, arrivals)) for t in periods]
    keep = [
        (p, h) in wanted and lim == limit for p, h, lim in zip(df["period"], df["horizon"], df["limit"], strict=True)
    ]
    return df[keep].sort_values(["period", "trial"]).reset_index(drop=True)


def _mean_ci(x: pd.Series) -> tuple[float, float]:
    mean, half, _ = mean_ci95(x)
    return mean, half


def _per_trial(policies: pd.DataFrame, period: float, label: str, warning: float) -> pd.Series:
    """Captures per trial of one policy at warning ``warning`` x T (indexed by trial)."""
    p = policies[
        (policies["label"] == label)
        & (policies["period"] == period)
        & ((policies["warning_time"] - warning * period).abs() < 1e-9)
    ]
    return p.set_index("trial")["n_captured"].astype(float)


def _best(policies: pd.DataFrame, period: float, warning: float, trials: pd.Index) -> tuple[str, pd.Series]:
    """The policy with the most mean captures at this warning time on these trials (ties: the first
    label, Earliest Breach first); ("", empty) when none was played."""
    labels = [lab for lab in dict.fromkeys(policies["label"]) if lab != "earliest_breach"]
    best_label, best = "", pd.Series(dtype=float)
    for lab in ["earliest_breach", *labels]:
        s = _per_trial(policies, period, lab, warning).reindex(trials)
        if s.isna().any() or s.empty:
            continue
        if best.empty or s.mean() > best.mean() + 1e-12:
            best_label, best = lab, s
    return best_label, best


def gap_table(offline: pd.DataFrame, policies: pd.DataFrame) -> pd.DataFrame:
    """Per period, on the short instances, as capture fractions (captures / arrivals, mean and 95%
    half-width over trials): Earliest Breach, the best online policy, the best warned policy at
    each warning time of `WARNINGS`, the free-motion optimum, the api search, the chain bound; the
    competitive ratios against the free-motion optimum (mean over trials of policy / optimum, and
    the worst trial); and the gap decomposition, paired by trial. The best policies are picked
    on these same instances (slightly optimistic). Columns ending ``_ci`` are half-widths."""
    rows: list[dict[str, Any]] = []
    for period, g in offline.groupby("period"):
        t = float(period)  # type: ignore[arg-type]
        g = g.set_index("trial")
        n = g["arrivals"].astype(float)
        row: dict[str, Any] = {"period": t, "trials": len(g), "arrivals": float(n.mean())}
        row["free_proven"] = int(g["free_proven"].sum())
        free = g["offline"].astype(float)
        for key, s in (("free", free), ("api", g["api"].astype(float)), ("bound", g["chain_bound"].astype(float))):
            row[key], row[f"{key}_ci"] = _mean_ci(s / n)
        series: dict[str, pd.Series] = {}
        for w in WARNINGS:
            label, s = _best(policies, t, w, g.index)
            tag = "online" if w == 0 else f"warned_{w:g}T"
            row[f"{tag}_policy"] = label
            series[tag] = s
            row[tag], row[f"{tag}_ci"] = _mean_ci(s / n) if label else (math.nan, math.nan)
            ratio = s / free.where(free > 0)
            row[f"{tag}_ratio"] = float(ratio.mean()) if label else math.nan
            row[f"{tag}_ratio_worst"] = float(ratio.min()) if label else math.nan
        eb = _per_trial(policies, t, "earliest_breach", 0.0).reindex(g.index)
        row["earliest_breach"], row["earliest_breach_ci"] = _mean_ci(eb / n)
        eb_ratio = eb / free.where(free > 0)
        row["earliest_breach_ratio"], row["earliest_breach_ratio_worst"] = float(eb_ratio.mean()), float(eb_ratio.min())
        online = series["online"]
        row["gap"], row["gap_ci"] = _mean_ci((free - online) / n) if not online.empty else (math.nan, math.nan)
        warned = series["warned_4T"]
        if warned.empty or online.empty:
            row["recovered"] = row["recovered_ci"] = row["remaining"] = row["remaining_ci"] = math.nan
        else:
            row["recovered"], row["recovered_ci"] = _mean_ci((warned - online) / n)
            row["remaining"], row["remaining_ci"] = _mean_ci((free - warned) / n)
        # checks: no policy above the offline optimum where it is proven, none above the bound
        played = policies[policies["period"] == t]
        m = played.merge(g[["offline", "free_proven", "chain_bound"]], left_on="trial", right_index=True)
        row["above_free"] = int(((m["n_captured"] > m["offline"]) & m["free_proven"]).sum())
        row["above_bound"] = int((m["n_captured"] > m["chain_bound"]).sum()) + int(
            (g["offline"] > g["chain_bound"]).sum()
        )
        # a proven free-motion optimum below the api class it contains would be a search error
        row["free_below_api"] = int(((g["free"] < g["api"]) & g["free_proven"]).sum())
        row["pairs"] = len(m)
        rows.append(row)
    return pd.DataFrame(rows)


def value_of_information(
    evaluation: pd.DataFrame, labels: Sequence[str] = ("earliest_breach", "rollout")
) -> pd.DataFrame:
    """Per (period, warning time in multiples of T) on the long evaluation rows (periodic
    arrivals): each policy's capture fraction and its paired difference against Earliest Breach
    without warning, on the trials both played. One row per (period, warning, label)."""
    rows: list[dict[str, Any]] = []
    ev = evaluation[(evaluation["process"] == "periodic") & (evaluation["kind"] == "policy")]
    ref = ev[(ev["label"] == "earliest_breach") & (ev["warning_time"] == 0.0)].set_index(["period", "trial"])
    for (label, period, wt), g in ev[ev["label"].isin(labels)].groupby(["label", "period", "warning_time"]):
        t = float(period)  # type: ignore[arg-type]
        g = g.set_index(["period", "trial"])
        both = g.index.intersection(ref.index)
        mean, ci = _mean_ci(g["capture_fraction"])
        diff, diff_ci = _mean_ci(g.loc[both, "capture_fraction"] - ref.loc[both, "capture_fraction"])
        rows.append(
            {
                "period": t,
                "warning": float(wt) / t,  # type: ignore[arg-type]
                "label": label,
                "n": len(g),
                "mean": mean,
                "ci95": ci,
                "diff": diff,
                "diff_ci95": diff_ci,
            }
        )
    return (
        pd.DataFrame(rows).sort_values(["period", "warning", "label"]).reset_index(drop=True)
        if rows
        else pd.DataFrame(columns=["period", "warning", "label", "n", "mean", "ci95", "diff", "diff_ci95"])
    )
