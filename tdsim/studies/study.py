"""How good can a defender be? The defender study (``tdsim study``, ``make study``).

Three stages, each resumable (a rerun with the same size only plays what is missing):

1. **Tuning** on seed `TUNE_SEED`: the scenarios ``scenarios/study-{baseline,wait,decline}.yaml``
   (Earliest Breach, the idle radius swept 0..7, the declining threshold swept 7..16; T = 1..15)
   run into ``OUT/tune/<scenario>/`` by the parallel runner. Per period the *pick* is the radius
   (threshold) with the highest mean capture fraction there, or the default game (radius 8/3,
   never decline) when no swept value beats Earliest Breach on these trials.
2. **Evaluation** on seed `SEED`, other trials than the tuning's (separate seeds: the pick's
   gain is not biased by having been selected on the trials it is reported on): Earliest Breach,
   the picked radius, the picked threshold, rollout (a subset of periods; Python-built), any
   extra policy handed to `run_study` (the hook for the learned policy), and the chain upper
   bound on the same arrivals; the same for Poisson arrivals of rate 1/T (the periodic picks);
   a team of 2 running Earliest Breach from stations on the guaranteed radius, with its bound.
   All in ``OUT/rows.csv`` (`tdsim.studies.study_rows`), trial i of every row on the same arrivals.
   With warning time in the game, Earliest Breach and rollout again at warning times of T, 2T
   and 4T (``eval.warnings``, multiples of T; the value of information).
3. **The offline optimum** on short instances of n arrivals (`tdsim.studies.study_offline`,
   ``OUT/offline.csv``: the free-motion search, the api search, the chain bound) and every
   single-defender policy, online and warned, on the same instances (``OUT/offline_rows.csv``):
   the per-T table, the competitive ratios and the decomposition of the gap.

Then ``OUT/STUDY.md`` (`tdsim.studies.study_report`) and ``OUT/figures/``.
"""

from __future__ import annotations

import functools
import math
import time
from pathlib import Path
from typing import Any

import pandas as pd

from tdsim.analysis.summaries import Z95, mean_ci95
from tdsim.studies.progress import Reporter
from tdsim.studies.study_offline import gap_table, instance_horizon, offline_table, value_of_information
from tdsim.studies.study_rows import Row, StrategyFactory, evaluate_rows, rollout_factory, warning_supported

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
NAMES = ("study-baseline", "study-wait", "study-decline")
PERIODS = [float(t) for t in range(1, 16)]
SEED = 2023
"""The evaluation seed (the paper study's)."""
TUNE_SEED = 2024
"""The tuning seed: the radius and threshold are picked on its trials, never on SEED's."""
TEAM = "{size: 2, assignment: independent, contact: pair}"

FULL: dict[str, Any] = {
    "periods": PERIODS,
    "tune": {"run.trials": 40, "run.horizon": 2000.0},
    "eval": {
        "trials": 100,
        "horizon": 2000.0,
        "bound_trials": 10,
        "team_trials": 40,
        "team_bound_trials": 10,
        # one chain over 2000 at T = 1 took 296 s on trial 0; windows of 200 of arrival time 48-69 s
        # (loaded machine), 845 captures against 837 (T = 2: 7 s, 520 against 515)
        "bound_window": 200.0,
        "warnings": [1.0, 2.0, 4.0],
    },
    "rollout": {"periods": [1.0, 2.0, 3.0, 4.0, 6.0, 8.0, 10.0, 12.0], "trials": 20, "samples": 16, "lookahead": 20.0},
    "offline": {"periods": [2.0, 3.0, 4.0, 6.0, 8.0, 10.0, 12.0, 15.0], "arrivals": 10, "trials": 20, "limit": 60.0},
}
MEDIUM: dict[str, Any] = {
    # about 2.5 x quick: what fits in ~15-20 minutes on this shared 2-core machine
    "periods": PERIODS,
    "tune": {"run.trials": 6, "run.horizon": 600.0},
    "eval": {
        "trials": 10,
        "horizon": 600.0,
        "bound_trials": 2,
        "team_trials": 6,
        "bound_window": 200.0,
        "warnings": [1.0, 2.0, 4.0],
    },
    "rollout": {"periods": [1.0, 2.0, 4.0, 8.0], "trials": 4, "samples": 8, "lookahead": 20.0},
    "offline": {"periods": [2.0, 4.0, 6.0, 8.0, 12.0], "arrivals": 8, "trials": 6, "limit": 30.0},
}
QUICK: dict[str, Any] = {
    "periods": PERIODS,
    "tune": {"run.trials": 4, "run.horizon": 400.0},
    "eval": {
        "trials": 6,
        "horizon": 400.0,
        "bound_trials": 2,
        "team_trials": 4,
        "bound_window": 200.0,
        "warnings": [1.0, 2.0, 4.0],
    },
    "rollout": {"periods": [2.0, 4.0, 8.0], "trials": 3, "samples": 4, "lookahead": 20.0},
    "offline": {"periods": [2.0, 4.0, 8.0, 12.0], "arrivals": 8, "trials": 3, "limit": 10.0},
}
SIZES = {"quick": QUICK, "medium": MEDIUM, "full": FULL}


def run_study(
    out: Path,
    quick: bool = False,
    workers: int | None = None,
    allow_code_change: bool = False,
    size: dict[str, Any] | str | None = None,
    policies: dict[str, StrategyFactory] | None = None,
    verbose: bool = False,
    progress: bool | None = None,
) -> Path:
    """Run everything (resuming what exists) and write ``OUT/STUDY.md``; returns its path.

    ``size``: a name of `SIZES` or a dict shaped like `FULL` (default: QUICK if ``quick`` else
    FULL). ``policies``: extra single-defender policies evaluated like rollout (label -> picklable
    factory ``period -> Strategy``): the hook for the learned policy.
    Says one line per step on stderr, with progress bars on a terminal (``progress``: True / False to
    force them); ``verbose`` adds a line per task and per offline instance.
    """
    from tdsim.io.runner import warm_kernels

    if isinstance(size, str) and size not in SIZES:  # before any work
        raise ValueError(f"size={size!r}: give one of {', '.join(SIZES)}")
    warm_kernels()  # before the bars: the notice of a first compile gets a line of its own
    with Reporter("study", len(NAMES) + 4, verbose, progress) as report:
        return _run_study(out, workers, allow_code_change, size, quick, policies, report)


def _run_study(
    out: Path,
    workers: int | None,
    allow_code_change: bool,
    size: dict[str, Any] | str | None,
    quick: bool,
    policies: dict[str, StrategyFactory] | None,
    report: Reporter,
) -> Path:
    """`run_study`'s steps, each reported to ``report``."""
    from tdsim.io.runner import execute
    from tdsim.io.scenario import load_scenario

    if size is None:
        size = "quick" if quick else "full"
    name = size if isinstance(size, str) else "custom"
    if isinstance(size, str):
        size = SIZES[size]
    periods = [float(t) for t in size["periods"]]
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    over = {**size["tune"], "run.seed": TUNE_SEED, "arrivals.period": periods}
    for scenario in NAMES:
        plan = load_scenario(SCENARIOS / f"{scenario}.yaml", over)
        report.start(f"tune {scenario}")
        t1 = time.perf_counter()
        stats = execute(plan, out / "tune" / scenario, workers=workers, allow_code_change=allow_code_change)
        report.done(
            f"tune {scenario}: {len(plan.cells)} cell(s) x {plan.scenario.run.trials} trial(s): "
            f"{time.perf_counter() - t1:.1f} s ({stats['trials_run']} trial(s) run, {stats['trials_skipped']} resumed)"
        )
    tune = tuning_tables(out / "tune")
    t_tune = time.perf_counter() - t0

    picks = tune["picks"].set_index("period")
    ev = size["eval"]
    warnings = [float(w) for w in ev.get("warnings", [])] if warning_supported() else []
    rows = study_rows(
        periods,
        picks,
        size["rollout"],
        policies or {},
        bound_window=float(ev.get("bound_window", 0.0)),
        warnings=warnings,
    )
    trials = {
        "*": ev["trials"],
        "upper_bound": ev["bound_trials"],
        # the team's bound: chains from a free start (as dear as the single bound with windows)
        "team2_upper_bound": ev.get("team_bound_trials", ev["bound_trials"]),
        "team2_earliest_breach": ev["team_trials"],
        "rollout": size["rollout"]["trials"],
    }
    t1 = time.perf_counter()
    report.start("evaluation")
    evaluation = evaluate_rows(
        out / "rows.csv", rows, trials, float(ev["horizon"]), SEED, workers, report.detail, report.progress
    )
    t_eval = time.perf_counter() - t1
    report.done(f"evaluation: {len(rows)} row(s): {t_eval:.1f} s; rows {out / 'rows.csv'}")

    t2 = time.perf_counter()
    off = size["offline"]
    report.start("offline optimum")
    offline = offline_table(
        out / "offline.csv", off["periods"], int(off["arrivals"]), off["trials"], off["limit"], log=report.detail
    )
    report.done(f"offline optimum: {len(offline)} instance(s): {time.perf_counter() - t2:.1f} s")
    report.start("policies on the short instances")
    parts = []
    for t in off["periods"]:
        short = study_rows([t], picks, size["rollout"], policies or {}, cv=True, warnings=warnings)
        parts.append(
            evaluate_rows(
                out / "offline_rows.csv",
                short,
                off["trials"],
                instance_horizon(t, int(off["arrivals"])),
                SEED,
                workers,
                report.detail,
                report.progress,
            )
        )
    offline_policies = pd.concat(parts, ignore_index=True)
    t_cv = time.perf_counter() - t2
    report.done(f"policies on the short instances: rows {out / 'offline_rows.csv'}")

    from tdsim.studies.study_report import study_markdown

    tables = study_tables(evaluation, tune, periods)
    tables["gap"] = gap_table(offline, offline_policies)
    tables["information"] = value_of_information(evaluation)
    figs = _figures(out, tables)
    seconds = {"tuning": t_tune, "evaluation": t_eval, "offline": t_cv}
    text = study_markdown(tables, tune, offline, offline_policies, name, size, seconds, figs)
    path = out / "STUDY.md"
    path.write_text(text)
    report.done(f"study {path} ({sum(seconds.values()):.0f} s)")
    return path


def _defender_wait(radius: float) -> str:
    if math.isnan(radius):
        return "{strategy: earliest_breach}"
    return f"{{strategy: earliest_breach, idle_stop: radius, idle_radius: {radius!r}}}"


def _defender_decline(threshold: float) -> str:
    if math.isnan(threshold):
        return "{strategy: earliest_breach}"
    return f"{{strategy: declining, decline_threshold: {threshold!r}}}"


def study_rows(
    periods: list[float],
    picks: pd.DataFrame,
    rollout: dict[str, Any],
    policies: dict[str, StrategyFactory],
    cv: bool = False,
    bound_window: float = 0.0,
    warnings: list[float] | None = None,
) -> list[Row]:
    """Every evaluation row (``cv``: only the periodic single-defender policies, for the short
    instances of the offline optimum). ``picks``: indexed by period, columns ``idle_radius`` and
    ``decline_threshold`` (NaN: the default game won the tuning). ``bound_window``: the chain
    bound rows' windows (`windowed_chain_bound`; 0: one chain over the horizon). ``warnings``
    (multiples of T > 0): Earliest Breach and rollout again with that warning time."""
    rows: list[Row] = []
    roll = functools.partial(
        rollout_factory,
        samples=int(rollout["samples"]),
        lookahead=float(rollout["lookahead"]),
        end=str(rollout.get("end", "fates")),
    )
    processes = ("periodic",) if cv else ("periodic", "poisson")
    for t in periods:
        radius, threshold = (
            (float(picks.at[t, "idle_radius"]), float(picks.at[t, "decline_threshold"]))  # type: ignore[arg-type]
            if t in picks.index
            else (math.nan, math.nan)
        )
        for process in processes:
            rows += [
                Row("earliest_breach", process, t),
                Row("best_wait", process, t, _defender_wait(radius)),
                Row("best_decline", process, t, _defender_decline(threshold)),
            ]
            if not cv:
                rows.append(Row("upper_bound", process, t, kind="bound", bound_window=bound_window))
        with_rollout = cv or t in [float(x) for x in rollout["periods"]]
        if with_rollout:
            rows.append(Row("rollout", "periodic", t, factory=roll))
        rows += [Row(label, "periodic", t, factory=f) for label, f in policies.items()]
        for w in warnings or []:
            rows.append(Row("earliest_breach", "periodic", t, warning_time=w * t))
            if with_rollout:
                warned = functools.partial(roll, warning_time=w * t)
                rows.append(Row("rollout", "periodic", t, factory=warned, warning_time=w * t))
        if not cv:
            rows += [
                Row("team2_earliest_breach", "periodic", t, team=TEAM),
                Row("team2_upper_bound", "periodic", t, kind="bound", defenders=2, bound_window=bound_window),
            ]
    return rows


def _trials(folder: Path) -> pd.DataFrame:
    from tdsim.analysis.summaries import load

    return load(folder, "trials")


def tuning_tables(tune: Path) -> dict[str, pd.DataFrame]:
    """The tuning sweeps paired against Earliest Breach by (period, trial), and the picks."""
    base = _trials(tune / "study-baseline")[["period", "trial", "capture_fraction"]]
    ref = base.rename(columns={"capture_fraction": "ref"})
    eb = base.groupby("period")["capture_fraction"].mean()
    out: dict[str, pd.DataFrame] = {}
    picks = pd.DataFrame({"period": eb.index})
    for key, scenario, col in (
        ("wait", "study-wait", "idle_radius"),
        ("decline", "study-decline", "decline_threshold"),
    ):
        m = _trials(tune / scenario).merge(ref, on=["period", "trial"], how="inner")
        m["diff"] = m["capture_fraction"] - m["ref"]
        rows = []
        for (period, value), g in m.groupby(["period", col]):
            mean, ci, n = mean_ci95(g["capture_fraction"])
            dmean, dci, _ = mean_ci95(g["diff"])
            rows.append(
                {"period": period, col: value, "n": n, "mean": mean, "ci95": ci, "diff": dmean, "diff_ci95": dci}
            )
        tab = pd.DataFrame(rows)
        out[f"{key}_all"] = tab
        best = tab.loc[tab.groupby("period")["mean"].idxmax()].set_index("period")
        # the default game is a candidate too: a swept value must beat it on the tuning trials
        chosen = [
            # a margin against rounding: a value identical to EB trial by trial must not win by 1e-17
            float(best.loc[t, col]) if t in best.index and best.loc[t, "mean"] > eb.loc[t] + 1e-12 else math.nan
            for t in picks["period"]
        ]
        picks[col] = chosen
    out["picks"] = picks
    out["earliest_breach"] = eb.reset_index()
    return out


def _paired(df: pd.DataFrame, label: str, process: str, ref: str = "earliest_breach") -> pd.DataFrame:
    """Per period: mean and interval of ``label``, and its paired difference against ``ref``
    (both without warning time)."""
    if "warning_time" in df.columns:
        df = df[df["warning_time"] == 0.0]
    a = df[(df["label"] == label) & (df["process"] == process)]
    b = df[(df["label"] == ref) & (df["process"] == process)][["period", "trial", "capture_fraction"]]
    m = a.merge(b.rename(columns={"capture_fraction": "ref"}), on=["period", "trial"], how="left")
    m["diff"] = m["capture_fraction"] - m["ref"]
    g = m.groupby("period")
    out = pd.DataFrame(
        {
            "n": g["capture_fraction"].count(),
            "mean": g["capture_fraction"].mean(),
            "ci95": _half_width(g["capture_fraction"]),
            "diff": g["diff"].mean(),
            "diff_ci95": _half_width(g["diff"]),
            "seconds": g["seconds"].mean(),
        }
    ).reset_index()
    return out[["period", "n", "mean", "ci95", "diff", "diff_ci95", "seconds"]]


def _half_width(g: Any) -> pd.Series:
    """The 95% normal half-width of each group (NaN for one trial), as in `mean_ci95`."""
    n = g.count()
    return (Z95 * g.std() / n.pow(0.5)).where(n > 1)


def study_tables(evaluation: pd.DataFrame, tune: dict[str, pd.DataFrame], periods: list[float]) -> dict[str, Any]:
    """Every table of the report from the evaluation rows (paired by trial) and the tuning."""
    from tdsim.model.bounds import bound_table
    from tdsim.model.params import PAPER_PARAMS

    labels = [lab for lab in dict.fromkeys(evaluation["label"]) if not str(lab).startswith("team2_")]
    tables: dict[str, Any] = {}
    for process in ("periodic", "poisson"):
        tables[process] = {lab: _paired(evaluation, lab, process) for lab in labels}
    tables["team2"] = _paired(evaluation, "team2_earliest_breach", "periodic")
    tables["team2_bound"] = _paired(evaluation, "team2_upper_bound", "periodic")
    tables["lower_bound"] = bound_table(PAPER_PARAMS, periods)[["period", "bound"]]
    tables["picks"] = tune["picks"]
    tables["best_gain"] = best_gain(evaluation)
    tables["bound_check"] = bound_check(evaluation)
    return tables


POLICIES = ("best_wait", "best_decline", "rollout")


def best_gain(evaluation: pd.DataFrame, extra: tuple[str, ...] = ()) -> pd.DataFrame:
    """Per period (periodic arrivals): the policy with the largest gain over Earliest Breach,
    paired by trial (policies run on different numbers of trials, so their plain means are not
    comparable; each gain is on that policy's own trials, all of which Earliest Breach also
    played), with its interval. Earliest Breach itself is the answer (gain 0) when no policy's
    mean gain is above 0. Ties go to the earlier label (tuned, then look-ahead, then the extra
    policies). The pick is made on the evaluation trials among a handful of policies, so the
    chosen gain is slightly optimistic (its interval is not adjusted for the choice)."""
    rows = []
    labels = [lab for lab in dict.fromkeys(evaluation["label"]) if lab in POLICIES or lab in extra]
    labels += [
        lab
        for lab in dict.fromkeys(evaluation["label"])
        if lab not in labels and lab not in ("earliest_breach", "upper_bound") and not str(lab).startswith("team2_")
    ]
    per = {lab: _paired(evaluation, lab, "periodic").set_index("period") for lab in labels}
    reference = _paired(evaluation, "earliest_breach", "periodic").set_index("period")
    for period in sorted(set(evaluation["period"])):
        best_label, best = "earliest_breach", 0.0
        for lab in labels:
            if period in per[lab].index and float(per[lab].loc[period, "diff"]) > best:
                best_label, best = lab, float(per[lab].loc[period, "diff"])
        if best_label == "earliest_breach" and period not in reference.index:
            continue
        r = (per[best_label] if best_label != "earliest_breach" else reference).loc[period]
        rows.append(
            {
                "period": period,
                "policy": best_label,
                "mean": r["mean"],
                "ci95": r["ci95"],
                "gain": r["diff"],
                "gain_ci95": r["diff_ci95"],
                "n": r["n"],
            }
        )
    return pd.DataFrame(rows)


def bound_check(evaluation: pd.DataFrame) -> pd.DataFrame:
    """Every single-defender policy trial that has the chain bound on the same arrivals: its
    captures, the bound, and whether the bound holds (it must, trial by trial)."""
    bound = evaluation[evaluation["label"] == "upper_bound"][["process", "period", "trial", "n_captured"]]
    pol = evaluation[(evaluation["kind"] == "policy") & ~evaluation["label"].astype(str).str.startswith("team2_")]
    m = pol.merge(bound.rename(columns={"n_captured": "bound"}), on=["process", "period", "trial"], how="inner")
    m["holds"] = m["n_captured"] <= m["bound"]
    team = evaluation[evaluation["label"] == "team2_earliest_breach"]
    tb = evaluation[evaluation["label"] == "team2_upper_bound"][["period", "trial", "n_captured"]]
    t = team.merge(tb.rename(columns={"n_captured": "bound"}), on=["period", "trial"], how="inner")
    t["holds"] = t["n_captured"] <= t["bound"]
    cols = ["label", "process", "period", "trial", "n_arrived", "n_captured", "bound", "holds"]
    return pd.concat([m, t], ignore_index=True)[cols]


def _figures(out: Path, tables: dict[str, Any]) -> list[Path]:
    try:
        from tdsim.viz.study import fig_study_periods, fig_value_of_information
    except ImportError:  # pragma: no cover - matplotlib is a dependency
        return []
    return [
        fig_study_periods(tables, out / "figures" / "study_capture_vs_period.png"),
        fig_value_of_information(tables["information"], out / "figures" / "study_value_of_information.png"),
    ]
