"""The defender study's report, ``OUT/STUDY.md``: every number comes from the study's tables."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pandas as pd

from tdsim.studies.study import SEED, TUNE_SEED
from tdsim.studies.study_gap_report import gap_markdown, information_markdown, yardsticks_markdown

NAMES = {
    "earliest_breach": "Earliest Breach",
    "best_wait": "tuned idle radius",
    "best_decline": "tuned threshold",
    "rollout": "rollout",
    "upper_bound": "upper bound (chain)",
}


def _pm(mean: float, ci: float, signed: bool = False) -> str:
    f = "+.4f" if signed else ".4f"
    if mean is None or (isinstance(mean, float) and math.isnan(mean)):
        return ""
    return f"{mean:{f}} ± {ci:.4f}" if not math.isnan(ci) else f"{mean:{f}}"


def _get(tab: pd.DataFrame, period: float, col: str) -> float:
    t = tab.set_index("period")
    return float(t.at[period, col]) if period in t.index else math.nan  # type: ignore[arg-type]


def _pick(value: float, default: str) -> str:
    return default if math.isnan(value) else f"{value:g}"


def _policy_name(label: str, picks: pd.DataFrame, period: float) -> str:
    """A policy of the gain table with its pick; a default pick is Earliest Breach itself."""
    if label == "learned":
        from tdsim.studies.study_rows import learned_periods

        # untrained periods play Earliest Breach's weights: a tie won by name must not read as a gain
        return "learned" if period in learned_periods() else "learned (no weights at this T: Earliest Breach)"
    col = {"best_wait": "idle_radius", "best_decline": "decline_threshold"}.get(label)
    if col is None:
        return NAMES.get(label, label)
    value = float(picks.at[period, col]) if period in picks.index else math.nan  # type: ignore[arg-type]
    if math.isnan(value):
        return "none better on the tuning trials (Earliest Breach)"
    return f"idle radius {value:g}" if col == "idle_radius" else f"declining threshold {value:g}"


def study_markdown(
    tables: dict[str, Any],
    tune: dict[str, pd.DataFrame],
    offline: pd.DataFrame,
    offline_policies: pd.DataFrame,
    size_name: str,
    size: dict[str, Any],
    seconds: dict[str, float],
    figures: list[Path],
) -> str:
    """The report: size, the yardsticks, the per-T table of the short instances (online, warned,
    offline, bound), the competitive ratios and the gap, the value of information, the capture
    fraction tables, the gains, Poisson, team, tuning."""
    ev, tu, ro = size["eval"], size["tune"], size["rollout"]
    per = tables["periodic"]
    picks = tables["picks"].set_index("period")
    periods = list(per["earliest_breach"]["period"])
    extra = [lab for lab in per if lab not in NAMES]
    label = "REDUCED SIZE" if size_name != "full" else "full size"
    team_bound_trials = ev.get("team_bound_trials", ev["bound_trials"])
    lines = [
        "# How good can a defender be?",
        "",
        f"Size: **{size_name}** ({label}). Tuning: {tu['run.trials']} trials x horizon {tu['run.horizon']:g} "
        f"per cell on seed {TUNE_SEED}. Evaluation: {ev['trials']} trials x horizon {ev['horizon']:g} per row "
        f"on seed {SEED} (other trials than the tuning's); the chain upper bound on the first "
        f"{ev['bound_trials']} of them"
        + (
            f" (summed over windows of {ev['bound_window']:g} of arrival time, `windowed_chain_bound`)"
            if ev.get("bound_window", 0.0) > 0.0
            else ""
        )
        + f", the team of 2 on {ev['team_trials']} (its bound on {team_bound_trials}), "
        f"rollout (M = {ro['samples']}, "
        f"H = {ro['lookahead']:g}, window end: {ro.get('end', 'fates')}) on {ro['trials']}. Wall time here: "
        f"tuning {seconds['tuning']:.0f} s, evaluation {seconds['evaluation']:.0f} s, offline optimum and "
        f"short instances {seconds['offline']:.0f} s (resumed parts "
        "count only what ran now). Paper parameters (r_T = 4, rho_A = 1, rho_T = 5, nu = 0.75). Intervals: "
        "95% normal over trials; differences paired by trial against Earliest Breach (same arrivals).",
        "",
        "The radius and the threshold are picked per period on the tuning seed (highest mean; the default "
        "game, radius 8/3 and never declining, is a candidate too, so a pick that is no better there is the "
        "default) and then evaluated on the evaluation seed, so their gains are not selection-biased. The "
        "'best policy' of the gain table is the highest evaluation mean among the tuned radius, the tuned "
        "threshold and rollout (and any extra row): a maximum of up to three means, biased upward by at "
        "most the spread of their intervals.",
        "",
    ]
    warned = bool(
        ev.get("warnings") and "warning_time" in offline_policies and (offline_policies["warning_time"] > 0).any()
    )
    lines += yardsticks_markdown()
    lines += gap_markdown(tables["gap"], offline, warned)
    voi = next((f for f in figures if "information" in f.name), None)
    lines += information_markdown(tables["information"], str(voi.relative_to(voi.parents[1])) if voi else None)
    lines += ["", "## Capture fraction against T (periodic arrivals)", ""]
    head = ["T", "Earliest Breach", "radius (tuned)", "its fraction", "minus EB", "threshold (tuned)", "its fraction"]
    head += ["minus EB", "rollout", "minus EB"] + [f"{x}" for x in extra] + [f"{x} minus EB" for x in extra]
    head += ["upper bound (chain)", "lower bound (Lemmas 1-2)"]
    lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    low = tables["lower_bound"]
    for t in periods:
        eb, w, d = per["earliest_breach"], per["best_wait"], per["best_decline"]
        ro_tab = per.get("rollout", pd.DataFrame(columns=["period"]))
        ub = per.get("upper_bound", pd.DataFrame(columns=["period"]))
        cells = [
            f"{t:g}",
            _pm(_get(eb, t, "mean"), _get(eb, t, "ci95")),
            _pick(float(picks.loc[t, "idle_radius"]), "8/3 (default)"),
            _pm(_get(w, t, "mean"), _get(w, t, "ci95")),
            _pm(_get(w, t, "diff"), _get(w, t, "diff_ci95"), True),
            _pick(float(picks.loc[t, "decline_threshold"]), "inf (default)"),
            _pm(_get(d, t, "mean"), _get(d, t, "ci95")),
            _pm(_get(d, t, "diff"), _get(d, t, "diff_ci95"), True),
            _pm(_get(ro_tab, t, "mean"), _get(ro_tab, t, "ci95")),
            _pm(_get(ro_tab, t, "diff"), _get(ro_tab, t, "diff_ci95"), True),
        ]
        cells += [_pm(_get(per[x], t, "mean"), _get(per[x], t, "ci95")) for x in extra]
        cells += [_pm(_get(per[x], t, "diff"), _get(per[x], t, "diff_ci95"), True) for x in extra]
        cells += [_pm(_get(ub, t, "mean"), _get(ub, t, "ci95")), f"{_get(low, t, 'bound'):.4f}"]
        lines.append("| " + " | ".join(cells) + " |")

    if "learned" in per:
        lines += ["", _learned_note(periods)]
    lines += [
        "",
        "## The best policy's gain over Earliest Breach (periodic arrivals)",
        "",
        "The policy with the largest mean gain over Earliest Breach paired by trial (on its own trials; "
        "rollout plays fewer), or Earliest Breach itself when no policy's mean gain is above 0. The pick "
        "is made on these evaluation trials, so the chosen gain is slightly optimistic.",
        "",
        "| T | best policy | its fraction | gain over EB (paired) | trials |",
        "|---|---|---|---|---|",
    ]
    for _, r in tables["best_gain"].iterrows():
        lines.append(
            f"| {r['period']:g} | "
            + (
                "Earliest Breach (no policy gains)"
                if r["policy"] == "earliest_breach"
                else _policy_name(str(r["policy"]), picks, float(r["period"]))
            )
            + " | "
            f"{_pm(r['mean'], r['ci95'])} | "
            f"{_pm(r['gain'], r['gain_ci95'], True)} | {int(r['n'])} |"
        )

    roll = per.get("rollout")
    if roll is not None and not roll.empty:
        eb = per["earliest_breach"]
        cost = [
            f"T = {t:g}: {_get(roll, t, 'seconds'):.2f} s against {_get(eb, t, 'seconds'):.2f} s"
            for t in roll["period"]
        ]
        lines += [
            "",
            "Rollout's cost, mean wall seconds per trial on this shared machine, against Earliest Breach's: "
            + "; ".join(cost)
            + ".",
        ]

    pois = tables["poisson"]
    lines += [
        "",
        "## Poisson arrivals of the same rate (1/T)",
        "",
        "The radius and threshold are the periodic picks (not re-tuned for Poisson).",
        "",
        "| T | Earliest Breach | tuned radius | minus EB | tuned threshold | minus EB | upper bound (chain) |",
        "|---|---|---|---|---|---|---|",
    ]
    for t in periods:
        eb, w, d, ub = (pois.get(k, pd.DataFrame(columns=["period"])) for k in NAMES if k != "rollout")
        cells = [f"{t:g}", _pm(_get(eb, t, "mean"), _get(eb, t, "ci95"))]
        for tab in (w, d):
            cells += [
                _pm(_get(tab, t, "mean"), _get(tab, t, "ci95")),
                _pm(_get(tab, t, "diff"), _get(tab, t, "diff_ci95"), True),
            ]
        cells.append(_pm(_get(ub, t, "mean"), _get(ub, t, "ci95")))
        lines.append("| " + " | ".join(cells) + " |")

    team, tb = tables["team2"], tables["team2_bound"]
    lines += [
        "",
        "## A team of 2 (Earliest Breach, stations on the guaranteed radius, independent assignment)",
        "",
        "`team: {size: 2, assignment: independent, contact: pair}`; the bound is twice one defender's "
        "chain bound from a free start (the same windows as the single bound), capped at the number of "
        "arrivals. 'minus one defender' is paired by trial.",
        "",
        "| T | team of 2 | minus one defender (EB) | upper bound (2 chains) |",
        "|---|---|---|---|",
    ]
    for t in periods:
        lines.append(
            f"| {t:g} | {_pm(_get(team, t, 'mean'), _get(team, t, 'ci95'))} | "
            f"{_pm(_get(team, t, 'diff'), _get(team, t, 'diff_ci95'), True)} | "
            f"{_pm(_get(tb, t, 'mean'), _get(tb, t, 'ci95'))} |"
        )

    chk = tables["bound_check"]
    bites = chk[(chk["bound"] < chk["n_arrived"]) & (chk["bound"] > 0)]
    lines += [
        "",
        "## The upper bound holds trial by trial",
        "",
        f"The chain bound is computed on the same arrivals and horizon as the policies' trials: "
        f"{len(chk)} (policy, trial) pairs compared, {int((~chk['holds']).sum())} where a policy captured "
        "more than the bound (it must be 0). Where the bound is below the number of arrivals, the policies "
        "reach at most "
        + (f"{(bites['n_captured'] / bites['bound']).max():.3f} of it." if len(bites) else "n/a (nowhere).")
        + " Single-defender pairs only where the bound has the same trial; the team against its 2-chain bound.",
    ]

    for key, col, title in (
        ("wait_all", "idle_radius", "idle radius"),
        ("decline_all", "decline_threshold", "threshold"),
    ):
        tab = tune[key]
        pivot = tab.pivot(index="period", columns=col, values="diff")
        lines += [
            "",
            f"## Tuning (seed {TUNE_SEED}): paired difference against Earliest Breach by {title} (mean over trials)",
            "",
        ]
        lines.append("| T | " + " | ".join(f"{c:g}" for c in pivot.columns) + " |")
        lines.append("|---|" + "---|" * len(pivot.columns))
        for t, row in pivot.iterrows():
            lines.append(f"| {t:g} | " + " | ".join(f"{v:+.4f}" for v in row) + " |")
    if figures:
        lines += ["", "## Figures", ""] + [f"- `{f.relative_to(f.parents[1])}`" for f in figures]
    return "\n".join(lines) + "\n"


def _learned_note(periods: list[float]) -> str:
    """Which periods the learned row played trained weights at, and how they were trained."""
    from tdsim.strategies.linear_score import load_weights
    from tdsim.studies.study_rows import LEARNED_GAME

    game = load_weights()["games"].get(LEARNED_GAME, {"periods": {}})
    trained = {float(t): e for t, e in game["periods"].items()}
    here = [t for t in periods if t in trained]
    untrained = [t for t in periods if t not in trained]
    how = "; ".join(
        f"T = {t:g}: {e['training']['episodes']} episodes in {e['training']['iterations']} CEM iterations, "
        f"{e['training']['minutes']:.1f} min, seed {e['training']['train_seed']}"
        for t, e in sorted(trained.items())
        if t in here
    )
    text = (
        "'learned' is `LinearScore` (`tdsim.strategies.linear_score`): a linear score of each capturable "
        "candidate's radius, distance, tau, time to capture, time to breach and contact flag, with an idle "
        "threshold, trained by the cross-entropy method in the Gymnasium environment "
        f"(`examples/train_linear_cem.py`, horizon-200 episodes). Trained weights at T = "
        f"{', '.join(f'{t:g}' for t in here) or 'none of these periods'}" + (f" ({how})" if how else "") + "."
    )
    if untrained:
        text += (
            f" At T = {', '.join(f'{t:g}' for t in untrained)} no weights were trained: the row plays Earliest "
            "Breach's weights, i.e. Earliest Breach itself (a difference of 0)."
        )
    return text
