"""Fig. 5 at T = 11..15 with `capture_time: printed` against the exact capture time (issue 16, section 2).

The periodic paper's game (r_T = 4, rho_A = 1, rho_T = 5, nu = 0.75), Earliest Breach, default
options otherwise, the same trials (seed 2023, trial i's stream as `tdsim run` draws it). Prints the
capture fraction per period with its 95% interval, for both options. The paper claims 1 from T = 13.

    PYTHONPATH=. python benchmarks/capture_time_fig5.py [--trials 20] [--horizon 2000]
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
    ap.add_argument("--horizon", type=float, default=2000.0)
    args = ap.parse_args()
    print(f"{args.trials} trials x horizon {args.horizon:g}, Earliest Breach, seed 2023")
    print("  T   exact (95% CI)       printed (95% CI)     printed: breached  escaped")
    for period in (11.0, 12.0, 13.0, 14.0, 15.0):
        cols = []
        fates = {"breached": 0, "escaped": 0}
        for option in ("exact", "printed"):
            fr = []
            for i in range(args.trials):
                opts = EngineOptions(capture_time=option)  # type: ignore[arg-type]
                spec = TrialSpec(P, PeriodicArrivals(period), make_strategy("earliest_breach"), args.horizon, opts)
                res = run_trial(spec, trial_rng(2023, i))
                fr.append(res.summary["capture_fraction"])
                if option == "printed":
                    fates["breached"] += int(res.summary["n_breached"])
                    fates["escaped"] += int(res.summary["n_escaped"])
            x = np.array(fr)
            cols.append(f"{x.mean():.4f} ± {1.96 * x.std(ddof=1) / math.sqrt(len(x)):.4f}")
        print(f"{period:3g}   {cols[0]:20s} {cols[1]:20s} {fates['breached']:17d} {fates['escaped']:8d}")


if __name__ == "__main__":
    main()
