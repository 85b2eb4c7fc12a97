"""How often ``contact: intersect`` changes a fate: pair against intersect, paired, on the cells of
scenarios/team-periodic.yaml (teams of 2 to 4, both assignment rules) at a few periods.

    PYTHONPATH=. python benchmarks/intersect_fates.py [TRIALS] [HORIZON] [PERIODS, e.g. 1,2,4,8]

Each trial is played twice from the same stream (`runner.trial_rng`): the scenario's cell as
written (contact: pair), and the same cell with contact: intersect. Printed per cell: the capture
fraction under each rule, the paired difference intersect - pair (mean over trials, 95% t
interval), the share of intruders whose outcome differs (directly or through what follows), how
many contacts the intersection decided (joint: the intruder sensed several defenders), how many of
those were captures, and how many of those the contacting defender alone could not have made
(its pair's disc says breach or escape: the trap captures), and the engine time of each rule.
"""

from __future__ import annotations

import math
import statistics
import sys
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

from scipy import stats

import tdsim.engine.game as game_module
from tdsim.engine import run_trial
from tdsim.engine.bodies import CHASE
from tdsim.io.runner import cell_spec, trial_rng
from tdsim.io.scenario import load_scenario
from tdsim.model import geometry as geo

SCENARIO = Path(__file__).resolve().parent.parent / "scenarios" / "team-periodic.yaml"


JOINT = {"contacts": 0, "captures": 0, "traps": 0}
_joint = game_module.joint_full_info


def _counted(game: Any, it: Any, d: Any, team: Any, now: float) -> None:
    """joint_full_info, counting what it decides (instrumentation of this benchmark only)."""
    alone = geo.classify_contact(it.pair_p[d.id], it.pos(now), d.pos(now)).outcome
    _joint(game, it, d, team, now)
    JOINT["contacts"] += 1
    if it.state == CHASE:
        JOINT["captures"] += 1
        JOINT["traps"] += alone != "capture"


def interval(xs: list[float]) -> tuple[float, float]:
    """Mean and the half-width of its 95% t interval (NaN for fewer than two)."""
    m = statistics.fmean(xs)
    if len(xs) < 2:
        return m, math.nan
    return m, float(stats.t.ppf(0.975, len(xs) - 1)) * statistics.stdev(xs) / math.sqrt(len(xs))


def main(trials: int = 4, horizon: float = 300.0, periods: tuple[float, ...] = (1.0, 2.0, 4.0, 8.0)) -> None:
    game_module.joint_full_info = _counted  # type: ignore[assignment]
    plan = load_scenario(SCENARIO)
    seed = plan.scenario.run.seed
    print(f"{SCENARIO.name}: {trials} trials x horizon {horizon:g}, seed {seed}; intersect - pair, paired by trial")
    print(
        "    T size assignment   pair  intersect   diff (95%)        fates changed         joint  capt  traps"
        "  s pair  s intersect"
    )
    for cell in plan.cells:
        team = cell.team
        if team.size < 2 or cell.period not in periods:
            continue
        frac = {"pair": [], "intersect": []}  # type: dict[str, list[float]]
        secs = {"pair": 0.0, "intersect": 0.0}
        changed = n = 0
        JOINT.update(contacts=0, captures=0, traps=0)
        for k in range(trials):
            outcomes = {}
            for contact in ("pair", "intersect"):
                spec = cell_spec(cell, plan.scenario.name, k, horizon)
                spec = replace(spec, team=replace(team, contact=contact))  # type: ignore[arg-type]
                t0 = time.perf_counter()
                res = run_trial(spec, trial_rng(seed, k))
                secs[contact] += time.perf_counter() - t0
                frac[contact].append(res.summary["capture_fraction"])
                outcomes[contact] = res.tables["intruders"]["outcome"]
            changed += sum(a != b for a, b in zip(outcomes["pair"], outcomes["intersect"], strict=True))
            n += len(outcomes["pair"])
        diffs = [b - a for a, b in zip(frac["pair"], frac["intersect"], strict=True)]
        m, h = interval(diffs)
        print(
            f"{cell.period:5g} {team.size:4d} {team.assignment_name:11s} {statistics.fmean(frac['pair']):6.3f} "
            f"{statistics.fmean(frac['intersect']):10.3f} {m:+7.3f} +- {h:5.3f} "
            f"{changed:6d}/{n:<6d} ({changed / n:5.1%})"
            f" {JOINT['contacts']:5d} {JOINT['captures']:5d} {JOINT['traps']:5d}"
            f" {secs['pair']:6.1f} {secs['intersect']:6.1f}"
        )


if __name__ == "__main__":
    args = sys.argv[1:]
    main(
        int(args[0]) if args else 4,
        float(args[1]) if len(args) > 1 else 300.0,
        tuple(float(x) for x in args[2].split(",")) if len(args) > 2 else (1.0, 2.0, 4.0, 8.0),
    )
