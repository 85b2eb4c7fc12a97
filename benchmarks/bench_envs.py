"""Overhead of the learning environment (tdsim.envs) over the engine alone, measured in one run.

For each setting, the same trial is played (a) by `run_trial` with Earliest Breach and (b) through
`TargetDefenseEnv` with the first-capturable policy (the same game, tests/envs/test_envs.py), alternating
the two and keeping the best of ``--repeats`` runs of each. Prints decision steps per second and
the ratio env / engine (target: at most 1.5).

    python benchmarks/bench_envs.py [--repeats 5] [--horizon 1000] [--clock cpu]

``--clock cpu`` times CPU time (``time.process_time``) instead of the wall clock: on a machine shared
with other jobs the wall clock also counts the time they hold the core.
"""

from __future__ import annotations

import argparse
import time
from typing import Any

import numpy as np
import yaml

from tdsim.engine import run_trial
from tdsim.envs import TargetDefenseEnv
from tdsim.io.scenario import parse_scenario
from tdsim.io.trial_specs import cell_spec, trial_rng

SETTINGS: dict[str, dict[str, Any]] = {
    "periodic T=2": {"arrivals": {"process": "periodic", "period": 2}},
    "periodic T=1, replan arrival": {"arrivals": {"process": "periodic", "period": 1}, "replan": "arrival"},
    # bursts put up to 15 intruders in the TSR at once: K must cover them for the same game
    "poisson rate 1, K=16": {"arrivals": {"process": "poisson", "rate": 1.0}, "max_candidates": 16},
}
SEED, TRIAL = 2023, 0
CLOCKS = {"wall": time.perf_counter, "cpu": time.process_time}
clock = CLOCKS["wall"]


def scenario(setting: dict[str, Any], horizon: float) -> dict[str, Any]:
    defender = {"strategy": "earliest_breach"}
    if "replan" in setting:
        defender["replan"] = setting["replan"]
    return {"name": "bench-envs", "arrivals": setting["arrivals"], "defender": defender, "run": {"horizon": horizon}}


def episode(env: TargetDefenseEnv) -> tuple[float, int, float, int]:
    """(wall seconds, decision steps, capture fraction, decisions with hidden candidates) of one episode."""
    t0 = clock()
    _, info = env.reset(seed=SEED, options={"trial": TRIAL})
    steps, truncated = 0, info["events"]["decisions_truncated"]
    while True:
        _, _, terminated, _, info = env.step(int(np.flatnonzero(info["action_mask"])[0]))
        steps += 1
        truncated += info["events"]["decisions_truncated"]
        if terminated:
            return clock() - t0, steps, float(info["summary"]["capture_fraction"]), truncated


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--horizon", type=float, default=1000.0)
    ap.add_argument("--clock", choices=sorted(CLOCKS), default="wall")
    args = ap.parse_args()
    global clock
    clock = CLOCKS[args.clock]
    print(
        f"tdsim.envs overhead: seed {SEED}, trial {TRIAL}, horizon {args.horizon:g}, "
        f"best of {args.repeats}, {args.clock} clock"
    )
    print(f"{'setting':32s} {'steps':>6s} {'steps/s':>9s} {'env s':>8s} {'engine s':>9s} {'ratio':>6s}  captures")
    for name, setting in SETTINGS.items():
        sc = scenario(setting, args.horizon)
        plan = parse_scenario(yaml.safe_dump(sc))
        spec = cell_spec(plan.cells[0], plan.scenario.name, TRIAL, args.horizon)
        env = TargetDefenseEnv(sc, max_candidates=setting.get("max_candidates", 8))
        best_env, best_engine = float("inf"), float("inf")
        steps, frac_env, frac_engine = 0, float("nan"), float("nan")
        for _ in range(args.repeats):
            t0 = clock()
            res = run_trial(spec, trial_rng(SEED, TRIAL))
            best_engine = min(best_engine, clock() - t0)
            frac_engine = float(res.summary["capture_fraction"])
            wall, steps, frac_env, truncated = episode(env)
            best_env = min(best_env, wall)
        same = "same" if frac_env == frac_engine else f"DIFFER ({frac_env} vs {frac_engine}; {truncated} truncated)"
        print(
            f"{name:32s} {steps:6d} {steps / best_env:9.0f} {best_env:8.3f} {best_engine:9.3f} "
            f"{best_env / best_engine:6.2f}  {same} ({frac_env:.3f})"
        )


if __name__ == "__main__":
    main()
