"""Omega_cap as Eq. (7)'s interval against the solvers' capturability.

The periodic paper's game; defenders on the capture circle, at the guaranteed radius and at the
centre; a polar grid of intruder positions over the TSR (`tdsim.studies.hypotheses.omega_cap_counts`,
also the `tdsim paper` stage ``omega-cap``). Writes the disagreement figure and prints the counts.

    PYTHONPATH=. python benchmarks/omega_cap_map.py [--radii 40] [--angles 90] [--out results/omega_cap]
"""

from __future__ import annotations

import argparse

from tdsim.studies.hypotheses import omega_cap_counts


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--radii", type=int, default=40)
    ap.add_argument("--angles", type=int, default=90)
    ap.add_argument("--out", default="results/omega_cap")
    args = ap.parse_args()
    paths, counts = omega_cap_counts(args.out, args.radii, args.angles)
    print(counts.to_string(index=False))
    print("figure:", ", ".join(str(x) for x in paths))


if __name__ == "__main__":
    main()
