"""What the rational breach run (the default) changes against the run to r_T u(theta_C).

The periodic paper's game, Earliest Breach, T = 2, 6, 13, the same trials (seed 2023) for both
runs: `tdsim.studies.hypotheses.breach_run_table` (also the `tdsim paper` stage ``breach-run``).
Prints the fates, the breaches later than rho_T/nu after arrival, the mean breach game and the
paired difference of the capture fraction.

    PYTHONPATH=. python benchmarks/breach_run.py [--trials 20] [--horizon 1000]
"""

from __future__ import annotations

import argparse

import pandas as pd

from tdsim.studies.hypotheses import breach_run_table


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=20)
    ap.add_argument("--horizon", type=float, default=1000.0)
    args = ap.parse_args()
    with pd.option_context("display.width", 250, "display.max_columns", 30):
        print(breach_run_table(args.trials, args.horizon).round(5).to_string(index=False))


if __name__ == "__main__":
    main()
