"""Shared by the examples: the scenario where choices matter, and evaluation against Earliest Breach.

Not part of the tdsim package. The scenario is the paper's game with one intruder per time unit
(T = 1) and ``replan: arrival`` (the defender may switch targets at every arrival).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import yaml

from tdsim.engine import run_trial
from tdsim.envs import TargetDefenseEnv
from tdsim.io.runner import cell_spec, trial_rng
from tdsim.io.scenario import parse_scenario

SCENARIO: dict[str, Any] = {
    "name": "choices-matter",
    "game": {"target_radius": 4, "sensing_radius": 1, "tsr_width": 5, "speed_ratio": 0.75},
    "arrivals": {"process": "periodic", "period": 1},
    "defender": {"strategy": "earliest_breach", "replan": "arrival"},
    "run": {"horizon": 200, "seed": 2023},
}
MAX_CANDIDATES = 10
Policy = Callable[[np.ndarray, np.ndarray], int]
"""(observation, action mask) -> action"""


def make_env(**kwargs: Any) -> TargetDefenseEnv:
    return TargetDefenseEnv(SCENARIO, max_candidates=MAX_CANDIDATES, **kwargs)


def capture_fraction(env: TargetDefenseEnv, policy: Policy, seed: int, trial: int) -> float:
    obs, info = env.reset(seed=seed, options={"trial": trial})
    while True:
        obs, _, terminated, _, info = env.step(policy(obs, info["action_mask"]))
        if terminated:
            return float(info["summary"]["capture_fraction"])


def earliest_breach_fraction(seed: int, trial: int) -> float:
    """Trial ``trial`` of ``seed`` as `tdsim run` plays it with Earliest Breach."""
    plan = parse_scenario(yaml.safe_dump(SCENARIO))
    spec = cell_spec(plan.cells[0], plan.scenario.name, trial, float(SCENARIO["run"]["horizon"]))
    return float(run_trial(spec, trial_rng(seed, trial)).summary["capture_fraction"])


def compare(policies: dict[str, Policy], seed: int, trials: range) -> None:
    """Mean capture fraction of each policy and of Earliest Breach over the same trials."""
    env = make_env()
    eb = [earliest_breach_fraction(seed, t) for t in trials]
    print(f"seed {seed}, trials {trials.start}..{trials.stop - 1}: capture fraction (mean over trials)")
    print(f"  {'earliest_breach (run_trial)':32s} {np.mean(eb):.4f}")
    for name, policy in policies.items():
        got = [capture_fraction(env, policy, seed, t) for t in trials]
        print(f"  {name:32s} {np.mean(got):.4f}  (difference to Earliest Breach {np.mean(got) - np.mean(eb):+.4f})")
