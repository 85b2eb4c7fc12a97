"""The free-motion clairvoyant against the online policies of a sweep on the same arrivals: (policy,
trial) pairs above the free-motion optimum or its class's api part (both must be 0), api above free,
free above the chain bound (must be 0), and the search time per instance against the api search's.

Instances: periodic arrivals of the paper's game, trial i of each seed (``--seeds``, default 99 and
2023), periods ``--periods`` (default 1, 2, 3, 4, 6, 8, 12), 6 arrivals up to T = 4 and 4 above
(horizon n T), ``--trials`` per (seed, period) (default 10). Policies, played by the engine:
Earliest Breach, earliest engagement and nearest agent, each idling to the guaranteed radius and
to radii 0, 2, 4, 6 and 7. Each policy is also compared with the api class that has its idle stop
and the paper's first-intruder rule (the class that contains its play). Run: ``python -m benchmarks
dominance [--seeds 99,2023] [--periods 1,2,3,4,6,8,12] [--trials 10] [--time-limit 60]``.
"""

from __future__ import annotations

import argparse
import time

from tdsim.engine import EngineOptions, TrialSpec, run_trial
from tdsim.io.trial_specs import trial_rng
from tdsim.model.arrivals import PeriodicArrivals
from tdsim.model.capture_rate_bound import capture_chain_bound
from tdsim.model.params import PAPER_PARAMS
from tdsim.strategies import make_strategy
from tdsim.studies.clairvoyant import clairvoyant

STRATEGIES = ("earliest_breach", "earliest_engagement", "nearest_agent")
IDLE_RADII = (None, 0.0, 2.0, 4.0, 6.0, 7.0)
"""None: the guaranteed radius (the engine's default idle stop)."""


def _floats(text: str) -> list[float]:
    return [float(x) for x in text.split(",")]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", default="99,2023")
    ap.add_argument("--periods", default="1,2,3,4,6,8,12")
    ap.add_argument("--trials", type=int, default=10)
    ap.add_argument("--time-limit", type=float, default=60.0)
    args = ap.parse_args()
    p = PAPER_PARAMS
    seeds = [int(s) for s in args.seeds.split(",")]
    print(f"seeds {seeds}, periods {args.periods}, {args.trials} trials, time limit {args.time_limit:g} s")
    clairvoyant(p, PeriodicArrivals(2.0).schedule(8.0, trial_rng(0, 0)), 8.0)  # warm the solver's kernels
    counts = {"instances": 0, "pairs": 0, "above_free": 0, "above_class": 0, "api_above_free": 0, "above_bound": 0}
    unproven, t_free, t_api = 0, 0.0, 0.0
    for seed in seeds:
        for period in _floats(args.periods):
            n = 6 if period <= 4.0 else 4
            horizon = n * period
            for trial in range(args.trials):
                arrivals = PeriodicArrivals(period).schedule(horizon, trial_rng(seed, trial))
                free = clairvoyant(p, arrivals, horizon, motion="free", time_limit=args.time_limit)
                api = clairvoyant(p, arrivals, horizon)
                chain = capture_chain_bound(p, arrivals, horizon).captures
                t_free, t_api = t_free + free.seconds, t_api + api.seconds
                unproven += not free.proven
                counts["instances"] += 1
                counts["api_above_free"] += api.captures > free.captures
                counts["above_bound"] += free.captures > chain
                best = 0
                for radius in IDLE_RADII:
                    stop = p.guaranteed_radius if radius is None else radius
                    own = clairvoyant(p, arrivals, horizon, idle_radii=[stop], first_intruder=True).captures
                    idle = {} if radius is None else {"idle_stop": "radius", "idle_radius": radius}
                    options = EngineOptions(**idle)  # type: ignore[arg-type]
                    for name in STRATEGIES:
                        spec = TrialSpec(p, PeriodicArrivals(period), make_strategy(name), horizon, options)
                        online = int(run_trial(spec, trial_rng(seed, trial)).summary["n_captured"])
                        best = max(best, online)
                        counts["pairs"] += 1
                        if online > free.captures:
                            counts["above_free"] += 1
                            print(f"  ABOVE FREE: {name}, idle radius {stop:g}: {online} > {free.captures}")
                        if online > own:
                            counts["above_class"] += 1
                            print(f"  ABOVE ITS CLASS: {name}, idle radius {stop:g}: {online} > {own}")
                print(
                    f"seed {seed} T {period:g} trial {trial}: best online {best}, api {api.captures}, free "
                    f"{free.captures} ({'proven' if free.proven else f'cut, bound {free.bound}'}, "
                    f"{free.seconds:.2f} s), chain bound {chain}",
                    flush=True,
                )
    print(
        f"{counts['instances']} instances, {counts['pairs']} (policy, trial) pairs: {counts['above_free']} above the "
        f"free-motion optimum, {counts['above_class']} above the api class with their idle stop and the "
        f"first-intruder rule, {counts['api_above_free']} api above free, {counts['above_bound']} free above the chain "
        f"bound (all must be 0); {unproven} free searches cut"
    )
    print(
        f"search time: free {t_free:.1f} s in all ({t_free / counts['instances']:.3f} s per instance), "
        f"api {t_api:.1f} s (free / api = {t_free / max(t_api, 1e-12):.0f}x)"
    )


if __name__ == "__main__":
    t0 = time.perf_counter()
    main()
    print(f"wall {time.perf_counter() - t0:.0f} s")
