"""The sequential-arrivals paper's Fig. 5: simulated percentage captured against eq. 13 and eq. 14.

Plays `scenarios/sequential-fig5.yaml` (r_T = 5, rho_A = 1, rho_T = 10, nu = 0.8; Earliest Breach
with the idle run to the centre; both planners, the same trials) and prints, for N = 5, 20, 50,
200, the mean percentage of the first N intruders captured with its 95% normal interval over
trials, next to eq. 13. The first N intruders of a 200-intruder trial are the N-intruder trial
(the angles are drawn up front and a game never looks ahead; tests/test_sequential_process.py
checks this). Then the planners' paired difference and what differs between them.

    PYTHONPATH=. python benchmarks/sequential_fig5.py [--trials 100]     (about a minute)
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from tdsim.engine import run_trial
from tdsim.io.runner import cell_spec, trial_rng
from tdsim.io.scenario import load_scenario
from tdsim.model import sequential as seq

COUNTS = (5, 20, 50, 200)


def _ci(x: np.ndarray) -> tuple[float, float]:
    return float(x.mean()), 1.96 * float(x.std(ddof=1)) / math.sqrt(len(x))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=100)
    args = ap.parse_args()
    plan = load_scenario("scenarios/sequential-fig5.yaml")
    sc = plan.scenario
    params = plan.cells[0].params
    p = seq.capture_probability(params)
    print(
        f"p* = theta_max/pi = {p:.6f} (theta_max = {p * math.pi:.6f}); assumption: {seq.sequential_assumption(params)}"
    )
    captured: dict[str, np.ndarray] = {}
    for cell in plan.cells:
        planner = cell.options.planner
        t0 = time.perf_counter()
        rows, escapes, deviations, thetas = [], 0, 0, []
        for i in range(args.trials):
            res = run_trial(cell_spec(cell, sc.name, i, sc.run.horizon), trial_rng(sc.run.seed, i))
            out = list(res.tables["intruders"]["outcome"])
            rows.append([o == "captured" for o in out])
            escapes += out.count("escaped")
            deviations += int(res.summary["plan_deviations"])
            thetas.append(list(res.tables["intruders"]["theta_arrival"]))
        captured[planner] = np.array(rows, dtype=float)
        print(
            f"\nplanner {planner}: {args.trials} trials in {time.perf_counter() - t0:.1f} s; "
            f"escapes {escapes}, plan deviations {deviations} (of {args.trials * 200} intruders)"
        )
        print("   N   simulated % (95% CI)   eq. 13 %   difference")
        for n in COUNTS:
            m, h = _ci(100 * captured[planner][:, :n].mean(axis=1))
            e = seq.expected_percentage(p, n)
            print(f"{n:4d}   {m:8.2f} ± {h:5.2f}        {e:7.2f}    {m - e:+6.2f}")
        # the chain's per-game capture probability from the capture circle, estimated directly
        c = captured[planner]
        after_capture = c[:, 1:][c[:, :-1] == 1]
        after_breach = c[:, 1:][c[:, :-1] == 0]
        print(
            f"   P(capture | previous captured) = {after_capture.mean():.4f} (p* = {p:.4f}, "
            f"n = {after_capture.size}); P(capture | previous breached or escaped) = {after_breach.mean():.4f}"
        )
    print(f"\neq. 14 (N = inf): {seq.expected_percentage_infinite(p):.2f} %")
    if {"safe", "eq8"} <= captured.keys():
        d = 100 * (captured["safe"].mean(axis=1) - captured["eq8"].mean(axis=1))
        m, h = _ci(d)
        print(f"safe - eq8, paired by trial, N = 200: {m:+.2f} ± {h:.2f} percentage points")


if __name__ == "__main__":
    main()
