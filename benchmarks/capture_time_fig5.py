"""Fig. 5 at T = 11..15 with `capture_time: printed` against the exact capture time.

The periodic paper's game, Earliest Breach, default options otherwise, the same trials (seed 2023)
for both options: `tdsim.studies.hypotheses.capture_time_table` (also the `tdsim paper` stage
``capture-time-fig5``). The paper claims a capture fraction of 1 from T = 13.

    PYTHONPATH=. python benchmarks/capture_time_fig5.py [--trials 20] [--horizon 2000]
"""

from __future__ import annotations

import argparse

from tdsim.studies.hypotheses import capture_time_table


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=20)
    ap.add_argument("--horizon", type=float, default=2000.0)
    args = ap.parse_args()
    print(capture_time_table(args.trials, args.horizon).round(4).to_string(index=False))


if __name__ == "__main__":
    main()
