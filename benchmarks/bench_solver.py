"""Benchmark: the exact engagement solvers against the paper's exhaustive grid search.

The paper solves Eq. (8) "numerically via exhaustive search": here that is a uniform grid
over the delay tau on the engagement surface (for each tau, Eq. (4) gives theta_e on both
branches) with the straight-reach test |x_A(tau) + rho_A u(theta_e) - x_D| <= tau; the answer
is the first feasible grid tau. Parametrising the surface by tau is the most favourable grid
for this comparison (one dimension, every sample on the surface, vectorised numpy; a 2-D
(tau, theta_e) grid with a surface tolerance costs far more). The grid step is chosen as the
coarsest of a halving ladder whose worst error over all configurations, measured against the
exact Eq. (8) solver, is <= 1e-4.

Configurations: 200 on PAPER_PARAMS, the defender on the capture circle (the paper's state
after every capture) at a uniform angle, the intruder at a uniform angle and a uniform radius
in [surface range low end, spawn radius], kept when Eq. (8) has a solution and the defender is
outside the sensing disc. Seeded; run ``python benchmarks/bench_solver.py``.
"""

from __future__ import annotations

import math
import statistics
import sys
import time
from collections.abc import Callable

import numpy as np

from tdsim.model import engagement as eng
from tdsim.model.params import PAPER_PARAMS, GameParams

P = PAPER_PARAMS
N_CONFIGS = 200
SEED = 20240611
TARGET_ACCURACY = 1e-4
TARGET_SPEEDUP = 50.0

Point = tuple[float, float]


def configurations(p: GameParams, n: int, seed: int) -> list[tuple[Point, Point]]:
    rng = np.random.default_rng(seed)
    lo, _ = p.surface_radial_range
    out: list[tuple[Point, Point]] = []
    while len(out) < n:
        th_d, th_a = rng.uniform(-math.pi, math.pi, 2)
        r_a = rng.uniform(lo, p.spawn_radius)
        xd = (p.capture_radius * math.cos(th_d), p.capture_radius * math.sin(th_d))
        xa = (r_a * math.cos(th_a), r_a * math.sin(th_a))
        if math.dist(xd, xa) <= p.sensing_radius:
            continue
        if eng.eq8_engagement(p, xd, xa) is not None:
            out.append((xd, xa))
    return out


def grid_eq8(p: GameParams, xd: Point, xa: Point, h: float) -> float | None:
    """First feasible tau of Eq. (8) on the uniform grid 0, h, 2h, ... (the paper's search)."""
    a, nu = p.sensing_radius, p.speed_ratio
    al = 1.0 / (1.0 - nu * nu)
    ga, be = nu * al, nu * nu * al
    r_a = math.hypot(*xa)
    lo, _ = p.surface_radial_range
    tau_max = (r_a - lo) / nu
    if tau_max < 0.0:
        return None
    tau = np.arange(0.0, tau_max + 0.5 * h, h)
    r = r_a - nu * tau
    s2 = ((p.target_radius + ga * a) ** 2 - (r - be * a) ** 2) / (4.0 * be * a * r)
    ok = (s2 >= 0.0) & (s2 <= 1.0)
    phi = 2.0 * np.arcsin(np.sqrt(np.clip(s2, 0.0, 1.0)))
    th_a = math.atan2(xa[1], xa[0])
    c, s = math.cos(th_a), math.sin(th_a)
    best = math.inf
    for branch in (1.0, -1.0):
        th = th_a + branch * phi
        ex = r * c + a * np.cos(th) - xd[0]
        ey = r * s + a * np.sin(th) - xd[1]
        feas = np.flatnonzero(ok & (ex * ex + ey * ey <= tau * tau))
        if feas.size:
            best = min(best, float(tau[feas[0]]))
    return None if best == math.inf else best


def median_time(fn: Callable[[Point, Point], object], cfgs: list[tuple[Point, Point]], repeats: int = 3) -> float:
    """Median over configurations of the best of ``repeats`` timings of one solve."""
    per = []
    for xd, xa in cfgs:
        best = math.inf
        for _ in range(repeats):
            t0 = time.perf_counter()
            fn(xd, xa)
            best = min(best, time.perf_counter() - t0)
        per.append(best)
    return statistics.median(per)


def main() -> int:
    t_start = time.perf_counter()
    cfgs = configurations(P, N_CONFIGS, SEED)
    exact8 = [eng.eq8_engagement(P, xd, xa) for xd, xa in cfgs]
    tau8 = np.array([e.tau for e in exact8])  # type: ignore[union-attr]

    # grid fine enough for TARGET_ACCURACY, measured against the exact Eq. (8) solution
    h = 8.0 * TARGET_ACCURACY
    ladder = []
    while True:
        taus = [grid_eq8(P, xd, xa, h) for xd, xa in cfgs]
        err = max(math.inf if t is None else abs(t - t8) for t, t8 in zip(taus, tau8, strict=True))
        ladder.append((h, err))
        if err <= TARGET_ACCURACY:
            break
        h *= 0.5
    grid_err = err
    grid_lead = min(t - t8 for t, t8 in zip(taus, tau8, strict=True))  # type: ignore[operator]

    t_eq8 = median_time(lambda xd, xa: eng.eq8_engagement(P, xd, xa), cfgs)
    t_safe = median_time(lambda xd, xa: eng.earliest_engagement(P, xd, xa), cfgs)
    t_grid = median_time(lambda xd, xa: grid_eq8(P, xd, xa, h), cfgs)

    safe = [eng.earliest_engagement(P, xd, xa, with_infimum=True) for xd, xa in cfgs]
    unsafe_share = float(np.mean([not e.sensing_safe for e in exact8]))  # type: ignore[union-attr]
    missing = sum(e is None for e in safe)
    gaps = np.array([e.tau - e.tau_infimum for e in safe if e is not None])
    delay = np.array([e.tau - t for e, t in zip(safe, tau8, strict=True) if e is not None])

    print("tdsim engagement solver benchmark")
    print(f"  params: {P.as_dict()}")
    print(
        f"  configurations: {len(cfgs)} (defender on the capture circle r={P.capture_radius:.6g},"
        f" intruder radius uniform in [{P.surface_radial_range[0]:.6g}, {P.spawn_radius:.6g}]),"
        f" seed {SEED}"
    )
    print(
        "  grid ladder (step -> max |tau_grid - tau_eq8|): " + ", ".join(f"{hh:.2e} -> {ee:.2e}" for hh, ee in ladder)
    )
    tau_max = max((math.hypot(*xa) - P.surface_radial_range[0]) / P.speed_ratio for _, xa in cfgs)
    print(
        f"  grid: uniform tau step {h:.3e} on both surface branches"
        f" (up to {tau_max / h + 1:.0f} tau samples per branch)"
    )
    print(
        f"  accuracy: max |tau_grid - tau_exact| = {grid_err:.3e}"
        f" (target <= {TARGET_ACCURACY:.0e});"
        f" min(tau_grid - tau_exact) = {grid_lead:.3e} (>= 0: the exact solver is never later)"
    )
    print("  median time per solve:")
    print(f"    eq8_engagement (exact)            {t_eq8 * 1e3:9.3f} ms")
    print(f"    earliest_engagement (safe, exact) {t_safe * 1e3:9.3f} ms")
    print(f"    grid search (Eq. 8, step {h:.1e}) {t_grid * 1e3:9.3f} ms")
    r8, rs = t_grid / t_eq8, t_grid / t_safe
    print("  speed ratio grid/exact:")
    for name, ratio in (("eq8: ", r8), ("safe:", rs)):
        verdict = "MET" if ratio >= TARGET_SPEEDUP else "NOT MET"
        print(f"    {name} {ratio:8.2f}x   target >= {TARGET_SPEEDUP:.0f}x: {verdict}")
    print(
        f"  Eq. (8) plans that cross the sensing disc (sensing_safe False): {unsafe_share:.3f}"
        f" ({round(unsafe_share * len(cfgs))}/{len(cfgs)})"
    )
    print(f"  configurations with an Eq. (8) but no sensing-safe engagement: {missing}")
    print(f"  safe tau - Eq. (8) tau: max {delay.max():.3e}, median {np.median(delay):.3e}")
    print(
        f"  gap tau - tau_infimum: max {gaps.max():.3e}, median {np.median(gaps):.3e},"
        f" share > 1e-9: {np.mean(gaps > 1e-9):.3f}"
    )
    print(f"  total benchmark time {time.perf_counter() - t_start:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
