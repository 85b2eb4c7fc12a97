"""What the worst case costs: the team study's stage under worst-case (adversarial) arrivals.

`runs` gives the stage's runs of ``scenarios/team-periodic.yaml`` with ``arrivals.angles: adversarial``
(`CANDIDATES` angles) and the optimal assignment, into ``OUT/team-adversarial/``, and the same with
``intruders.capture_point: lure`` into ``OUT/team-adversarial-lure/`` (a column the folder does not hold
yet is marked "not run"). Same seed, trials and
horizon as the uniform run ``OUT/team-periodic/``, but one trial: periodic arrivals at worst-case angles
draw nothing, so every trial would be the same game; the report pairs it with each uniform trial.

`worst_case_parts` reads the tables only (and the closed forms of `tdsim.model.ring`) and gives the
report's section: capture fraction against T for each team size under uniform, adversarial and
adversarial + lure arrivals, the paired adversarial - uniform differences, the smallest team that
captures everybody under each against the ring argument's sufficient sizes, and the one-defender
necessary condition checked on the runs.

The necessary condition (one defender, adversarial arrivals). Let W(r) be the latest earliest capture of a
spawn from a defender at radius r (`worst_capture_delay`: 8.49 from the centre, rising to
``T_1 + rho_A/(1-nu)`` = 10.095 at the guaranteed radius r_g on the paper's parameters). Outside r_g some
spawn cannot be captured at all, so at every spawn k the defender must be at some r_k <= r_g; the adversary
then makes the capture last at least W(r_k); it ends on the capture circle r_c, from which reaching radius
r_{k+1} takes at least r_c - r_{k+1}. So T >= W(r_k) + r_c - r_{k+1}, and summed over n spawns
T >= min_r (W(r) + r_c - r) - r_g/n. `one_defender_necessary_period` computes that minimum on a grid of
radii: 14.857 at r = r_g, the sufficient cycle `tdsim.model.ring.single_defender_cycle` itself. For one
defender the ring argument is sharp: below T = 14.857 an adversary wins every other spawn at least.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pandas as pd

from tdsim.analysis.summaries import Z95, load

if TYPE_CHECKING:
    from tdsim.io.scenario import Plan

ADVERSARIAL = "team-adversarial"
LURE = "team-adversarial-lure"
CANDIDATES = 359
"""Candidate angles of the stage's adversarial arrivals: odd, so that the spawn exactly opposite a single
defender holding at the guaranteed radius (a zero-slack engagement, which the solver counts as a tie,
`tdsim.model.tolerances.tie_time`) is not a candidate after each frontal capture."""
ASSIGNMENT = "optimal"
"""The stage plays the optimal assignment only (the nearest defender, as the ring argument's arc reading)."""
ANGLE_LABELS = {"uniform": "uniform", "adversarial": "adversarial", "lure": "adversarial + lure"}


def overrides(size: dict[str, Any], lure: bool = False) -> dict[str, Any]:
    """The dotted overrides of the stage's run over ``team-periodic.yaml`` (``size``: run size overrides)."""
    over: dict[str, Any] = {
        **size,
        "arrivals.angles": {"distribution": "adversarial", "candidates": CANDIDATES},
        "team.assignment": [ASSIGNMENT],
        "run.trials": 1,  # periodic arrivals at worst-case angles draw nothing: every trial is this one game
    }
    if lure:
        over["intruders.capture_point"] = "lure"
    return over


def runs(
    out: Path, scenario: Path, size: dict[str, Any], lure_size: dict[str, Any] | None = None
) -> list[tuple[str, Path, Plan]]:
    """(label, folder, plan) of the stage's runs: adversarial, then adversarial + lure (``lure_size``: further
    overrides of the lure run only, which must not change what is paired: trials, horizon, cells)."""
    from tdsim.io.scenario import load_scenario

    return [
        (ADVERSARIAL, out / ADVERSARIAL, load_scenario(scenario, overrides(size))),
        (LURE, out / LURE, load_scenario(scenario, {**overrides(size, lure=True), **(lure_size or {})})),
    ]


def worst_capture_delay(params: Any, radius: float, candidates: int = CANDIDATES) -> float:
    """The latest earliest-capture delay over the candidate spawn angles of a defender at (radius, 0)."""
    from tdsim.model import engagement as eng
    from tdsim.model.arrivals import candidate_angles

    rs = params.spawn_radius
    return max(
        eng.earliest_capture_delay(params, (radius, 0.0), (rs * math.cos(t), rs * math.sin(t)))
        for t in candidate_angles(candidates)
    )


def one_defender_necessary_period(params: Any, radii: int = 41, candidates: int = CANDIDATES) -> tuple[float, float]:
    """(min over radii r in [0, r_g] of W(r) + r_c - r, the radius of the minimum): the necessary period above.

    W on the candidate grid is at most the exact one, so this is at most the exact minimum (still necessary)."""
    r_g, r_c = params.guaranteed_radius, params.capture_radius
    best = (math.inf, math.nan)
    for i in range(radii):
        r = r_g * i / (radii - 1) * (1.0 - 1e-12)  # a hair inside r_g: the zero-slack spawn stays capturable
        best = min(best, (worst_capture_delay(params, r, candidates) + r_c - r, r))
    return best


def _condition(out: Path, uniform: pd.DataFrame) -> pd.DataFrame:
    """The trials of every condition the folder holds, one ``condition`` column (uniform, adversarial, lure)."""
    parts = [uniform[uniform["assignment"] == ASSIGNMENT].assign(condition="uniform")]
    for name, folder in (("adversarial", ADVERSARIAL), ("lure", LURE)):
        if (out / folder / "trials").is_dir():
            parts.append(load(out / folder, "trials").assign(condition=name))
    return pd.concat(parts, ignore_index=True)


def _stats(df: pd.DataFrame) -> pd.DataFrame:
    g = df.groupby(["condition", "team_size", "period"], sort=True)
    res = g.agg(
        n=("capture_fraction", "count"),
        mean=("capture_fraction", "mean"),
        sd=("capture_fraction", "std"),
        lost=("n_breached", "sum"),
        escaped=("n_escaped", "sum"),
    ).reset_index()
    res["ci95"] = Z95 * res["sd"] / res["n"].pow(0.5)
    res["full"] = (res["lost"] == 0) & (res["escaped"] == 0)
    return res


def _paired(df: pd.DataFrame, condition: str) -> pd.DataFrame:
    """``condition`` minus uniform capture fraction, paired by (team size, period, trial); a condition run with
    one trial (a game without a random draw) is paired with every uniform trial."""
    on = ["team_size", "period", "trial"]
    if int(df[df["condition"] == condition]["trial"].max()) == 0:
        on = ["team_size", "period"]
    a = df[df["condition"] == condition][[*on, "capture_fraction"]]
    b = df[df["condition"] == "uniform"][[*on, "capture_fraction"]]
    m = a.merge(b, on=on, suffixes=("_a", "_u"), validate="one_to_one" if "trial" in on else "one_to_many")
    m["diff"] = m["capture_fraction_a"] - m["capture_fraction_u"]
    g = m.groupby(["team_size", "period"], sort=True)["diff"]
    res = g.agg(["count", "mean", "std"]).reset_index()
    res["ci95"] = Z95 * res["std"] / res["count"].pow(0.5)
    return res


def _pm(mean: float, ci: float) -> str:
    m = f"{mean + 0.0:.3f}" if math.isfinite(mean) else "-"
    return f"{m} ± {ci:.3f}" if math.isfinite(ci) else m


def worst_case_parts(out: Path, uniform: pd.DataFrame, params: Any) -> list[str]:
    """The report's section (markdown parts); empty when the stage was not run."""
    from tdsim.model import ring

    if not (out / ADVERSARIAL / "trials").is_dir():
        return []
    df = _condition(out, uniform)
    st = _stats(df)
    conditions = [c for c in ("uniform", "adversarial", "lure") if c in set(st["condition"])]
    sizes = sorted({int(s) for s in st["team_size"]})
    by = {(r["condition"], int(r["team_size"]), float(r["period"])): r for r in st.to_dict("records")}
    shown = ["uniform", "adversarial", "lure"]
    head = ["T", *(f"N={n} {ANGLE_LABELS[c]}" for n in sizes for c in shown)]
    rows = []
    periods = sorted({float(p) for p in st["period"]})
    for t in periods:
        cells = []
        for n in sizes:
            for c in shown:
                r = by.get((c, n, t))
                cells.append(("not run" if c not in conditions else "-") if r is None else _pm(r["mean"], r["ci95"]))
        rows.append([f"{t:g}", *cells])
    parts = [
        "## What the worst case costs",
        f"Capture fraction per trial, mean ± 95% interval, {ASSIGNMENT} assignment; adversarial: each spawn "
        f"at the one of {CANDIDATES} angles whose earliest capture by any defender is latest (worst-case "
        "arrivals); adversarial + lure: intruders also choose their capture point to delay the next capture"
        + ("" if "lure" in conditions else " (not run in this folder)")
        + ". Periodic arrivals at worst-case angles draw nothing: the adversarial columns are one game (every "
        "trial would repeat it), paired with each uniform trial.",
        _table(head, rows),
    ]
    for c in conditions[1:]:
        diff = _paired(df, c)
        dby = {(int(r["team_size"]), float(r["period"])): r for r in diff.to_dict("records")}
        drows = [
            [
                f"{t:g}",
                *(_pm(float(dby[(n, t)]["mean"]), float(dby[(n, t)]["ci95"])) if (n, t) in dby else "-" for n in sizes),
            ]
            for t in periods
        ]
        parts += [
            f"{ANGLE_LABELS[c]} minus uniform, paired by trial:",
            _table(["T", *(f"N={n}" for n in sizes)], drows),
        ]
    a_bound = ring.availability_bound(params)
    srows = []
    for t in periods:
        cells = []
        for c in conditions:
            full = [n for n in sizes if (c, n, t) in by and bool(by[(c, n, t)]["full"])]
            cells.append(str(full[0]) if full else "none")
        srows.append([f"{t:g}", *cells, str(ring.smallest_sufficient_team(params, t, a_bound))])
    parts += [
        "Smallest team with no breach and no escape in any trial, against the ring argument's sufficient size:",
        _table(["T", *(ANGLE_LABELS[c] for c in conditions), "sufficient (ring argument)"], srows),
    ]
    cycle = ring.single_defender_cycle(params)
    one = st[(st["condition"] == "adversarial") & (st["team_size"] == 1)]
    below = one[one["period"] < cycle]
    above = one[one["period"] >= cycle]
    worst_below = float(below["mean"].max()) if len(below) else math.nan
    necessary, _ = one_defender_necessary_period(params, 21)
    parts.append(
        f"Necessary condition (one defender, adversarial arrivals): T >= {necessary:.3f}, min over r <= r_g of "
        "the worst capture from radius r plus the flight from the capture circle back to r (the sufficient "
        f"cycle is {cycle:.3f}: the argument is sharp; tdsim.studies.team_worst_case). In these runs: "
        "the largest mean capture fraction below it is "
        f"{worst_below:.3f} (at most about 1/2 expected); at or above it "
        f"{int(above['lost'].sum()) if len(above) else 0} intruders lost in {len(above)} cell(s). No necessary "
        "condition is derived for teams: with two or more defenders none need be inside r_g at a spawn (the "
        "directions defenders outside it can capture may together cover the circle), so the one-defender "
        "argument does not carry over."
    )
    return parts


def _table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    return "\n".join(lines + ["| " + " | ".join(r) + " |" for r in rows])
