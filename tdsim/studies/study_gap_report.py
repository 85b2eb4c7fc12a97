"""The study report's sections on the yardsticks: what each one is and is not, the per-T table on
the short instances (online, warned, offline, bound), the competitive ratios against the
free-motion optimum, the gap decomposed, and the value of information. Every number comes from
`tdsim.studies.study_offline`'s tables."""

from __future__ import annotations

import math
from typing import Any

import pandas as pd

from tdsim.studies.study_offline import WARNINGS

YARDSTICKS = (
    "- **Earliest Breach** is the paper's policy, online and without warning; it is the baseline "
    "every difference is paired against, not a yardstick of what is possible.",
    "- **The best online policy** is the best mean among the policies played here (tuned radius, tuned "
    "threshold, rollout, any extra), picked on the trials it is reported on; it is what these policies "
    "reach, not the best online policy there is.",
    "- **The best warned policy at w** is the better of Earliest Breach and rollout when every arrival is "
    "announced w before it spawns; it is a lower estimate of what that information is worth, not its value.",
    '- **The free-motion offline optimum** (`clairvoyant(..., motion="free")`) is the most captures of a '
    "defender that knows every arrival, may wait ahead on the next arrival's ray and idles as any policy "
    "here does, every contact played by the game's rule, exact within that class (proven where the search "
    "finished, and never below a policy played here); it is not the optimum over every motion of the game.",
    '- **The api search** (`motion="api"`) is the best of the strategy API\'s decisions with the whole '
    "future known; it is neither an optimum (the free class gains on it) nor a bound on online policies.",
    "- **The chain upper bound** holds for every defender, online or offline, trial by trial; it is loose "
    "(it ignores each chase's own duration), not an estimate of the optimum.",
)


def _pm(mean: float, ci: float, signed: bool = False) -> str:
    if mean is None or (isinstance(mean, float) and math.isnan(mean)):
        return "not run"
    f = "+.3f" if signed else ".3f"
    return f"{mean:{f}} ± {ci:.3f}" if not math.isnan(ci) else f"{mean:{f}}"


def _tag(w: float) -> str:
    return "online" if w == 0 else f"warned_{w:g}T"


def _name(label: str) -> str:
    return {"earliest_breach": "EB", "best_wait": "radius", "best_decline": "threshold"}.get(label, label)


def yardsticks_markdown() -> list[str]:
    """What each yardstick is and is not, one sentence each."""
    return ["", "## What each yardstick is and is not", "", *YARDSTICKS]


def gap_markdown(gap: pd.DataFrame, offline: pd.DataFrame, warned: bool) -> list[str]:
    """The per-T table, the competitive ratios and the decomposition (short instances)."""
    lines = ["", "## Online, warned, offline and the bound, per T (short instances)", ""]
    if gap.empty:
        return [*lines, "(not run)"]
    limit = float(offline["limit"].iloc[0])
    lines += [
        f"Trial i of seed 2023 with the horizon of {round(gap['arrivals'].max())} arrivals (n T), the "
        f"searches cut at {limit:g} s. Capture fraction (captures / arrivals), mean ± 95% half-width over "
        "the trials; the policy picked is in brackets (best on these same trials: slightly optimistic). "
        + (
            ""
            if warned
            else "This game has no warning time yet (`defender: {warning_time: w}`): the warned columns say 'not run'. "
        )
        + "A cut free-motion search gives its best plan found, or the api class's where that is more (a lower "
        "estimate of the optimum; 'proven' counts the finished searches).",
        "",
    ]
    head = ["T", "trials", "proven", "Earliest Breach", "best online"]
    head += [f"best warned, w = {w:g}T" for w in WARNINGS if w > 0]
    head += ["offline (free motion)", "api search", "upper bound (chain)"]
    lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in gap.to_dict("records"):
        cells = [f"{r['period']:g}", str(r["trials"]), f"{r['free_proven']}/{r['trials']}"]
        cells.append(_pm(r["earliest_breach"], r["earliest_breach_ci"]))
        for w in WARNINGS:
            tag = _tag(w)
            cell = _pm(r[tag], r[f"{tag}_ci"])
            cells.append(cell + (f" ({_name(r[f'{tag}_policy'])})" if r[f"{tag}_policy"] else ""))
        cells += [_pm(r["free"], r["free_ci"]), _pm(r["api"], r["api_ci"]), _pm(r["bound"], r["bound_ci"])]
        lines.append("| " + " | ".join(cells) + " |")
    checks = int(gap["above_free"].sum()), int(gap["above_bound"].sum()), int(gap["pairs"].sum())
    lines += [
        "",
        f"Checks on these instances: {checks[0]} (policy, trial) pairs of {checks[2]} above a proven free-motion "
        f"optimum, {checks[1]} above the chain bound (counting the offline plans), "
        f"{int(gap['free_below_api'].sum())} proven free-motion optima below the api class; all must be 0.",
        "",
        "## Competitive ratios against the free-motion optimum",
        "",
        "Per trial the policy's captures / the free-motion optimum's, then the mean over trials (the worst "
        "trial in brackets).",
        "",
    ]
    head = ["T", "Earliest Breach", "best online"] + [f"best warned, w = {w:g}T" for w in WARNINGS if w > 0]
    lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in gap.to_dict("records"):
        cells = [f"{r['period']:g}", _ratio(r["earliest_breach_ratio"], r["earliest_breach_ratio_worst"])]
        cells += [_ratio(r[f"{_tag(w)}_ratio"], r[f"{_tag(w)}_ratio_worst"]) for w in WARNINGS]
        lines.append("| " + " | ".join(cells) + " |")
    lines += [
        "",
        "## The online/offline gap, decomposed",
        "",
        "Paired by trial, in capture fraction: the gap (offline - best online) = what warning time recovers "
        "(best warned at w = 4T - best online) + what remains (offline - best warned at 4T).",
        "",
        "| T | gap | recovered by warning (4T) | remains |",
        "|---|---|---|---|",
    ]
    for r in gap.to_dict("records"):
        lines.append(
            f"| {r['period']:g} | {_pm(r['gap'], r['gap_ci'], True)} | {_pm(r['recovered'], r['recovered_ci'], True)} "
            f"| {_pm(r['remaining'], r['remaining_ci'], True)} |"
        )
    return lines


def _ratio(mean: float, worst: float) -> str:
    return "not run" if math.isnan(mean) else f"{mean:.3f} ({worst:.3f})"


def information_markdown(info: pd.DataFrame, figure: str | None) -> list[str]:
    """Capture fraction against warning time on the long evaluation rows."""
    lines = ["", "## The value of information (long horizons)", ""]
    if info.empty or info["warning"].max() == 0:
        return [
            *lines,
            "Not run: this game has no warning time yet (`defender: {warning_time: w}`); only w = 0 exists.",
        ]
    lines += [
        "Capture fraction with every arrival announced w before it spawns, and its difference against "
        "Earliest Breach without warning, paired by trial (the same arrivals)"
        + (f"; figure `{figure}`." if figure else "."),
        "",
        "| T | policy | " + " | ".join(f"w = {w:g}T" for w in WARNINGS) + " |",
        "|---|---|" + "---|" * len(WARNINGS),
    ]
    for (t, label), g in info.groupby(["period", "label"]):
        g = g.set_index("warning")
        cells = []
        for w in WARNINGS:
            if w not in g.index:
                cells.append("")
                continue
            r: Any = g.loc[w]
            cells.append(f"{_pm(r['mean'], r['ci95'])} ({_pm(r['diff'], r['diff_ci95'], True)})")
        lines.append(f"| {t:g} | {_name(str(label))} | " + " | ".join(cells) + " |")
    return lines
