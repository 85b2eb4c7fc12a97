"""Where the engine's time goes on the compiled path: per category of work.

For the paper game (`PAPER_PARAMS`, periodic T = 1, 2, 8, 14, Earliest Breach, compiled kernels
warmed first), per T:

1. a cProfile run of `run_trial` with every function's self time (tottime) put in one category by
   its module and name (`profile_categories`: solver, plan and `Leg` building, contacts, game loop, decisions,
   recorder, SimPy, numpy/builtins/stdlib), printed twice: with builtins, numpy and the standard
   library as their own category, and charged to the category of their callers; `Leg` objects
   built, SimPy events, epochs and solves per intruder, and the calls per intruder of the top
   functions. cProfile charges a fixed cost to every Python call, so it inflates call-heavy code
   (the game loop, SimPy, small helpers) against compiled kernels; its shares are a map, the
   ablation below is the measurement;
2. an uninstrumented ablation: the same trial with every engagement solve answered from a table
   recorded on a first run (`solve_table.SolveTable`, keyed by the solve's exact arguments; the
   trial's summary checked identical), against the full run and a bare SimPy model with the same
   number of events (`bench_engine.floor_model`): what the engine would cost against bare SimPy if
   solves were free; the recorded solves played again alone, by answer (a check on the solver's
   cost); and a bare SimPy model with the engine's own mix of timeouts, interrupts and processes
   (`event_mix_model`) against the engine's SimPy share;
3. the same ablation on a reduced Fig. 5 sweep (75 cells, lockstep, one in-process worker, the
   trials tables checked identical), and one cProfile run of it, for the sweep's 8-minute target.

Run: ``PYTHONPATH=. python benchmarks/profile_engine.py [--quick] [--clock cpu]`` (a few minutes;
``--quick`` under one; ``--clock cpu`` times CPU time instead of the wall clock, for a shared machine).
Timed figures are the best of ``ABLATION_REPEATS`` interleaved runs (``REPEATS`` for the sweep and the
cProfile runs); only ratios measured within one run are meaningful on a shared machine. The engine
is also compared with the minimal SimPy model (an arrivals process and one process per intruder that
sleeps once: `minimal_model`).
"""

from __future__ import annotations

import argparse
import cProfile
import gc
import math
import pstats
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import simpy

sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_engine import count_steps, floor_model
from profile_categories import (
    CATEGORIES,
    CONTACTS,
    DECISIONS,
    INTERRUPTION_LINE,
    LEGS,
    LOOP,
    PROCESS_LINE,
    RECORDER,
    SIMPY,
    SOLVER,
    TIMEOUT_LINE,
    Profile,
    category,
    engine_timer,
    engine_wakeup,
    header,
    is_leg_init,
    rename_dataclass_code,
    row,
    short_name,
    simpy_init,
)
from solve_table import SolveTable

from tdsim.engine import TrialSpec, run_trial
from tdsim.engine.scheduling import Wakeup
from tdsim.engine.specification import TrialResult
from tdsim.io.runner import execute
from tdsim.io.scenario import parse_scenario
from tdsim.io.trial_specs import trial_rng
from tdsim.model import engagement as eng
from tdsim.model import jit
from tdsim.model.arrivals import PeriodicArrivals
from tdsim.model.params import PAPER_PARAMS
from tdsim.strategies import make_strategy

REPEATS = 3
ABLATION_REPEATS = 5
PERIODS = (1.0, 2.0, 8.0, 14.0)
SEED = 1
"""`trial_rng(SEED, 0)`: the trial `bench_kernels.trial_seconds` and `bench_engine.count_steps` play."""
FIG5_SECONDS, FIG5_TARGET = 919.0, 480.0
"""The full Fig. 5 sweep on 2 workers, compiled kernels (README, 2026-12-17: 15 min 19 s), and its target."""


def paper_spec(period: float, n_intruders: int) -> TrialSpec:
    return TrialSpec(PAPER_PARAMS, PeriodicArrivals(period), make_strategy("earliest_breach"), n_intruders * period)


def play(spec: TrialSpec) -> tuple[float, TrialResult]:
    gc.collect()  # every timed run starts from the same heap
    t0 = time.perf_counter()
    res = run_trial(spec, trial_rng(SEED, 0))
    return time.perf_counter() - t0, res


def same_summary(a: TrialResult, b: TrialResult) -> bool:
    strip = ("wall_seconds",)
    return {k: v for k, v in a.summary.items() if k not in strip} == {
        k: v for k, v in b.summary.items() if k not in strip
    }


def event_mix_model(n_intruders: int, period: float, life: float, timeouts: float, interrupts: float) -> float:
    """Bare SimPy with the engine's event mix and no geometry: one process per intruder living up to
    ``life``; ``timeouts`` timeouts and ``interrupts`` interrupts per intruder on average, the arrivals
    process's two sleeps per period included (spread evenly; halfway into its first leg the arrivals
    process interrupts the newest live intruder). Returns the seconds it took."""
    env = simpy.Environment()
    live: list[simpy.Process] = []
    own = max(0.0, timeouts - 2.0)  # per intruder process: the arrivals process sleeps twice per period
    first = 0.5 * min(period, life)

    def intruder(env: simpy.Environment, k: int) -> Any:
        for _ in range(k):
            yield env.timeout(life / k)  # a wake-up (its value not None) ends it early: a fresh timeout after it

    def arrivals(env: simpy.Environment) -> Any:
        made = sent = 0
        for i in range(n_intruders):
            k = round((i + 1) * own) - made  # Bresenham: the average is ``own``
            made += k
            live.append(env.process(intruder(env, k)))
            yield env.timeout(first)
            while live and not live[-1].is_alive:
                live.pop()
            while live and sent < round((i + 1) * interrupts):
                Wakeup(live[-1], "moved")  # the engine's wake-up (`tdsim.engine.scheduling`), not an interrupt
                sent += 1
            yield env.timeout(period - first)

    t0 = time.perf_counter()
    env.process(arrivals(env))
    env.run(until=n_intruders * period + life + 1)
    return time.perf_counter() - t0


def minimal_model(n_intruders: int, period: float, life: float) -> float:
    """The smallest SimPy model of the game: an arrivals process and one process per intruder that
    sleeps once, for its radial run (``life``). Returns the seconds it took."""
    env = simpy.Environment()

    def intruder(env: simpy.Environment) -> Any:
        yield env.timeout(life)

    def arrivals(env: simpy.Environment) -> Any:
        for _ in range(n_intruders):
            env.process(intruder(env))
            yield env.timeout(period)

    t0 = time.perf_counter()
    env.process(arrivals(env))
    env.run(until=n_intruders * period + life + 1)
    return time.perf_counter() - t0


def events_of(model: Callable[[], object]) -> int:
    """SimPy events a bare model processes (counted in an untimed run, as `bench_engine.count_steps`)."""
    n = 0
    step = simpy.Environment.step

    def counting(self: simpy.Environment) -> None:
        nonlocal n
        n += 1
        step(self)

    simpy.Environment.step = counting  # type: ignore[method-assign]
    try:
        model()
    finally:
        simpy.Environment.step = step  # type: ignore[method-assign]
    return n


def profiled(spec: TrialSpec) -> tuple[Profile, TrialResult]:
    """The least-total of ``REPEATS`` cProfile runs of the trial (one run can catch a stall or a full
    garbage collection that lands on whichever small function allocated last)."""
    best: tuple[Profile, TrialResult] | None = None
    for _ in range(REPEATS):
        gc.collect()
        prof = cProfile.Profile()
        prof.enable()
        res = run_trial(spec, trial_rng(SEED, 0))
        prof.disable()
        p = Profile(pstats.Stats(prof))
        if best is None or p.total < best[0].total:
            best = (p, res)
    assert best is not None
    return best


def profile_trial(period: float, n_intr: int, top: int) -> dict[str, Any]:
    spec = paper_spec(period, n_intr)
    with jit.solver_path(True):
        p, res = profiled(spec)
        n = int(res.summary["n_arrived"])
        table = SolveTable()
        full = lookup = math.inf
        res_full = res_lookup = res
        with table.active(False):
            play(spec)  # records every solve of this trial
        with table.active(True):
            p_lookup, _ = profiled(spec)
        steps = count_steps(spec, SEED)
        floor = mix = minimal = math.inf
        # the engine's own mix per intruder: timeouts (the arrivals process's sleep and the defender's
        # watchdogs included) and interrupts
        timeouts = (p.calls(simpy_init(TIMEOUT_LINE)) + p.calls(engine_timer)) / n
        interrupts = (p.calls(simpy_init(INTERRUPTION_LINE)) + p.calls(engine_wakeup)) / n  # wake-ups
        life = PAPER_PARAMS.tsr_width / PAPER_PARAMS.speed_ratio
        mix_steps = events_of(lambda: event_mix_model(n, period, life, timeouts, interrupts))
        hits_before = table.hits  # the profiled lookup runs above hit the table too: not ablation runs
        for _ in range(ABLATION_REPEATS):  # interleaved: the machine's load drifts between runs
            dt, res_full = play(spec)
            full = min(full, dt)
            with table.active(True):
                dt, res_lookup = play(spec)
            lookup = min(lookup, dt)
            gc.collect()
            floor = min(floor, floor_model(n, period, steps, spec.horizon))
            mix = min(mix, event_mix_model(n, period, life, timeouts, interrupts))
            minimal = min(minimal, minimal_model(n, period, life))
        hits = table.hits - hits_before
        per_lookup = table.lookup_seconds()
        direct = table.solve_seconds(REPEATS)
    return {
        "T": period,
        "n": n,
        "profile": p,
        "profile_lookup": p_lookup,
        "cprofile_s": p.total,
        "full": full,
        "lookup": lookup,
        "floor": floor,
        "mix": mix,
        "minimal": minimal,
        "mix_steps": mix_steps,
        "steps": steps,
        "epochs": int(res.summary["epochs"]),
        "solves": int(res.summary["solves"]),
        "legs": p.calls(is_leg_init),
        "identical": same_summary(res_full, res_lookup) and same_summary(res, res_full),
        "misses": table.misses,
        "hits": hits,
        "lookup_each": per_lookup,
        "table_size": len(table.answers),
        "direct": direct,
        "top": p.top(top),
    }


def fig5_plan(horizon: float) -> Any:
    text = Path("scenarios/paper-fig5.yaml").read_text()
    full = "run: {horizon: 10000, trials: 100, seed: 2023}"
    if full not in text:
        raise RuntimeError(f"scenarios/paper-fig5.yaml: expected the line {full!r} to cut the sweep down")
    return parse_scenario(text.replace(full, f"run: {{horizon: {horizon}, trials: 1, seed: 2023}}"))


def sweep_once(horizon: float, folder: Path) -> tuple[float, float, Any]:
    """(wall seconds, the trials' own engine seconds, the trials table without its wall times)."""
    from tdsim.analysis import load

    t0 = time.perf_counter()
    execute(fig5_plan(horizon), folder, workers=1, progress=False)
    wall = time.perf_counter() - t0
    trials = load(folder, "trials")
    engine = float(trials["wall_seconds"].sum())
    trials = trials.drop(columns=["wall_seconds"]).sort_values(["cell", "trial"])
    return wall, engine, trials.reset_index(drop=True)


def profile_sweep(horizon: float) -> dict[str, Any]:
    table = SolveTable()
    full = lookup = math.inf
    with tempfile.TemporaryDirectory() as tmp, jit.solver_path(True):
        root = Path(tmp)
        with table.active(False):
            sweep_once(horizon, root / "record")
        prof = cProfile.Profile()
        prof.enable()
        execute(fig5_plan(horizon), root / "profiled", workers=1, progress=False)
        prof.disable()
        ref = trials_full = trials_lookup = None
        engine_full = engine_lookup = math.inf
        for k in range(REPEATS):
            dt, de, trials_full = sweep_once(horizon, root / f"full{k}")
            full, engine_full = min(full, dt), min(engine_full, de)
            with table.active(True):
                dt, de, trials_lookup = sweep_once(horizon, root / f"lookup{k}")
            lookup, engine_lookup = min(lookup, dt), min(engine_lookup, de)
            ref = trials_full if ref is None else ref
        assert trials_full is not None and trials_lookup is not None and ref is not None
        n = int(trials_full["n_arrived"].sum())
    return {
        "n": n,
        "full": full,
        "lookup": lookup,
        "engine_full": engine_full,
        "engine_lookup": engine_lookup,
        "profile": Profile(pstats.Stats(prof)),
        "identical": bool(trials_full.equals(trials_lookup) and ref.equals(trials_full)),
        "misses": table.misses,
        "solves": len(table.answers),
        "lookup_each": table.lookup_seconds(),
    }


def micro_seconds(fn: Callable[[], object], n: int = 20000) -> float:
    """Seconds per call of ``fn``, best of three loops of ``n``."""
    best = math.inf
    for _ in range(3):
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        best = min(best, (time.perf_counter() - t0) / n)
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="smaller sizes (under a minute)")
    ap.add_argument(
        "--clock",
        choices=("wall", "cpu"),
        default="wall",
        help="wall: time.perf_counter; cpu: this process's CPU time (time.process_time), for a loaded machine",
    )
    args = ap.parse_args()
    if args.clock == "cpu":
        # on a machine shared with other jobs the wall clock also counts the time they hold the core;
        # every timer here and in bench_engine, solve_table and the engine's wall_seconds reads
        # time.perf_counter at call time, so they all measure CPU time from here on
        time.perf_counter = time.process_time
    n_intr = 150 if args.quick else 1000
    horizon5 = 200.0 if args.quick else 2000.0
    top = 12

    print(f"warming the compiled kernels: {jit.warm():.2f} s")
    import tdsim.strategies.builtin  # noqa: F401  (the strategies' dataclasses, before renaming)

    rename_dataclass_code()
    play(paper_spec(2.0, 20))  # first calls (imports, caches) out of the measurements
    print(
        "tdsim engine profile, compiled path (paper parameters, periodic arrivals, earliest_breach,"
        f" {n_intr} intruders per trial, trial_rng({SEED}, 0); {args.clock} clock, best of {ABLATION_REPEATS})"
    )
    print(
        "NOTE: cProfile adds a fixed cost to every Python call and none to compiled code, so its shares"
        " overstate call-heavy Python (game loop, SimPy, helpers) against the kernels; section 2's"
        " uninstrumented ablation is the measurement."
    )
    leg = eng.Leg(0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0)
    t_leg = micro_seconds(lambda: eng.Leg(0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0))
    t_shift = micro_seconds(lambda: leg.shifted(2.0))
    t_tuple = micro_seconds(lambda: (0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, leg))
    print(
        f"   one Leg(...) {1e6 * t_leg:.2f} us, Leg.shifted {1e6 * t_shift:.2f} us, a 9-tuple built from"
        f" locals {1e6 * t_tuple:.3f} us (each with the lambda's call)"
    )
    results = [profile_trial(T, n_intr, top) for T in PERIODS]

    cats = CATEGORIES[:-1]  # no runner/io in run_trial
    print("\n1. cProfile self time by category, % (lib = builtins, numpy, stdlib as their own category)")
    print(f"   {'T':>4} {'us/intr':>8} {'cProf':>7}  " + header(cats))
    for r in results:
        print(
            f"   {r['T']:4.0f} {1e6 * r['full'] / r['n']:8.1f} {1e6 * r['cprofile_s'] / r['n']:7.1f}  "
            + row(r["profile"].shares(False), cats, 100)
        )
    print("   the same with builtins, numpy and stdlib charged to their callers' categories, %")
    for r in results:
        print(f"   {r['T']:4.0f} {'':8} {'':7}  " + row(r["profile"].shares(True), cats, 100))
    print("   us/intr: uninstrumented run; cProf: the self time cProfile measured, per intruder")
    print(
        "\n   per intruder: Leg objects built through the named tuple's __new__ (not those built in C from the"
        " solver's rows or by shifting a plan); SimPy events processed, of them timeouts, wake-ups (interrupts"
        " or `Wakeup`s), processes; epochs; solves"
    )
    print(
        f"   {'T':>4} {'Legs':>6} {'events':>7} {'timeout':>7} {'wakeup':>7} {'procs':>6} {'epochs':>7} {'solves':>7}"
    )
    for r in results:
        n, p = r["n"], r["profile"]
        print(
            f"   {r['T']:4.0f} {r['legs'] / n:6.1f} {r['steps'] / n:7.1f}"
            f" {(p.calls(simpy_init(TIMEOUT_LINE)) + p.calls(engine_timer)) / n:7.2f}"
            f" {(p.calls(simpy_init(INTERRUPTION_LINE)) + p.calls(engine_wakeup)) / n:7.2f}"
            f" {p.calls(simpy_init(PROCESS_LINE)) / n:6.2f}"
            f" {r['epochs'] / n:7.2f} {r['solves'] / n:7.2f}"
        )
    print(
        "\n   the trial's solves played again directly, uninstrumented, by answer (none: not capturable;"
        " first: the first-intruder rule, once per trial): calls and us per intruder, us per call"
    )
    kinds = ("none", "contact", "plan", "first")
    print(f"   {'T':>4} " + " ".join(f"{k:>15}" for k in kinds) + f" {'sum':>7}")
    for r in results:
        n, direct = r["n"], r["direct"]
        cells = []
        for k in kinds:
            c, sec = direct.get(k, (0, 0.0))
            cells.append(f"{c / n:5.2f} {1e6 * sec / n:5.1f} {1e6 * sec / max(c, 1):5.0f}" if c else f"{'-':>15}")
        total = sum(sec for _, sec in direct.values())
        print(f"   {r['T']:4.0f} " + " ".join(cells) + f" {1e6 * total / n:7.1f}")
    for r in results:
        if r["T"] not in (2.0, 14.0):
            continue
        print(f"\n   T = {r['T']:.0f}: the solver category's top functions (calls per intruder, % of the category)")
        for f, calls, share in r["profile"].in_category(SOLVER, 10):
            print(f"     {calls / r['n']:8.2f} calls {100 * share:5.1f}%  {short_name(f)}")
    for r in results:
        print(f"\n   T = {r['T']:.0f}: top {top} functions by self time (calls per intruder, % of self time)")
        for f, calls, share in r["top"]:
            print(
                f"     {calls / r['n']:8.1f} calls {100 * share:5.1f}%  [{category(f) or 'by caller'}] {short_name(f)}"
            )

    print("\n2. ablation, uninstrumented: every engagement solve answered from a table recorded on a first run")
    print(
        f"   {'T':>4} {'full':>8} {'lookup':>8} {'solver':>7} {'SimPy':>7} {'full/':>6} {'lookup/':>7}"
        f" {'zero/':>6}  identical  misses"
    )
    print(
        f"   {'':>4} {'us/intr':>8} {'us/intr':>8} {'share':>7} {'us/intr':>7} {'SimPy':>6} {'SimPy':>7} {'SimPy':>6}"
    )
    zero_us: dict[float, float] = {}
    for r in results:
        n = r["n"]
        full, lookup, floor = r["full"] / n, r["lookup"] / n, r["floor"] / n
        zero = lookup - r["lookup_each"] * r["hits"] / ABLATION_REPEATS / n  # the table's own cost taken out
        zero_us[r["T"]] = zero
        print(
            f"   {r['T']:4.0f} {1e6 * full:8.1f} {1e6 * lookup:8.1f} {100 * (1 - lookup / full):6.1f}%"
            f" {1e6 * floor:7.2f} {full / floor:6.1f} {lookup / floor:7.1f} {zero / floor:6.1f}"
            f"  {r['identical']!s:>9}  {r['misses']}"
        )
    per_event = ", ".join(f"{1e9 * r['floor'] / r['steps']:.0f} at T = {r['T']:.0f}" for r in results)
    print(
        "   solver share = 1 - lookup/full; zero/SimPy: the lookup run less the table's own lookups"
        f" ({1e6 * results[0]['lookup_each']:.2f} us each): the engine's cost with free solves, against"
        " bare SimPy with the same events (its own cost per event, ns:"
        f" {per_event})."
    )
    print(
        "\n   the engine's us per intruder by category: solver measured (full - zero); the rest is the zero-solve"
        " run apportioned by its own cProfile shares (lib charged to callers): an estimate; direct: the trial's"
        " solves played again alone (a check on the solver column)"
    )
    rest = (LEGS, CONTACTS, LOOP, DECISIONS, RECORDER, SIMPY)
    print(f"   {'T':>4} {'solver':>6} {'direct':>6} " + header(rest) + "  lookups  total")
    for r in results:
        n, zero = r["n"], zero_us[r["T"]]
        sh = r["profile_lookup"].shares(True)
        other = sum(sh[c] for c in rest)  # the table's own lookups (solver category) left out
        scaled = {c: zero * sh[c] / other for c in rest}
        solver = r["full"] / n - zero
        lookups = r["lookup"] / n - zero
        direct = sum(sec for _, sec in r["direct"].values()) / n
        print(
            f"   {r['T']:4.0f} {1e6 * solver:6.1f} {1e6 * direct:6.1f} "
            + row(scaled, rest, 1e6)
            + f"  {1e6 * lookups:7.1f}"
            f"  {1e6 * r['full'] / n:5.1f}"
        )
    print(
        "\n   the engine's SimPy cost against a bare SimPy model with its event mix (processes, timeouts and"
        " interrupts per intruder as counted above, no geometry), us per intruder:"
    )
    print(f"   {'T':>4} {'SimPy (est.)':>12} {'mix model':>9} {'floor':>6}  events per intruder: engine, mix model")
    for r in results:
        n = r["n"]
        sh = r["profile_lookup"].shares(True)
        other = sum(sh[c] for c in rest)
        print(
            f"   {r['T']:4.0f} {1e6 * zero_us[r['T']] * sh[SIMPY] / other:12.1f} {1e6 * r['mix'] / n:9.1f}"
            f" {1e6 * r['floor'] / n:6.1f}  {r['steps'] / n:.2f}, {r['mix_steps'] / n:.2f}"
        )
    print(
        "   free solves against the mix model (the engine's Python around its events): "
        + ", ".join(f"{zero_us[r['T']] * r['n'] / r['mix']:.1f}x at T = {r['T']:.0f}" for r in results)
    )
    print(
        "\n   the engine against the minimal SimPy model (an arrivals process and one process per intruder"
        " with one timeout), us per intruder:"
    )
    print(f"   {'T':>4} {'full':>8} {'minimal':>8} {'full/min':>8} {'full/SimPy':>10}")
    for r in results:
        n = r["n"]
        print(
            f"   {r['T']:4.0f} {1e6 * r['full'] / n:8.1f} {1e6 * r['minimal'] / n:8.2f}"
            f" {r['full'] / r['minimal']:8.1f} {r['full'] / r['floor']:10.1f}"
        )
    r2 = next(r for r in results if r["T"] == 2.0)
    n2 = r2["n"]
    budget = 6 * r2["floor"] / n2
    print(
        f"   target at T = 2: 6x bare SimPy = {1e6 * budget:.1f} us per intruder; full {1e6 * r2['full'] / n2:.1f} us"
        f" ({r2['full'] / r2['floor']:.1f}x), free solves {1e6 * zero_us[2.0]:.1f} us"
        f" ({zero_us[2.0] * n2 / r2['floor']:.1f}x):"
        f" faster solves alone {'can' if zero_us[2.0] <= budget else 'CANNOT'} reach 6x; with free solves"
        f" {1e6 * (zero_us[2.0] - budget):.1f} us per intruder of the rest must still go"
        f" ({100 * (1 - budget / zero_us[2.0]):.0f}% of it)"
    )

    print(f"\n3. reduced Fig. 5 sweep (75 cells x 1 trial x horizon {horizon5:.0f}, lockstep, 1 in-process worker)")
    sw = profile_sweep(horizon5)
    ratio = sw["lookup"] / sw["full"]
    eratio = sw["engine_lookup"] / sw["engine_full"]
    print(
        f"   wall: full {sw['full']:.2f} s, solves looked up {sw['lookup']:.2f} s for {sw['n']:,} cell-intruders"
        f" ({1e6 * sw['full'] / sw['n']:.1f} / {1e6 * sw['lookup'] / sw['n']:.1f} us each): solver share"
        f" {100 * (1 - ratio):.1f}%"
    )
    print(
        f"   the trials' own engine time (wall_seconds): full {sw['engine_full']:.2f} s, looked up"
        f" {sw['engine_lookup']:.2f} s: solver share {100 * (1 - eratio):.1f}% of the engine; runner and files"
        f" {100 * (1 - sw['engine_full'] / sw['full']):.0f}% of the wall time at this size"
    )
    print(f"   {sw['solves']:,} distinct solves; trials tables identical: {sw['identical']}; misses {sw['misses']}")
    print(
        f"   extrapolated to the full sweep ({FIG5_SECONDS / 60:.1f} min on 2 workers, assuming its runner and file"
        f" share is negligible at 100 trials x 1e4): free solves {eratio * FIG5_SECONDS / 60:.1f} min against the"
        f" {FIG5_TARGET / 60:.0f}-minute target, which needs {FIG5_SECONDS / FIG5_TARGET:.2f}x on the whole sweep"
    )
    print("   cProfile self time by category, % (lib as its own category / charged to callers):")
    print("         " + header(CATEGORIES))
    print("   own   " + row(sw["profile"].shares(False), CATEGORIES, 100))
    print("   chrgd " + row(sw["profile"].shares(True), CATEGORIES, 100))
    print(f"   top {top} functions of the sweep by self time (calls per cell-intruder, % of self time):")
    for f, calls, share in sw["profile"].top(top):
        print(f"     {calls / sw['n']:8.2f} calls {100 * share:5.1f}%  [{category(f) or 'by caller'}] {short_name(f)}")


if __name__ == "__main__":
    main()
