"""Shared by the examples: the scenario where choices matter, and evaluation against Earliest Breach.

Not part of the tdsim package. The scenario is the paper's game with one intruder per time unit
(T = 1) and ``replan: arrival`` (the defender may switch targets at every arrival). The evaluation
is `tdsim.studies.learned` (per-trial capture fractions, paired by trial).
"""

from __future__ import annotations

from typing import Any

from tdsim.envs import TargetDefenseEnv
from tdsim.studies.learned import Policy, paired_comparison, policy_capture_fractions, rule_capture_fractions

SCENARIO: dict[str, Any] = {
    "name": "choices-matter",
    "game": {"target_radius": 4, "sensing_radius": 1, "tsr_width": 5, "speed_ratio": 0.75},
    "arrivals": {"process": "periodic", "period": 1},
    "defender": {"strategy": "earliest_breach", "replan": "arrival"},
    "run": {"horizon": 200, "seed": 2023},
}
MAX_CANDIDATES = 10


def make_env(**kwargs: Any) -> TargetDefenseEnv:
    return TargetDefenseEnv(SCENARIO, max_candidates=MAX_CANDIDATES, **kwargs)


def compare(policies: dict[str, Policy], seed: int, trials: range) -> None:
    """Each policy's mean capture fraction and its paired difference to Earliest Breach (same trials)."""
    eb = rule_capture_fractions(SCENARIO, trials, seed=seed, strategy="earliest_breach")
    print(f"seed {seed}, trials {trials.start}..{trials.stop - 1}: capture fraction (mean over trials)")
    print(f"  {'earliest_breach (run_trial)':32s} {eb.mean():.4f}")
    for name, policy in policies.items():
        got = policy_capture_fractions(policy, SCENARIO, trials, seed=seed, max_candidates=MAX_CANDIDATES)
        print(f"  {name:32s} {got.mean():.4f}  minus Earliest Breach: {paired_comparison(got, eb)}")
