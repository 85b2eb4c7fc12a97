"""Engine benchmarks: the SimPy floor, the time-stepped reference, and the paper's sweep.

Prints each figure as a ratio measured in this run, with its target:
1. per-intruder cost of the engine on the paper's T=2 scenario against a bare SimPy model with
   the same number of processes and timeouts and no geometry (target: within 4x);
2. the engine against the time-stepped reference at dt = 0.01 on the same trials, with the
   outcomes compared (target: at least 100x faster);
3. the Fig. 5 sweep (T = 1..15, five weights): scaling from 1 to 2 workers on a reduced sweep
   with every cell alone, the same sweep in lockstep (its trials tables compared), and the full
   sweep's wall time and intruders per second read from results/paper if `make paper` has run
   there (target: under 10 minutes);
4. the peak resident memory of a sweep recording trials only, at 4 and 16 trials (flat).
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

import simpy

from tdsim.engine import TrialSpec, run_trial
from tdsim.engine.game import Game
from tdsim.io.runner import execute
from tdsim.io.scenario import parse_scenario
from tdsim.io.trial_specs import trial_rng
from tdsim.model.arrivals import PeriodicArrivals
from tdsim.model.params import PAPER_PARAMS
from tdsim.reference import run_reference
from tdsim.strategies import make_strategy


def floor_model(n_intruders: int, period: float, n_steps: int, horizon: float) -> float:
    """A bare SimPy run with one process per intruder and an arrivals process, scheduling as
    many events in all as the engine's run (``n_steps``)."""
    env = simpy.Environment()
    # each intruder process costs its start and its end event; the rest are its timeouts
    per = max(1, round((n_steps - 3 * n_intruders) / max(1, n_intruders)))

    def intruder(env: simpy.Environment) -> object:
        for _ in range(per):
            yield env.timeout(period / per)

    def arrivals(env: simpy.Environment) -> object:
        for _ in range(n_intruders):
            env.process(intruder(env))
            yield env.timeout(period)

    t0 = time.perf_counter()
    env.process(arrivals(env))
    env.run(until=horizon + 1)
    return time.perf_counter() - t0


def count_steps(spec: TrialSpec, seed: int) -> int:
    """SimPy events the engine processes in one trial (counted in an untimed run): every event it scheduled
    (each gets the queue's next id) less those still queued at the end, whichever loop processed them."""
    game = Game(spec, trial_rng(seed, 0))
    game.run()
    env = game.env
    return next(env._eid) - len(env._queue)


MEMORY_PROBE = r"""
import resource, sys, tempfile
from pathlib import Path
from tdsim.io.runner import execute
from tdsim.io.scenario import parse_scenario
text = "name: mem\narrivals: {process: periodic, period: 2}\n"
text += "run: {horizon: 2000, trials: %s, seed: 1, chunk: 2}\nrecord: [trials]\n" % sys.argv[1]
with tempfile.TemporaryDirectory() as tmp:
    execute(parse_scenario(text), Path(tmp), workers=2, progress=False)
r = resource.getrusage
print(r(resource.RUSAGE_SELF).ru_maxrss, r(resource.RUSAGE_CHILDREN).ru_maxrss)
"""


def peak_rss_mb(trials: int) -> tuple[float, float]:
    """Peak resident memory (MB) of the driver and of the largest worker of a fresh sweep."""
    import subprocess

    out = subprocess.run(
        [sys.executable, "-c", MEMORY_PROBE, str(trials)], check=True, capture_output=True, text=True
    ).stdout.split()
    return int(out[-2]) / 1024.0, int(out[-1]) / 1024.0


def fig5_intruders(folder: Path) -> tuple[int, float]:
    """Intruders that arrived in a finished Fig. 5 sweep and the sum of its trials' engine
    time in seconds (from its trials table); (0, 0.0) if absent."""
    if not folder.exists():
        return 0, 0.0
    from tdsim.analysis import load

    try:
        tr = load(folder, "trials")
    except (FileNotFoundError, KeyError, ValueError):
        return 0, 0.0
    return int(tr["n_arrived"].sum()), float(tr["wall_seconds"].sum())


def _same_trials(a: Path, b: Path) -> bool:
    from tdsim.analysis import load

    ta, tb = (
        load(x, "trials").drop(columns=["wall_seconds"]).sort_values(["cell", "trial"]).reset_index(drop=True)
        for x in (a, b)
    )
    return bool(ta.equals(tb))


def verdict(ok: bool) -> str:
    return "met" if ok else "NOT met"


def main() -> None:
    print("tdsim engine benchmarks (paper parameters r_T=4, rho_A=1, rho_T=5, nu=0.75)")
    # 1. floor
    horizon, period = 2000.0, 2.0
    strat = make_strategy("earliest_breach")
    spec = TrialSpec(PAPER_PARAMS, PeriodicArrivals(period), strat, horizon)
    t0 = time.perf_counter()
    res = run_trial(spec, trial_rng(1, 0))
    t_engine = time.perf_counter() - t0
    n, ep = res.summary["n_arrived"], res.summary["epochs"]
    steps = count_steps(spec, 1)
    t_floor = min(floor_model(n, period, steps, horizon) for _ in range(3))
    r1 = t_engine / t_floor
    print(
        f"1. engine {1e6 * t_engine / n:.1f} us/intruder, bare SimPy floor {1e6 * t_floor / n:.2f} us/intruder "
        f"({n} intruders, {ep} epochs, {steps} SimPy events): ratio {r1:.0f}x, target <= 4x: {verdict(r1 <= 4)}"
    )
    # 2. reference
    spec2 = TrialSpec(PAPER_PARAMS, PeriodicArrivals(period), strat, 200.0)
    te = tr = 0.0
    same = 0
    trials = 3
    for i in range(trials):
        t0 = time.perf_counter()
        a = run_trial(spec2, trial_rng(2, i))
        te += time.perf_counter() - t0
        t0 = time.perf_counter()
        b = run_reference(spec2, trial_rng(2, i), 0.01)
        tr += time.perf_counter() - t0
        same += a.tables["intruders"]["outcome"] == b.tables["intruders"]["outcome"]
    r2 = tr / te
    print(
        f"2. time-stepped reference at dt=0.01 vs engine, {trials} trials x 200: engine {te:.2f} s, reference "
        f"{tr:.2f} s: ratio {r2:.1f}x, target >= 100x: {verdict(r2 >= 100)}; identical outcomes in {same}/{trials}"
    )
    # 3. sweep scaling on a reduced Fig. 5 sweep
    text = """
name: bench-sweep
arrivals: {process: periodic, period: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15]}
defender: {strategy: weighted_distance, weight: [0, 0.25, 0.5, 0.75, 1]}
run: {horizon: 1500, trials: 2, seed: 1, chunk: 1}
"""
    plan = parse_scenario(text)
    walls = {}
    with tempfile.TemporaryDirectory() as tmp:
        for w, lock in ((1, False), (2, False), (2, True)):
            t0 = time.perf_counter()
            execute(plan, Path(tmp) / f"w{w}{lock}", workers=w, progress=False, lockstep=lock)
            walls[w, lock] = time.perf_counter() - t0
        same = _same_trials(Path(tmp) / "w2False", Path(tmp) / "w2True")
    print(
        f"3. reduced Fig. 5 sweep (75 cells x 2 trials x 1500), each cell alone: 1 worker {walls[1, False]:.1f} s, "
        f"2 workers {walls[2, False]:.1f} s, speed-up {walls[1, False] / walls[2, False]:.2f}x"
    )
    print(
        f"   the five weights in lockstep, 2 workers: {walls[2, True]:.1f} s, {walls[2, False] / walls[2, True]:.2f}x "
        f"faster than each cell alone; trials tables identical (wall time aside): {same}"
    )
    wt = Path("results/paper/wall_times.txt")
    if wt.exists():
        line = [x for x in wt.read_text().splitlines() if x.startswith("paper-fig5")]
        if line:
            secs = float(line[0].split(":")[1].split()[0])
            partial = "resumed)" in line[0] and not line[0].endswith(" 0 resumed)")
            n_intr, busy = fig5_intruders(Path("results/paper/paper-fig5"))
            rate = f", {n_intr / secs:,.0f} intruders/s ({n_intr:,} intruders)" if n_intr else ""
            ok = "not measured (the run resumed earlier work)" if partial else verdict(secs < 600)
            print(f"   full Fig. 5 sweep (make paper): {secs / 60:.1f} min{rate}, target < 10 min: {ok}")
            if busy and not partial:
                print(
                    f"   its trials' own engine time adds up to {busy / 60:.1f} min (one worker's share of the work): "
                    f"{busy / secs:.2f}x from 2 workers on 2 cores"
                )
    else:
        print("   full Fig. 5 sweep: run `make paper` first (results/paper/wall_times.txt)")
    # 4. memory: a sweep recording trials only, at two sizes
    (d4, w4), (d16, w16) = peak_rss_mb(4), peak_rss_mb(16)
    flat = max(d16, w16) <= 1.1 * max(d4, w4)
    print(
        f"4. peak resident memory, 2-worker sweep recording trials (T=2, horizon 2000): 4 trials driver {d4:.0f} MB, "
        f"largest worker {w4:.0f} MB; 16 trials {d16:.0f} MB, {w16:.0f} MB: "
        f"{'flat' if flat else 'GROWS'} in the number of trials"
    )
    sys.stdout.flush()


if __name__ == "__main__":
    main()
