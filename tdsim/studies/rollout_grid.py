"""Rollout against its samples M and lookahead H: capture fraction, paired difference against
Earliest Breach on the same trials, and the time per decision (``tdsim rollout-grid``).

Trial i of every row meets the arrivals of ``trial_rng(2023, i)`` (the study's evaluation seed) on
the paper's game at period T. The time per decision is measured inside ``choose`` (the decider
alone, not the game), so it is a wall-clock figure of this machine.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import pandas as pd

from tdsim.engine import EngineOptions, TrialSpec, run_trial
from tdsim.engine.decisions import DecisionContext
from tdsim.io.trial_specs import trial_rng
from tdsim.model import jit
from tdsim.model.arrivals import PeriodicArrivals
from tdsim.model.params import PAPER_PARAMS
from tdsim.strategies import Rollout, make_strategy

GRID: tuple[tuple[int, float], ...] = ((1, 10.0), (4, 10.0), (4, 20.0), (8, 20.0), (4, 40.0))
"""(samples M, lookahead H) of each rollout row"""
SEED = 2023


@dataclass
class Timed:
    """A decider that times its inner decider's choices."""

    inner: Any
    seconds: float = 0.0
    decisions: int = 0
    name: str = field(default="timed")
    pure = True

    def choose(self, ctx: DecisionContext) -> int | None:
        t0 = time.perf_counter()
        out: int | None = self.inner.choose(ctx)
        self.seconds += time.perf_counter() - t0
        self.decisions += 1
        return out


def play(decider: Any, period: float, horizon: float, trial: int) -> tuple[float, Timed]:
    """Trial ``trial`` of the paper's game at ``period`` with ``decider``: its capture fraction and timer."""
    timed = Timed(decider)
    spec = TrialSpec(PAPER_PARAMS, PeriodicArrivals(period), timed, horizon, EngineOptions())
    res = run_trial(spec, trial_rng(SEED, trial))
    return float(res.summary["capture_fraction"]), timed


def rollout_grid(
    period: float = 2.0, trials: int = 4, horizon: float = 300.0, grid: Sequence[tuple[int, float]] = GRID
) -> pd.DataFrame:
    """One row per policy (Earliest Breach, then each (M, H) of ``grid``): capture fraction, the mean
    paired difference against Earliest Breach with its normal 95% half-width, ms per decision."""
    if trials < 1:
        raise ValueError(f"trials={trials}: must be >= 1")
    jit.warm()  # compile or load the kernels first: the first decision would otherwise carry it
    base = [play(make_strategy("earliest_breach"), period, horizon, i) for i in range(trials)]
    eb = [f for f, _ in base]
    rows: list[dict[str, Any]] = [
        {
            "policy": "Earliest Breach",
            "samples": math.nan,
            "lookahead": math.nan,
            "capture_fraction": sum(eb) / trials,
            "minus_eb": math.nan,
            "ci95": math.nan,
            "ms_per_decision": 1e3 * sum(t.seconds for _, t in base) / max(1, sum(t.decisions for _, t in base)),
        }
    ]
    for samples, lookahead in grid:
        runs = [play(Rollout(PAPER_PARAMS, period, samples, lookahead), period, horizon, i) for i in range(trials)]
        diffs = [f - e for (f, _), e in zip(runs, eb, strict=True)]
        mean = sum(diffs) / trials
        sd = math.sqrt(sum((d - mean) ** 2 for d in diffs) / (trials - 1)) if trials > 1 else math.nan
        rows.append(
            {
                "policy": f"rollout M = {samples}, H = {lookahead:g}",
                "samples": samples,
                "lookahead": lookahead,
                "capture_fraction": sum(f for f, _ in runs) / trials,
                "minus_eb": mean,
                "ci95": 1.96 * sd / math.sqrt(trials),
                "ms_per_decision": 1e3 * sum(t.seconds for _, t in runs) / max(1, sum(t.decisions for _, t in runs)),
            }
        )
    return pd.DataFrame(rows)


def grid_markdown(table: pd.DataFrame, period: float, trials: int, horizon: float) -> str:
    """The table as printed by ``tdsim rollout-grid``."""
    lines = [
        f"T = {period:g}, {trials} trials x horizon {horizon:g}",
        "| policy | capture fraction | minus EB (paired) | ms per decision |",
        "|---|---|---|---|",
    ]
    for r in table.to_dict("records"):
        paired = "" if math.isnan(r["minus_eb"]) else f"{r['minus_eb']:+.4f} ± {r['ci95']:.4f}"
        lines.append(f"| {r['policy']} | {r['capture_fraction']:.4f} | {paired} | {r['ms_per_decision']:.2f} |")
    return "\n".join(lines) + "\n"
