"""In-game solve medians: every engagement solve a trial asks, played again alone, by answer.

A trial of the paper game (`PAPER_PARAMS`, Earliest Breach, periodic arrivals, compiled kernels warmed
first) is played once with `solve_table.SolveTable` recording every solve the engine asks; each
recorded solve is then timed alone (best of ``REPEATS``), and the median per call is printed for each
answer: 'none' (not capturable), 'contact', 'plan' (a planned engagement), and 'first' (the
first-intruder rule, once per trial). Medians, not means: a handful of slow solves do not move them.

Run: ``PYTHONPATH=. python benchmarks/solve_medians.py [--python]``.
"""

from __future__ import annotations

import argparse
import gc
import math
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from solve_table import SolveTable

from tdsim.engine import TrialSpec, run_trial
from tdsim.io.runner import trial_rng
from tdsim.model import engagement as eng
from tdsim.model import jit
from tdsim.model.arrivals import PeriodicArrivals
from tdsim.model.params import PAPER_PARAMS
from tdsim.strategies import make_strategy

REPEATS = 5
PERIODS = (1.0, 2.0, 14.0)
N_INTRUDERS = 400


def medians(period: float, compiled: bool) -> dict[str, tuple[int, float]]:
    """answer kind -> (distinct solves, median seconds per call) for one trial at period T."""
    spec = TrialSpec(PAPER_PARAMS, PeriodicArrivals(period), make_strategy("earliest_breach"), N_INTRUDERS * period)
    table = SolveTable()
    with jit.solver_path(compiled):
        with table.active(False):
            run_trial(spec, trial_rng(1, 0))
        per: dict[str, list[float]] = {}
        gc.collect()
        for key, kind in table.kinds.items():
            fn, args, kw = getattr(eng, key[0]), key[1], dict(key[2:])
            best = math.inf
            for _ in range(REPEATS):
                t0 = time.perf_counter()
                fn(*args, **kw)
                best = min(best, time.perf_counter() - t0)
            per.setdefault(kind, []).append(best)
    return {kind: (len(v), statistics.median(v)) for kind, v in per.items()}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--python", action="store_true", help="also the pure-Python path")
    args = ap.parse_args()
    jit.warm()
    paths = (True, False) if args.python else (True,)
    print(
        f"in-game solve medians, us per call (paper game, Earliest Breach, {N_INTRUDERS} intruders, best of {REPEATS})"
    )
    kinds = ("none", "contact", "plan", "first")
    print(f"   {'path':>8} {'T':>4} " + " ".join(f"{k:>16}" for k in kinds))
    for compiled in paths:
        for period in PERIODS:
            found = medians(period, compiled)
            cells = [f"{found[k][0]:5d} x {1e6 * found[k][1]:7.2f}" if k in found else f"{'-':>16}" for k in kinds]
            name = "compiled" if compiled else "python"
            print(f"   {name:>8} {period:4.0f} " + " ".join(cells))
    print("   cells: distinct solves x median us per call; targets: none <= 1.5 us, plan <= 50 us")


if __name__ == "__main__":
    main()
