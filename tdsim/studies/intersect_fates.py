"""How often ``contact: intersect`` changes a fate: pair against intersect, paired, on the cells of
scenarios/team-periodic.yaml (teams of 2 to 4, both assignment rules) at a few periods
(``tdsim teams-intersect``).

Each trial is played twice from the same stream (`trial_specs.trial_rng`): the scenario's cell as
written (contact: pair), and the same cell with contact: intersect. Per cell: the capture
fraction under each rule, the paired difference intersect - pair (mean over trials, 95% t
interval), the share of intruders whose outcome differs (directly or through what follows), how
many contacts the intersection decided (joint: the intruder sensed several defenders), how many of
those were captures, and how many of those the contacting defender alone could not have made
(its pair's disc says breach or escape: the trap captures), and the engine time of each rule.

The joint contacts are counted by wrapping the engine's `joint_full_info` for the duration of
`intersect_fates` (in this process only; the games themselves are unchanged).
"""

from __future__ import annotations

import math
import statistics
import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import replace
from pathlib import Path
from typing import Any

import pandas as pd
from scipy import stats

import tdsim.engine.game as game_module
from tdsim.engine import run_trial
from tdsim.engine.bodies import CHASE
from tdsim.io.scenario import load_scenario
from tdsim.io.trial_specs import cell_spec, trial_rng
from tdsim.model import geometry as geo
from tdsim.model import jit

SCENARIO = Path(__file__).resolve().parents[2] / "scenarios" / "team-periodic.yaml"
PERIODS = (1.0, 2.0, 4.0, 8.0)


@contextmanager
def _counting_joint_contacts(counts: dict[str, int]) -> Iterator[None]:
    """While inside: every joint contact the engine decides is counted into ``counts`` (contacts,
    captures, and traps: captures the contacting defender's pair alone would not have made)."""
    joint = game_module.joint_full_info

    def counted(game: Any, it: Any, d: Any, team: Any, now: float) -> None:
        alone = geo.classify_contact(it.pair_p[d.id], it.pos(now), d.pos(now)).outcome
        joint(game, it, d, team, now)
        counts["contacts"] += 1
        if it.state == CHASE:
            counts["captures"] += 1
            counts["traps"] += alone != "capture"

    game_module.joint_full_info = counted
    try:
        yield
    finally:
        game_module.joint_full_info = joint


def interval(xs: list[float]) -> tuple[float, float]:
    """Mean and the half-width of its 95% t interval (NaN for fewer than two)."""
    m = statistics.fmean(xs)
    if len(xs) < 2:
        return m, math.nan
    return m, float(stats.t.ppf(0.975, len(xs) - 1)) * statistics.stdev(xs) / math.sqrt(len(xs))


def intersect_fates(
    trials: int = 4, horizon: float = 300.0, periods: Sequence[float] = PERIODS, scenario: Path = SCENARIO
) -> pd.DataFrame:
    """One row per team cell (size >= 2) of ``scenario`` at the ``periods``: see the module's text."""
    if trials < 1:
        raise ValueError(f"trials={trials}: must be >= 1")
    plan = load_scenario(scenario)
    seed = plan.scenario.run.seed
    jit.warm()  # compile or load the kernels first: the first game's time would otherwise carry it
    rows = []
    for cell in plan.cells:
        team = cell.team
        if team.size < 2 or cell.period not in periods:
            continue
        frac: dict[str, list[float]] = {"pair": [], "intersect": []}
        secs = {"pair": 0.0, "intersect": 0.0}
        changed = n = 0
        counts = {"contacts": 0, "captures": 0, "traps": 0}
        with _counting_joint_contacts(counts):
            for k in range(trials):
                outcomes = {}
                for contact in ("pair", "intersect"):
                    spec = cell_spec(cell, plan.scenario.name, k, horizon)
                    spec = replace(spec, team=replace(team, contact=contact))
                    t0 = time.perf_counter()
                    res = run_trial(spec, trial_rng(seed, k))
                    secs[contact] += time.perf_counter() - t0
                    frac[contact].append(res.summary["capture_fraction"])
                    outcomes[contact] = res.tables["intruders"]["outcome"]
                changed += sum(a != b for a, b in zip(outcomes["pair"], outcomes["intersect"], strict=True))
                n += len(outcomes["pair"])
        diffs = [b - a for a, b in zip(frac["pair"], frac["intersect"], strict=True)]
        m, h = interval(diffs)
        rows.append(
            {
                "period": cell.period,
                "team_size": team.size,
                "assignment": team.assignment_name,
                "pair": statistics.fmean(frac["pair"]),
                "intersect": statistics.fmean(frac["intersect"]),
                "difference": m,
                "ci95": h,
                "changed": changed,
                "intruders": n,
                "joint_contacts": counts["contacts"],
                "joint_captures": counts["captures"],
                "traps": counts["traps"],
                "seconds_pair": secs["pair"],
                "seconds_intersect": secs["intersect"],
            }
        )
    return pd.DataFrame(rows)


def fates_text(table: pd.DataFrame, scenario: Path, trials: int, horizon: float, seed: int) -> str:
    """The table as printed by ``tdsim teams-intersect``."""
    lines = [
        f"{scenario.name}: {trials} trials x horizon {horizon:g}, seed {seed}; intersect - pair, paired by trial",
        "    T size assignment   pair  intersect   diff (95%)        fates changed         joint  capt  traps"
        "  s pair  s intersect",
    ]
    for r in table.to_dict("records"):
        share = r["changed"] / r["intruders"] if r["intruders"] else math.nan
        lines.append(
            f"{r['period']:5g} {r['team_size']:4d} {r['assignment']:11s} {r['pair']:6.3f} "
            f"{r['intersect']:10.3f} {r['difference']:+7.3f} +- {r['ci95']:5.3f} "
            f"{r['changed']:6d}/{r['intruders']:<6d} ({share:5.1%})"
            f" {r['joint_contacts']:5d} {r['joint_captures']:5d} {r['traps']:5d}"
            f" {r['seconds_pair']:6.1f} {r['seconds_intersect']:6.1f}"
        )
    return "\n".join(lines) + "\n"
