"""Train a linear target-scoring policy with the cross-entropy method (numpy only, no torch).

    PYTHONPATH=. python examples/train_linear_cem.py [--period 1] [--replan arrival] [--iterations 8]
        [--population 10] [--trials 4] [--train-seed 0] [--threshold-start -10] [--threshold-sd 2]
        [--eval-trials 100] [--out FILE]

The policy scores each capturable shown slot with ``w . features`` (radius, distance to the
defender, tau, time to capture, time to breach, in contact; each divided by its observation bound)
and pursues the best one, or idles when the best score is below a threshold ``b``
(`tdsim.studies.learned.linear_policy`; inside `run_trial` the same policy is
`tdsim.strategies.linear_score.LinearScore`). Earliest Breach is ``w = (-1, 0, ...)`` (the closest
to the target first) and Nearest Agent ``w = (0, -1, ...)``, so the family contains both rules.
CEM starts at Earliest Breach (weights; the idle threshold starts at ``--threshold-start``,
never idle by default: with ``replan: capture`` the capturable set rarely holds two intruders, so
idling is the one choice left to learn and a start near the scores explores it); each iteration
scores every candidate on the same new trials of the training seed (common random numbers) and
refits a Gaussian to the best. The game is the
paper's (the study's) at period ``--period`` with ``--replan``. The evaluation plays trials
0..N-1 of seed 2023 (never trained on) and prints the paired differences to Earliest Breach and
Nearest Agent (`tdsim.studies.learned`); ``--eval-trials 0`` skips it.

``--out FILE`` adds the learned weights to a weights file (e.g. the package's
``tdsim/strategies/learned_weights.json``) under the game's key (``paper-replan-<replan>``) and
the period, with how they were trained (command, seeds, iterations, episodes, minutes).
"""

from __future__ import annotations

import argparse
import copy
import json
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from examples.common import MAX_CANDIDATES, SCENARIO
from tdsim.model.params import GameParams
from tdsim.strategies.linear_score import EARLIEST_BREACH_WEIGHTS, NEVER_IDLE, SCORED_FEATURES, feature_scale
from tdsim.studies.learned import linear_policy, paired_comparison, policy_capture_fractions, rule_capture_fractions


def game_key(replan: str) -> str:
    """The weights file's key of the paper's game with this replan rule."""
    return f"paper-replan-{replan}"


def write_entry(path: Path, scenario: dict[str, Any], replan: str, period: float, entry: dict[str, Any]) -> None:
    """Add (or replace) one trained entry in the weights file at ``path``."""
    data: dict[str, Any] = (
        json.loads(path.read_text())
        if path.exists()
        else {
            "about": "linear target-scoring weights trained by examples/train_linear_cem.py "
            "(tdsim.strategies.linear_score.LinearScore)",
            "features": list(SCORED_FEATURES),
            "max_candidates": MAX_CANDIDATES,
            "games": {},
        }
    )
    if data["features"] != list(SCORED_FEATURES) or data["max_candidates"] != MAX_CANDIDATES:
        raise SystemExit(f"{path}: features or max_candidates differ from this script's; refusing to mix them")
    game = data["games"].setdefault(
        game_key(replan), {"game": scenario["game"], "defender": {"replan": replan}, "periods": {}}
    )
    game["periods"][f"{period:g}"] = entry
    game["periods"] = dict(sorted(game["periods"].items(), key=lambda kv: float(kv[0])))
    path.write_text(json.dumps(data, indent=2) + "\n")


def main() -> None:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--period", type=float, default=1.0, help="arrival period T")
    ap.add_argument("--replan", choices=["capture", "arrival"], default="arrival")
    ap.add_argument("--iterations", type=int, default=8)
    ap.add_argument("--population", type=int, default=10)
    ap.add_argument("--elites", type=int, default=3)
    ap.add_argument("--trials", type=int, default=4, help="training trials per candidate and iteration")
    ap.add_argument("--train-seed", type=int, default=0, help="the seed whose trials training plays")
    ap.add_argument(
        "--threshold-start",
        type=float,
        default=NEVER_IDLE,
        help="initial mean of the idle threshold (default: never idle)",
    )
    ap.add_argument("--threshold-sd", type=float, default=2.0, help="initial spread of the idle threshold")
    ap.add_argument("--eval-trials", type=int, default=100)
    ap.add_argument("--eval-seed", type=int, default=2023)
    ap.add_argument("--out", type=Path, default=None, help="weights file to add the result to")
    args = ap.parse_args()
    scenario = copy.deepcopy(SCENARIO)
    scenario["arrivals"]["period"] = args.period
    scenario["defender"]["replan"] = args.replan
    scenario["name"] = f"cem-T{args.period:g}-{args.replan}"
    scale = feature_scale(GameParams(**scenario["game"]))
    rng = np.random.default_rng(0)
    mean = np.array([*EARLIEST_BREACH_WEIGHTS, args.threshold_start])  # Earliest Breach (never idle by default)
    sd = np.full(len(SCORED_FEATURES) + 1, 0.5)
    sd[-1] = args.threshold_sd

    def policy(theta: np.ndarray) -> Any:
        return linear_policy(theta[:-1].tolist(), float(theta[-1]), scale, MAX_CANDIDATES)

    t0 = time.perf_counter()
    for it in range(args.iterations):
        trials = range(it * args.trials, (it + 1) * args.trials)
        pop = [mean] + [mean + sd * rng.standard_normal(mean.size) for _ in range(args.population - 1)]
        fit = [
            float(
                policy_capture_fractions(
                    policy(th), scenario, trials, seed=args.train_seed, max_candidates=MAX_CANDIDATES
                ).mean()
            )
            for th in pop
        ]
        order = np.argsort(fit)[::-1][: args.elites]
        elite = np.array([pop[k] for k in order])
        mean, sd = elite.mean(axis=0), elite.std(axis=0) + 0.05
        print(
            f"iteration {it}: best {fit[order[0]]:.4f}, worst {min(fit):.4f}, mean-candidate {fit[0]:.4f}, "
            f"new mean {np.array2string(mean, precision=3)} ({time.perf_counter() - t0:.0f} s)",
            flush=True,
        )
    minutes = (time.perf_counter() - t0) / 60.0
    weights = [round(float(x), 6) for x in mean[:-1]]
    threshold = round(float(mean[-1]), 6)
    print("learned weights", dict(zip([*SCORED_FEATURES, "idle_threshold"], [*weights, threshold], strict=True)))
    if args.out is not None:
        entry = {
            "weights": weights,
            "threshold": threshold,
            "training": {
                "command": "PYTHONPATH=. python examples/train_linear_cem.py " + " ".join(sys.argv[1:]),
                "train_seed": args.train_seed,
                "cem_seed": 0,
                "threshold_start": args.threshold_start,
                "threshold_sd": args.threshold_sd,
                "iterations": args.iterations,
                "population": args.population,
                "elites": args.elites,
                "trials_per_iteration": args.trials,
                "episodes": args.iterations * args.population * args.trials,
                "horizon": scenario["run"]["horizon"],
                "minutes": round(minutes, 2),
            },
        }
        write_entry(args.out, scenario, args.replan, args.period, entry)
        print(f"wrote {game_key(args.replan)} T={args.period:g} to {args.out}")
    if args.eval_trials <= 0:
        return
    trials_eval = range(args.eval_trials)
    seed = args.eval_seed
    rounded = np.array([*weights, threshold])
    got = policy_capture_fractions(policy(rounded), scenario, trials_eval, seed=seed, max_candidates=MAX_CANDIDATES)
    eb = rule_capture_fractions(scenario, trials_eval, seed=seed, strategy="earliest_breach")
    na = rule_capture_fractions(scenario, trials_eval, seed=seed, strategy="nearest_agent")
    print(f"evaluation: seed {seed}, trials 0..{args.eval_trials - 1} ({time.perf_counter() - t0:.0f} s in all)")
    print("  CEM linear - Earliest Breach:", paired_comparison(got, eb))
    print("  CEM linear - Nearest Agent:  ", paired_comparison(got, na))


if __name__ == "__main__":
    main()
