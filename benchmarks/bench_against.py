"""The engine's cost per intruder against another commit's code, measured in the same run.

    python benchmarks/bench_against.py [REV] [--clock cpu]   (default REV: the commit before the
                                                             core was reshaped, BASELINE below)

Checks out REV into a temporary git worktree, then times the same trials (periodic T = 1, 2, 8,
14; weight 0.25; seeds fixed) with this checkout's code and REV's code in alternation, each in a
fresh subprocess so neither imports the other (best of three runs in each), several rounds per
period. Prints the median cost per intruder of each and their ratio, and whether the trials'
capture counts agree. ``--clock cpu`` times each run's CPU time (``time.process_time``) instead of
the wall clock, which on a machine shared with other jobs also counts the time they hold the core.
Wall-clock ratios on a shared machine swing by 10-30% (CPU-time ratios by about 10% under heavy
load); callgrind instruction counts (README, Performance) are the steadier comparison.
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
BASELINE = "e7cad99"
PERIODS = (1.0, 2.0, 8.0, 14.0)
INTRUDERS = 600
ROUNDS = 3

PROBE = r"""
import json, sys, time
import numpy as np
from tdsim.engine import TrialSpec, run_trial
try:
    from tdsim.model.arrivals import PeriodicArrivals
    from tdsim.model.params import PAPER_PARAMS
except ImportError:  # code from before the model/ layout
    from tdsim.arrivals import PeriodicArrivals
    from tdsim.params import PAPER_PARAMS
from tdsim.strategies import make_strategy
period, n = float(sys.argv[1]), int(sys.argv[2])
clock = time.process_time if sys.argv[3] == "cpu" else time.perf_counter
spec = TrialSpec(PAPER_PARAMS, PeriodicArrivals(period), make_strategy("weighted_distance", 0.25), n * period)
run_trial(spec, np.random.default_rng(99))  # warm-up: imports, caches
dt = float("inf")
for _ in range(3):  # best of three: the noise of a shared machine only adds time
    t0 = clock()
    res = run_trial(spec, np.random.default_rng(2026))
    dt = min(dt, clock() - t0)
print(json.dumps({"us": 1e6 * dt / res.summary["n_arrived"], "captured": res.summary["n_captured"]}))
"""


def probe(code: Path, period: float, clock: str) -> dict[str, float]:
    env = {**os.environ, "PYTHONPATH": str(code)}
    out = subprocess.run(
        [sys.executable, "-c", PROBE, str(period), str(INTRUDERS), clock],
        capture_output=True,
        text=True,
        check=True,
        env=env,
        cwd=code,
    )
    return json.loads(out.stdout.strip().splitlines()[-1])  # type: ignore[no-any-return]


def main(rev: str, clock: str) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        base = Path(tmp) / "base"
        subprocess.run(["git", "-C", str(REPO), "worktree", "add", "--detach", "-q", str(base), rev], check=True)
        try:
            print(
                f"engine cost per intruder: this checkout against {rev} "
                f"({INTRUDERS} intruders, weight 0.25, {clock} clock, median of {ROUNDS} alternating rounds)"
            )
            print(f"{'T':>5} {'this (us)':>10} {rev + ' (us)':>14} {'ratio':>7}  same captures")
            for period in PERIODS:
                mine, theirs = [], []
                same = True
                for _ in range(ROUNDS):
                    a = probe(REPO, period, clock)
                    b = probe(base, period, clock)
                    mine.append(a["us"])
                    theirs.append(b["us"])
                    same = same and a["captured"] == b["captured"]
                m, t = statistics.median(mine), statistics.median(theirs)
                print(f"{period:>5g} {m:>10.1f} {t:>14.1f} {m / t:>7.3f}  {same}")
        finally:
            subprocess.run(["git", "-C", str(REPO), "worktree", "remove", "--force", str(base)], check=True)


if __name__ == "__main__":
    args = sys.argv[1:]
    clock = "wall"
    if "--clock" in args:
        k = args.index("--clock")
        clock = args[k + 1]
        del args[k : k + 2]
        if clock not in ("wall", "cpu"):
            raise SystemExit(f"--clock {clock}: must be wall or cpu")
    main(args[0] if args else BASELINE, clock)
