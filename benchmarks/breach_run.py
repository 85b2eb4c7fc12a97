"""What the rational breach run changes (issue 16, section 3), at reduced size.

The periodic paper's game (r_T = 4, rho_A = 1, rho_T = 5, nu = 0.75), Earliest Breach, default
options, T = 2, 6, 13; the same trials (seed 2023, trial i's stream as `tdsim run` draws it) with
`breach_run: apollonius_center` (today's default) and `breach_run: rational`. Prints the fates, the
mean duration of the breaching intruders' games (t_end - t_arrival), the share of breaches that
come from a contact (ending before rho_T/nu), the breaches later than rho_T/nu, and the paired
difference of the capture fraction.

    PYTHONPATH=. python benchmarks/breach_run.py [--trials 20] [--horizon 1000]
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from tdsim.engine import EngineOptions, TrialSpec, run_trial
from tdsim.io.runner import trial_rng
from tdsim.model.arrivals import PeriodicArrivals
from tdsim.model.params import PAPER_PARAMS
from tdsim.strategies import make_strategy

P = PAPER_PARAMS


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=20)
    ap.add_argument("--horizon", type=float, default=1000.0)
    args = ap.parse_args()
    print(f"{args.trials} trials x horizon {args.horizon:g}, Earliest Breach, seed 2023")
    print("  T  breach_run          captured  breached  escaped  contact breaches  mean breach game  capture fraction")
    for period in (2.0, 6.0, 13.0):
        fractions: dict[str, list[float]] = {}
        for run in ("apollonius_center", "rational"):
            counts = {"captured": 0, "breached": 0, "escaped": 0}
            durations: list[float] = []
            early = 0
            late: list[float] = []
            fr = []
            for i in range(args.trials):
                spec = TrialSpec(
                    P,
                    PeriodicArrivals(period),
                    make_strategy("earliest_breach"),
                    args.horizon,
                    EngineOptions(breach_run=run),  # type: ignore[arg-type]
                )
                res = run_trial(spec, trial_rng(2023, i))
                it = res.tables["intruders"]
                for o, a, e in zip(it["outcome"], it["t_arrival"], it["t_end"], strict=True):
                    if o in counts:
                        counts[o] += 1
                    if o == "breached":
                        durations.append(e - a)
                        early += e - a < P.breach_time - 1e-9
                        if e - a > P.breach_time + 1e-9:
                            late.append(e - a - P.breach_time)
                fr.append(res.summary["capture_fraction"])
            fractions[run] = fr
            m = float(np.mean(durations)) if durations else math.nan
            print(
                f"{period:3g}  {run:18s} {counts['captured']:9d} {counts['breached']:9d} {counts['escaped']:8d}"
                f" {early:17d} {m:17.4f} {np.mean(fr):17.5f}"
            )
            if late:
                print(
                    f"     {len(late)} breaches later than rho_T/nu after arrival, "
                    f"by {np.mean(late):.4f} on average, {max(late):.4f} at most"
                )
        d = np.array(fractions["rational"]) - np.array(fractions["apollonius_center"])
        h = 1.96 * float(d.std(ddof=1)) / math.sqrt(len(d)) if len(d) > 1 else math.nan
        print(
            f"     rational - apollonius_center, paired: {d.mean():+.5f} ± {h:.5f}; differing trials: {(d != 0).sum()}"
        )


if __name__ == "__main__":
    main()
