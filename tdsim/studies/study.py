"""How good can a defender be? The issue-17 study (``tdsim study``, ``make study``).

Runs the study scenarios (``scenarios/study-*.yaml``: Earliest Breach as the paper plays it, the
waiting radius swept, the declining threshold swept) into ``OUT/<scenario>/`` (resumable, parallel,
like ``tdsim paper``), then the clairvoyant yardstick on short horizons (``OUT/clairvoyant.csv``,
kept between runs), and writes ``OUT/STUDY.md`` with its tables and ``OUT/figures/``.

Every study scenario uses the same seed, so trial i of every cell meets the same arrivals and the
differences against Earliest Breach are paired by (period, trial). The "best" radius and threshold
of a period are the ones with the highest mean there: picked on the same trials they are reported
on, so their gain is biased upward by the selection (a small bias where the intervals are narrow).
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path
from typing import Any

import pandas as pd

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
NAMES = ("study-baseline", "study-wait", "study-decline")

FULL: dict[str, Any] = {
    # horizon 2000 (not the paper's 1e4): the 255 cells cost about 2 h on 2 cores at this size
    # (measured from the quick run's 120 s for 6 trials x 600); 100 paired trials per cell
    "runs": {n: {"run.horizon": 2000.0} for n in NAMES},
    "clairvoyant": {
        "periods": [2.0, 3.0, 4.0, 6.0, 8.0, 10.0, 12.0, 15.0],
        "horizon": 50.0,
        "trials": 20,
        "limit": 60.0,
    },
}
QUICK: dict[str, Any] = {
    "runs": {n: {"run.trials": 6, "run.horizon": 600.0} for n in NAMES},
    "clairvoyant": {"periods": [4.0, 6.0, 8.0, 12.0], "horizon": 50.0, "trials": 3, "limit": 10.0},
}
SEED = 2023


def _log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def _ci(x: pd.Series) -> tuple[float, float, int]:
    """Mean and 95% normal half-width over trials."""
    n = int(x.count())
    sd = float(x.std()) if n > 1 else math.nan
    return float(x.mean()), 1.96 * sd / math.sqrt(n) if n > 1 else math.nan, n


def run_study(
    out: Path,
    quick: bool = False,
    workers: int | None = None,
    allow_code_change: bool = False,
    size: dict[str, Any] | None = None,
) -> Path:
    """Run everything (resuming what exists) and write ``OUT/STUDY.md``; returns its path.

    ``size``: replaces `FULL` / `QUICK` (``runs``: scenario -> dotted overrides; ``clairvoyant``:
    the arguments of `clairvoyant_table`).
    """
    from tdsim.io.runner import execute
    from tdsim.io.scenario import load_scenario

    if size is None:
        size = QUICK if quick else FULL
    out.mkdir(parents=True, exist_ok=True)
    plans = {name: load_scenario(SCENARIOS / f"{name}.yaml", over) for name, over in size["runs"].items()}
    t0 = time.perf_counter()
    for name, plan in plans.items():
        _log(f"== {name}: {len(plan.cells)} cell(s) x {plan.scenario.run.trials} trial(s)")
        execute(plan, out / name, workers=workers, allow_code_change=allow_code_change)
    t_runs = time.perf_counter() - t0
    cv = clairvoyant_table(out / "clairvoyant.csv", **size["clairvoyant"])
    horizon = float(plans["study-baseline"].scenario.run.horizon)
    trials = int(plans["study-baseline"].scenario.run.trials)
    tables = study_tables(out)
    figs = _figures(out, tables)
    text = study_markdown(tables, cv, quick, horizon, trials, t_runs, figs)
    path = out / "STUDY.md"
    path.write_text(text)
    _log(f"study {path}")
    return path


def _trials(out: Path, name: str) -> pd.DataFrame:
    from tdsim.analysis.summaries import load

    return load(out / name, "trials")


def study_tables(out: Path) -> dict[str, pd.DataFrame]:
    """Per period: Earliest Breach, every radius and threshold, the best of each (paired against
    Earliest Breach by trial) and the Lemma 1-2 lower bound."""
    from tdsim.model.bounds import bound_table
    from tdsim.model.params import PAPER_PARAMS

    base = _trials(out, "study-baseline")[["period", "trial", "capture_fraction"]]
    ref = base.rename(columns={"capture_fraction": "ref"})
    sweeps = {
        "wait": (_trials(out, "study-wait"), "idle_radius"),
        "decline": (_trials(out, "study-decline"), "decline_threshold"),
    }
    per_value: dict[str, pd.DataFrame] = {}
    best: dict[str, pd.DataFrame] = {}
    for key, (df, col) in sweeps.items():
        m = df.merge(ref, on=["period", "trial"], how="inner")
        m["diff"] = m["capture_fraction"] - m["ref"]
        rows = []
        for (period, value), g in m.groupby(["period", col]):
            mean, ci, n = _ci(g["capture_fraction"])
            dmean, dci, _ = _ci(g["diff"])
            rows.append(
                {"period": period, col: value, "n": n, "mean": mean, "ci95": ci, "diff": dmean, "diff_ci95": dci}
            )
        tab = pd.DataFrame(rows)
        per_value[key] = tab
        best[key] = tab.loc[tab.groupby("period")["mean"].idxmax()].reset_index(drop=True)
    rows = []
    for period, g in base.groupby("period"):
        mean, ci, n = _ci(g["capture_fraction"])
        rows.append({"period": period, "n": n, "mean": mean, "ci95": ci})
    eb = pd.DataFrame(rows)
    periods = [float(t) for t in eb["period"]]
    lower = bound_table(PAPER_PARAMS, periods)[["period", "bound"]]
    return {
        "earliest_breach": eb,
        "lower_bound": lower,
        **{f"{k}_all": v for k, v in per_value.items()},
        **{f"{k}_best": v for k, v in best.items()},
    }


def clairvoyant_table(path: Path, periods: list[float], horizon: float, trials: int, limit: float) -> pd.DataFrame:
    """Clairvoyant captures against Earliest Breach's on the same arrivals and horizon, per trial.

    Rows already in ``path`` (same period, trial, horizon, limit) are kept, so a rerun resumes.
    """
    from tdsim.engine import EngineOptions, TrialSpec, run_trial
    from tdsim.io.runner import trial_rng
    from tdsim.model.arrivals import PeriodicArrivals
    from tdsim.model.params import PAPER_PARAMS
    from tdsim.strategies import make_strategy
    from tdsim.studies.clairvoyant import clairvoyant

    old = pd.read_csv(path) if path.exists() else pd.DataFrame()
    rows: list[dict[str, Any]] = [{str(k): v for k, v in r.items()} for r in old.to_dict("records")]
    have = {(r["period"], r["trial"], r["horizon"], r["limit"]) for r in rows}
    for period in periods:
        for trial in range(trials):
            if (period, trial, horizon, limit) in have:
                continue
            arrivals = PeriodicArrivals(period).schedule(horizon, trial_rng(SEED, trial))
            spec = TrialSpec(
                PAPER_PARAMS, PeriodicArrivals(period), make_strategy("earliest_breach"), horizon, EngineOptions()
            )
            online = int(run_trial(spec, trial_rng(SEED, trial)).summary["n_captured"])
            res = clairvoyant(PAPER_PARAMS, arrivals, horizon, time_limit=limit)
            rows.append(
                {
                    "period": period,
                    "trial": trial,
                    "horizon": horizon,
                    "limit": limit,
                    "arrivals": len(arrivals),
                    "online": online,
                    "clairvoyant": res.captures,
                    "bound": res.bound,
                    "proven": res.proven,
                    "nodes": res.nodes,
                    "solves": res.solves,
                    "seconds": res.seconds,
                }
            )
            _log(
                f"clairvoyant T={period:g} trial {trial}: online {online}, clairvoyant {res.captures} "
                f"({'proven' if res.proven else f'not proven, bound {res.bound}'}, {res.seconds:.1f} s)"
            )
            pd.DataFrame(rows).to_csv(path, index=False)
    df = pd.DataFrame(rows)
    return df[df["period"].isin(periods) & (df["horizon"] == horizon) & (df["limit"] == limit)].reset_index(drop=True)


def _figures(out: Path, tables: dict[str, pd.DataFrame]) -> list[Path]:
    try:
        from tdsim.viz.study import fig_study_periods
    except ImportError:  # pragma: no cover - matplotlib is a dependency
        return []
    return [fig_study_periods(tables, out / "figures" / "study_capture_vs_period.png")]


def _pm(mean: float, ci: float) -> str:
    return f"{mean:.4f} ± {ci:.4f}" if not math.isnan(ci) else f"{mean:.4f}"


def study_markdown(
    tables: dict[str, pd.DataFrame],
    cv: pd.DataFrame,
    quick: bool,
    horizon: float,
    trials: int,
    seconds: float,
    figures: list[Path],
) -> str:
    """The study report: what was run, its size, and the tables (numbers from the Parquet tables)."""
    eb = tables["earliest_breach"].set_index("period")
    wait = tables["wait_best"].set_index("period")
    dec = tables["decline_best"].set_index("period")
    low = tables["lower_bound"].set_index("period")
    size = "REDUCED SIZE (--quick)" if quick else "full size"
    lines = [
        "# How good can a defender be? (issue 17)",
        "",
        f"Size: **{size}**: {trials} trials x horizon {horizon:g} per cell, seed {SEED}; the runs took "
        f"{seconds:.0f} s of wall time here. Paper parameters (r_T = 4, rho_A = 1, rho_T = 5, nu = 0.75), "
        "periodic arrivals. Intervals are 95% normal intervals over trials; differences are paired by "
        "trial against Earliest Breach (same arrivals). The best radius and threshold are picked per "
        "period on the same trials (selection bias upward).",
        "",
        "## Capture fraction against T",
        "",
        "| T | Earliest Breach | best idle radius | its fraction | minus EB | best threshold | its fraction | "
        "minus EB | lower bound (Lemmas 1-2) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for t in eb.index:
        w, d = wait.loc[t], dec.loc[t]
        lines.append(
            f"| {t:g} | {_pm(eb.loc[t, 'mean'], eb.loc[t, 'ci95'])} | {w['idle_radius']:g} | "
            f"{_pm(w['mean'], w['ci95'])} | "
            f"{_pm(w['diff'], w['diff_ci95'])} | {d['decline_threshold']:g} | {_pm(d['mean'], d['ci95'])} | "
            f"{_pm(d['diff'], d['diff_ci95'])} | {low.loc[t, 'bound']:.4f} |"
        )
    for key, col, title in (
        ("wait_all", "idle_radius", "idle radius"),
        ("decline_all", "decline_threshold", "threshold"),
    ):
        tab = tables[key]
        pivot = tab.pivot(index="period", columns=col, values="diff")
        lines += ["", f"## Paired difference against Earliest Breach by {title} (mean over trials)", ""]
        lines.append("| T | " + " | ".join(f"{c:g}" for c in pivot.columns) + " |")
        lines.append("|---|" + "---|" * len(pivot.columns))
        for t, row in pivot.iterrows():
            lines.append(f"| {t:g} | " + " | ".join(f"{v:+.4f}" for v in row) + " |")
    lines += ["", "## Clairvoyant yardstick (short horizons)", ""]
    if cv.empty:
        lines.append("(not run)")
    else:
        lines += [
            f"Horizon {cv['horizon'].iloc[0]:g}, time limit {cv['limit'].iloc[0]:g} s per trial "
            "(`tdsim.studies.clairvoyant`: the simplified game stated there). Competitive ratio = "
            "Earliest Breach's captures / clairvoyant captures per trial (trials where the search was cut "
            "use the best sequence found, so their ratio is an upper estimate).",
            "",
            "| T | trials | proven | arrivals | EB captures | clairvoyant captures | ratio (mean) | ratio (min) "
            "| s/trial |",
            "|---|---|---|---|---|---|---|---|---|",
        ]
        for period, g in cv.groupby("period"):
            t = float(period)  # type: ignore[arg-type]
            ratio = g["online"] / g["clairvoyant"].where(g["clairvoyant"] > 0)
            lines.append(
                f"| {t:g} | {len(g)} | {int(g['proven'].sum())} | {g['arrivals'].mean():.1f} | "
                f"{g['online'].mean():.2f} | {g['clairvoyant'].mean():.2f} | {ratio.mean():.3f} | "
                f"{ratio.min():.3f} | {g['seconds'].mean():.2f} |"
            )
    if figures:
        lines += ["", "## Figures", ""] + [f"- `{f.relative_to(f.parents[1])}`" for f in figures]
    return "\n".join(lines) + "\n"
