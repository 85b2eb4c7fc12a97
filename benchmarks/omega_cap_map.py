"""Omega_cap as Eq. (7)'s interval against the solvers' capturability (issue 16, section 2).

The periodic paper's game; defenders on the capture circle, at the guaranteed radius and at the
centre; a polar grid of intruder positions over the TSR. Writes the disagreement figure and prints
the counts per defender radius.

    PYTHONPATH=. python benchmarks/omega_cap_map.py [--radii 40] [--angles 90] [--out results/omega_cap]
"""

from __future__ import annotations

import argparse

from tdsim.model.params import GameParams
from tdsim.viz.capturable import fig_capturable_disagreement


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--radii", type=int, default=40)
    ap.add_argument("--angles", type=int, default=90)
    ap.add_argument("--out", default="results/omega_cap")
    args = ap.parse_args()
    p = GameParams(target_radius=4, sensing_radius=1, tsr_width=5, speed_ratio=0.75)
    paths, counts = fig_capturable_disagreement(p, args.out, args.radii, args.angles)
    for name, c in counts.items():
        print(f"{name:18s} {c}")
    print("figure:", ", ".join(str(x) for x in paths))


if __name__ == "__main__":
    main()
