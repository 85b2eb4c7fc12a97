"""Outside target-choosing policies (a learned one, say) against a rule, paired by trial.

A `Policy` maps the single-defender environment's observation and action mask
(`tdsim.envs.TargetDefenseEnv`) to an action; `linear_policy` is the linear target-scoring one
(the environment's side of `tdsim.strategies.linear_score.LinearScore`). `policy_capture_fractions` plays trials of a
scenario with it through the environment; `rule_capture_fractions` plays the same trials as
`tdsim run` does (``cell_spec`` + ``trial_rng``: the same arrivals for the same (seed, trial)),
with the scenario's strategy or a named one; `paired_comparison` gives the mean per-trial
difference with its normal 95% interval (``Z95 sd / sqrt(n)``, as `paired_differences`).
Needs the environments' extra (Gymnasium): ``pip install 'tdsim[rl]'``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from tdsim.analysis.summaries import Z95
from tdsim.engine import run_trial
from tdsim.envs.episode import ScenarioSource, load_cell
from tdsim.io.trial_specs import cell_spec, trial_rng
from tdsim.strategies import make_strategy
from tdsim.strategies.linear_score import best_slot, normalised
from tdsim.strategies.slot_features import SLOT_FEATURES

Policy = Callable[[NDArray[np.float64], NDArray[np.int8]], Any]
"""(observation, action mask) -> action of `tdsim.envs.TargetDefenseEnv` (slot k, or K for idle)."""


def linear_policy(weights: Sequence[float], threshold: float, scale: Sequence[float], max_candidates: int) -> Policy:
    """The environment's side of `tdsim.strategies.linear_score.LinearScore`: from the observation,
    score each capturable slot by ``weights . features / scale`` and pursue the best (ties: the
    lower slot), or idle (K) below ``threshold`` or when no slot is capturable."""
    w, n_features = tuple(float(x) for x in weights), len(SLOT_FEATURES)
    sc = tuple(float(x) for x in scale)

    def policy(obs: NDArray[np.float64], mask: NDArray[np.int8]) -> int:
        rows = [
            normalised(obs[k * n_features : (k + 1) * n_features].tolist(), sc) if mask[k] else None
            for k in range(max_candidates)
        ]
        k = best_slot(rows, w, threshold)
        return max_candidates if k is None else k

    return policy


def policy_capture_fractions(
    policy: Policy,
    scenario: ScenarioSource,
    trials: Iterable[int],
    *,
    seed: int | None = None,
    max_candidates: int = 8,
    cell: int | None = None,
    overrides: Mapping[str, Any] | None = None,
) -> NDArray[np.float64]:
    """Per trial: the capture fraction of ``policy`` on trial i of ``seed`` (default: the scenario's)."""
    from tdsim.envs import TargetDefenseEnv  # this module needs Gymnasium (tdsim.envs.episode imports it)

    env = TargetDefenseEnv(scenario, max_candidates=max_candidates, cell=cell, overrides=overrides)
    s = env.episode.seed if seed is None else seed
    out = []
    for trial in trials:
        obs, info = env.reset(seed=s, options={"trial": trial})
        while True:
            obs, _, terminated, _, info = env.step(policy(obs, info["action_mask"]))
            if terminated:
                out.append(float(info["summary"]["capture_fraction"]))
                break
    return np.asarray(out, dtype=np.float64)


def rule_capture_fractions(
    scenario: ScenarioSource,
    trials: Iterable[int],
    *,
    seed: int | None = None,
    strategy: str | None = None,
    weight: float | None = None,
    cell: int | None = None,
    overrides: Mapping[str, Any] | None = None,
) -> NDArray[np.float64]:
    """Per trial: the capture fraction `tdsim run` records for trial i of ``seed`` (``strategy``:
    a registered strategy name in place of the scenario's ``defender.strategy``)."""
    plan, chosen = load_cell(scenario, cell, overrides)
    s = plan.scenario.run.seed if seed is None else seed
    decider = None if strategy is None else make_strategy(strategy, weight)
    horizon = plan.scenario.run.horizon
    out = [
        float(
            run_trial(cell_spec(chosen, plan.scenario.name, t, horizon, decider), trial_rng(s, t)).summary[
                "capture_fraction"
            ]
        )
        for t in trials
    ]
    return np.asarray(out, dtype=np.float64)


@dataclass(frozen=True)
class PairedComparison:
    """Policy minus reference, paired by trial: means, mean difference, its sd and 95% interval."""

    n: int
    policy_mean: float
    reference_mean: float
    mean: float
    sd: float
    ci95: float
    wins: int
    """trials where the policy captured a larger fraction"""
    losses: int

    @property
    def lo(self) -> float:
        return self.mean - self.ci95

    @property
    def hi(self) -> float:
        return self.mean + self.ci95

    def __str__(self) -> str:
        return (
            f"n={self.n}: policy {self.policy_mean:.4f}, reference {self.reference_mean:.4f}, "
            f"difference {self.mean:+.4f} [{self.lo:+.4f}, {self.hi:+.4f}] (95%), "
            f"{self.wins} trials better, {self.losses} worse"
        )


def paired_comparison(policy: NDArray[np.float64], reference: NDArray[np.float64]) -> PairedComparison:
    """The paired difference of two per-trial arrays of the same trials (same order)."""
    a = np.asarray(policy, dtype=np.float64)
    b = np.asarray(reference, dtype=np.float64)
    if a.shape != b.shape or a.ndim != 1 or a.size == 0:
        raise ValueError(f"paired_comparison: shapes {a.shape} and {b.shape}: need two equal 1-d arrays, not empty")
    d = a - b
    n = int(d.size)
    sd = float(np.std(d, ddof=1)) if n >= 2 else math.nan
    return PairedComparison(
        n=n,
        policy_mean=float(a.mean()),
        reference_mean=float(b.mean()),
        mean=float(d.mean()),
        sd=sd,
        ci95=Z95 * sd / math.sqrt(n),
        wins=int(np.sum(d > 0)),
        losses=int(np.sum(d < 0)),
    )
