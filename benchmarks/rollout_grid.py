"""Rollout against its samples M and lookahead H: capture fraction, paired
difference against Earliest Breach on the same trials, and the time per decision.

    python benchmarks/rollout_grid.py [PERIOD] [TRIALS] [HORIZON]

Trial i of every row meets the arrivals of ``trial_rng(2023, i)`` (the study's evaluation seed).
The time per decision is measured inside ``choose`` (the decider alone, not the game).
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass, field
from typing import Any

from tdsim.engine import EngineOptions, TrialSpec, run_trial
from tdsim.engine.decisions import DecisionContext
from tdsim.io.trial_specs import trial_rng
from tdsim.model.arrivals import PeriodicArrivals
from tdsim.model.params import PAPER_PARAMS
from tdsim.strategies import Rollout, make_strategy

GRID = [(1, 10.0), (4, 10.0), (4, 20.0), (8, 20.0), (4, 40.0)]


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
    timed = Timed(decider)
    spec = TrialSpec(PAPER_PARAMS, PeriodicArrivals(period), timed, horizon, EngineOptions())  # type: ignore[arg-type]
    res = run_trial(spec, trial_rng(2023, trial))
    return float(res.summary["capture_fraction"]), timed


def main() -> None:
    period = float(sys.argv[1]) if len(sys.argv) > 1 else 2.0
    trials = int(sys.argv[2]) if len(sys.argv) > 2 else 4
    horizon = float(sys.argv[3]) if len(sys.argv) > 3 else 300.0
    base = [play(make_strategy("earliest_breach"), period, horizon, i) for i in range(trials)]
    eb = [f for f, _ in base]
    ms = 1e3 * sum(t.seconds for _, t in base) / sum(t.decisions for _, t in base)
    print(f"T = {period:g}, {trials} trials x horizon {horizon:g}")
    print("| policy | capture fraction | minus EB (paired) | ms per decision |")
    print("|---|---|---|---|")
    print(f"| Earliest Breach | {sum(eb) / trials:.4f} | | {ms:.2f} |")
    for samples, lookahead in GRID:
        runs = [play(Rollout(PAPER_PARAMS, period, samples, lookahead), period, horizon, i) for i in range(trials)]
        diffs = [f - e for (f, _), e in zip(runs, eb, strict=True)]
        mean = sum(diffs) / trials
        sd = math.sqrt(sum((d - mean) ** 2 for d in diffs) / (trials - 1)) if trials > 1 else math.nan
        ms = 1e3 * sum(t.seconds for _, t in runs) / sum(t.decisions for _, t in runs)
        frac = sum(f for f, _ in runs) / trials
        half = 1.96 * sd / math.sqrt(trials)
        print(f"| rollout M = {samples}, H = {lookahead:g} | {frac:.4f} | {mean:+.4f} ± {half:.4f} | {ms:.2f} |")


if __name__ == "__main__":
    main()
