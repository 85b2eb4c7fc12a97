"""Benchmark of the compiled kernels: each figure a ratio measured in this run.

1. per-intruder engine cost at T = 1, 2, 8, 14 on the pure-Python solver path (``TDSIM_KERNELS=python``,
   "before") and the compiled one ("after"), each pair measured one right after the other, best of
   ``REPEATS`` alternating runs (wall-clock ratios on a shared machine still swing 10-30%);
2. the engine at T = 2 against a bare SimPy model with the same number of events (target <= 6x) and
   against a minimal model (one arrivals process, one process per intruder with one timeout);
3. the sensing-safe and Eq. (8) solvers against the exhaustive grid fine enough for 1e-4 in tau
   (target >= 50x), on both paths;
4. the kernels' first-call compile time in a fresh process with an empty numba cache, and in a second
   process that loads the cache (numba's cache is per machine: this is what a worker pays);
5. a reduced Fig. 5 sweep (horizon and trials cut, 2 workers) on both paths: intruders per second and
   the full sweep's time extrapolated from it (target < 8 min); the full sweep is `make paper`.

Sizes are reduced to keep the run to a few minutes; ``--quick`` cuts them further.
"""

from __future__ import annotations

import argparse
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import simpy

sys.path.insert(0, str(Path(__file__).resolve().parent))

import bench_solver
from bench_engine import count_steps, floor_model

from tdsim.engine import TrialSpec, run_trial
from tdsim.io.runner import execute
from tdsim.io.scenario import parse_scenario
from tdsim.io.trial_specs import trial_rng
from tdsim.model import engagement as eng
from tdsim.model.arrivals import PeriodicArrivals
from tdsim.model.jit import ENV_VAR, solver_path
from tdsim.model.params import PAPER_PARAMS
from tdsim.strategies import make_strategy

REPEATS = 3
FIG5_INTRUDERS = 16_600_000
"""Intruders of the full Fig. 5 sweep (75 cells x 100 trials x horizon 1e4)."""


def trial_seconds(period: float, horizon: float, compiled: bool) -> tuple[float, int]:
    spec = TrialSpec(PAPER_PARAMS, PeriodicArrivals(period), make_strategy("earliest_breach"), horizon)
    with solver_path(compiled):
        t0 = time.perf_counter()
        res = run_trial(spec, trial_rng(1, 0))
        return time.perf_counter() - t0, int(res.summary["n_arrived"])


def minimal_model(n_intruders: int, period: float, horizon: float) -> float:
    """One arrivals process, one process per intruder with one timeout."""
    env = simpy.Environment()

    def intruder(env: simpy.Environment) -> object:
        yield env.timeout(period)

    def arrivals(env: simpy.Environment) -> object:
        for _ in range(n_intruders):
            env.process(intruder(env))
            yield env.timeout(period)

    t0 = time.perf_counter()
    env.process(arrivals(env))
    env.run(until=horizon + 1)
    return time.perf_counter() - t0


COMPILE_PROBE = r"""
import time
t0 = time.perf_counter()
from tdsim.model import engagement as eng
from tdsim.model.params import PAPER_PARAMS as P
t1 = time.perf_counter()
eng.earliest_engagement(P, (4.5, 0.0), (6.0, 2.0))
eng.eq8_engagement(P, (4.5, 0.0), (6.0, 2.0))
t2 = time.perf_counter()
print(t1 - t0, t2 - t1)
"""


def compile_probe(cache: str, kernels: str = "compiled") -> tuple[float, float]:
    """(import seconds, first-solve seconds) of a fresh process with numba's cache in ``cache``."""
    env = {**os.environ, "NUMBA_CACHE_DIR": cache, ENV_VAR: kernels}
    out = subprocess.run([sys.executable, "-c", COMPILE_PROBE], check=True, capture_output=True, text=True, env=env)
    a, b = out.stdout.split()
    return float(a), float(b)


def fig5_reduced(horizon: float, trials: int, compiled: bool, folder: Path) -> tuple[float, int]:
    text = Path("scenarios/paper-fig5.yaml").read_text()
    full = "run: {horizon: 10000, trials: 100, seed: 2023}"
    text = text.replace(full, f"run: {{horizon: {horizon}, trials: {trials}, seed: 2023}}")
    plan = parse_scenario(text)
    previous = os.environ.get(ENV_VAR)
    os.environ[ENV_VAR] = "compiled" if compiled else "python"  # the workers' choice
    try:
        with solver_path(compiled):
            t0 = time.perf_counter()
            execute(plan, folder, workers=2, progress=False)
            wall = time.perf_counter() - t0
    finally:
        if previous is None:
            os.environ.pop(ENV_VAR, None)
        else:
            os.environ[ENV_VAR] = previous
    from tdsim.analysis import load

    return wall, int(load(folder, "trials")["n_arrived"].sum())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="smaller sizes (a smoke run)")
    args = ap.parse_args()
    n_intr = 100 if args.quick else 400
    print("tdsim compiled-kernel benchmarks (paper parameters; wall clock, pairs measured back to back)")

    # 1. per-intruder cost before / after
    print(f"1. per-intruder engine cost, earliest_breach, {n_intr} intruders per trial, best of {REPEATS}:")
    trial_seconds(2.0, 40.0, True)  # load the kernels before timing
    for period in (1.0, 2.0, 8.0, 14.0):
        best = {False: math.inf, True: math.inf}
        n = 0
        for _ in range(REPEATS):
            for compiled in (False, True):
                dt, n = trial_seconds(period, n_intr * period, compiled)
                best[compiled] = min(best[compiled], dt)
        before, after = 1e6 * best[False] / n, 1e6 * best[True] / n
        print(
            f"   T = {period:4.0f}: python {before:6.1f} us, compiled {after:6.1f} us per intruder:"
            f" {before / after:.2f}x"
        )

    # 2. the SimPy floor
    horizon, period = 2000.0, 2.0
    spec = TrialSpec(PAPER_PARAMS, PeriodicArrivals(period), make_strategy("earliest_breach"), horizon)
    t_engine = min(trial_seconds(period, horizon, True)[0] for _ in range(REPEATS))
    res = run_trial(spec, trial_rng(1, 0))
    n = int(res.summary["n_arrived"])
    steps = count_steps(spec, 1)
    t_floor = min(floor_model(n, period, steps, horizon) for _ in range(REPEATS))
    t_min = min(minimal_model(n, period, horizon) for _ in range(REPEATS))
    r_floor, r_min = t_engine / t_floor, t_engine / t_min
    print(
        f"2. engine at T = 2 (compiled): {1e6 * t_engine / n:.1f} us/intruder; bare SimPy model with the same"
        f" {steps} events {1e6 * t_floor / n:.2f} us: {r_floor:.1f}x (target <= 6x:"
        f" {'met' if r_floor <= 6 else 'NOT met'}); minimal model {1e6 * t_min / n:.2f} us: {r_min:.1f}x"
    )

    # 3. solver against the grid
    cfgs = bench_solver.configurations(PAPER_PARAMS, 50 if args.quick else 200, bench_solver.SEED)
    tau8 = [e.tau for e in (eng.eq8_engagement(PAPER_PARAMS, xd, xa) for xd, xa in cfgs) if e is not None]
    h = 8.0 * bench_solver.TARGET_ACCURACY
    while True:
        taus = [bench_solver.grid_eq8(PAPER_PARAMS, xd, xa, h) for xd, xa in cfgs]
        err = max(math.inf if t is None else abs(t - t8) for t, t8 in zip(taus, tau8, strict=True))
        if err <= bench_solver.TARGET_ACCURACY:
            break
        h *= 0.5
    t_grid = bench_solver.median_time(lambda xd, xa: bench_solver.grid_eq8(PAPER_PARAMS, xd, xa, h), cfgs)
    print(f"3. solver vs the exhaustive grid (step {h:.1e}, max error {err:.1e} <= 1e-4), median per solve:")
    for compiled in (False, True):
        with solver_path(compiled):
            t8 = bench_solver.median_time(lambda xd, xa: eng.eq8_engagement(PAPER_PARAMS, xd, xa), cfgs)
            ts = bench_solver.median_time(lambda xd, xa: eng.earliest_engagement(PAPER_PARAMS, xd, xa), cfgs)
        name = "compiled" if compiled else "python  "
        print(
            f"   {name}: eq8 {1e6 * t8:6.1f} us ({t_grid / t8:5.1f}x the grid), safe {1e6 * ts:6.1f} us"
            f" ({t_grid / ts:5.1f}x; target >= 50x: {'met' if t_grid / ts >= 50 else 'NOT met'})"
        )

    # 4. compile time
    with tempfile.TemporaryDirectory() as cache:
        cold = compile_probe(cache)
        warm = compile_probe(cache)
    base = compile_probe(tempfile.gettempdir(), "python")
    print(
        f"4. first solve in a fresh process: empty numba cache {cold[1]:.2f} s (compiling), cache loaded"
        f" {warm[1]:.2f} s, pure-Python path {base[1]:.3f} s; import {cold[0]:.2f} / {warm[0]:.2f} / {base[0]:.2f} s"
    )

    # 5. reduced Fig. 5 sweep
    horizon5, trials5 = (400.0, 1) if args.quick else (1500.0, 2)
    with tempfile.TemporaryDirectory() as tmp:
        rates = {}
        for compiled in (False, True):
            wall, n5 = fig5_reduced(horizon5, trials5, compiled, Path(tmp) / f"c{compiled}")
            rates[compiled] = n5 / wall
            print(
                f"5. reduced Fig. 5 sweep ({'compiled' if compiled else 'python'}; 75 cells x {trials5} trials x"
                f" horizon {horizon5:.0f}, 2 workers): {wall:.1f} s for {n5:,} intruders = {rates[compiled]:,.0f}"
                f" intruders/s; full sweep ({FIG5_INTRUDERS / 1e6:.1f} M) extrapolated"
                f" {FIG5_INTRUDERS / rates[compiled] / 60:.1f} min (target < 8 min)"
            )
    print(f"   compiled / python sweep throughput: {rates[True] / rates[False]:.2f}x")


if __name__ == "__main__":
    main()
