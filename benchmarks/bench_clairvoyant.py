"""The free-motion clairvoyant against the api one on the same instances: how many instances gain
captures, by how much in all, whether every search is proven, and the search time per instance
(free / api time measured in the same run).

Instances: periodic arrivals (period ``--period``, default 8) of the paper's game, ``--arrivals``
(default 9) per instance, horizon period x arrivals, angles from trial i's stream of seed 2023,
i = 0 .. ``--instances`` - 1 (default 10). Run: ``python benchmarks/bench_clairvoyant.py
[--waiting-points 3] [--ahead 1] [--time-limit 60]``.
"""

from __future__ import annotations

import argparse
import statistics

from tdsim.io.trial_specs import trial_rng
from tdsim.model.arrivals import PeriodicArrivals
from tdsim.model.capture_rate_bound import capture_chain_bound
from tdsim.model.params import PAPER_PARAMS
from tdsim.studies.clairvoyant import clairvoyant


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--period", type=float, default=8.0)
    ap.add_argument("--arrivals", type=int, default=9)
    ap.add_argument("--instances", type=int, default=10)
    ap.add_argument("--waiting-points", type=int, default=3)
    ap.add_argument("--ahead", type=int, default=1)
    ap.add_argument("--time-limit", type=float, default=60.0)
    args = ap.parse_args()
    horizon = args.period * args.arrivals
    print(
        f"T = {args.period:g}, {args.arrivals} arrivals, horizon {horizon:g}, waiting_points={args.waiting_points}, "
        f"ahead={args.ahead}, time limit {args.time_limit:g} s"
    )
    print("instance | api | api (reject) | free | proven | chain bound | api s | free s")
    # warm the solver's kernels (compile or cache load) before anything is timed
    clairvoyant(PAPER_PARAMS, PeriodicArrivals(args.period).schedule(horizon, trial_rng(2023, 0)), horizon)
    totals = {"api": 0, "reject": 0, "free": 0}
    gains, times_api, times_free, unproven = 0, [], [], 0
    for i in range(args.instances):
        arrivals = PeriodicArrivals(args.period).schedule(horizon, trial_rng(2023, i))
        api = clairvoyant(PAPER_PARAMS, arrivals, horizon)
        rej = clairvoyant(PAPER_PARAMS, arrivals, horizon, contacts="reject")
        free = clairvoyant(
            PAPER_PARAMS,
            arrivals,
            horizon,
            motion="free",
            waiting_points=args.waiting_points,
            ahead=args.ahead,
            time_limit=args.time_limit,
        )
        chain = capture_chain_bound(PAPER_PARAMS, arrivals, horizon).captures
        totals["api"] += api.captures
        totals["reject"] += rej.captures
        totals["free"] += free.captures
        gains += free.captures > api.captures
        unproven += not free.proven
        times_api.append(api.seconds)
        times_free.append(free.seconds)
        print(
            f"{i} | {api.captures} | {rej.captures} | {free.captures} | {free.proven} | {chain} | "
            f"{api.seconds:.3f} | {free.seconds:.2f}",
            flush=True,
        )
    gain = totals["free"] - totals["api"]
    print(
        f"free gains on {gains} of {args.instances} instances: {totals['free']} captures against {totals['api']} "
        f"(+{gain}, {100.0 * gain / max(totals['api'], 1):+.1f}%); api with contacts rejected {totals['reject']}; "
        f"{unproven} unproven"
    )
    print(
        f"search time per instance: free median {statistics.median(times_free):.2f} s, max {max(times_free):.2f} s; "
        f"api median {statistics.median(times_api):.3f} s (free / api = "
        f"{sum(times_free) / max(sum(times_api), 1e-12):.0f}x in all)"
    )


if __name__ == "__main__":
    main()
