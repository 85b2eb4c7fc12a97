"""Measurements of the periodic paper's hypotheses and of the breach run.

* `capture_time_table`: Fig. 5 at T = 11..15 with ``capture_time: printed`` against the exact
  capture time (the claim "every intruder is captured from T = 13");
* `breach_run_table`: what the rational breach run (the default) changes against the run to
  r_T u(theta_C) (fates, breach-game durations, late breaches, paired capture fractions);
* `omega_cap_counts`: Omega_cap as Eq. (7)'s interval against the solvers, with its figure.

The periodic paper's game (r_T = 4, rho_A = 1, rho_T = 5, nu = 0.75), Earliest Breach, default
options otherwise; trial i of every option meets the same arrivals (``trial_specs.trial_rng(seed, i)``),
so the options' differences are paired.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from tdsim.analysis.summaries import sample_half_width
from tdsim.engine import EngineOptions, TrialSpec, run_trial
from tdsim.io.trial_specs import trial_rng
from tdsim.model.arrivals import PeriodicArrivals
from tdsim.model.params import PAPER_PARAMS
from tdsim.strategies import make_strategy

SEED = 2023
CAPTURE_TIME_PERIODS = (11.0, 12.0, 13.0, 14.0, 15.0)
BREACH_RUN_PERIODS = (2.0, 6.0, 13.0)


def _trial(period: float, horizon: float, i: int, **options: Any) -> Any:
    spec = TrialSpec(
        PAPER_PARAMS, PeriodicArrivals(period), make_strategy("earliest_breach"), horizon, EngineOptions(**options)
    )
    return run_trial(spec, trial_rng(SEED, i))


def capture_time_table(
    trials: int = 100, horizon: float = 1e4, periods: Sequence[float] = CAPTURE_TIME_PERIODS
) -> pd.DataFrame:
    """One row per period and capture_time option: mean capture fraction, 95% interval, fates."""
    rows = []
    for period in periods:
        for option in ("exact", "printed"):
            fr, breached, escaped, active = [], 0, 0, 0
            for i in range(trials):
                res = _trial(period, horizon, i, capture_time=option)
                fr.append(res.summary["capture_fraction"])
                breached += int(res.summary["n_breached"])
                escaped += int(res.summary["n_escaped"])
                active += int(res.summary.get("n_active", 0))
            x = np.array(fr, dtype=float)
            rows.append(
                {
                    "period": period,
                    "capture_time": option,
                    "trials": trials,
                    "horizon": horizon,
                    "capture_fraction": float(x.mean()),
                    "ci95": sample_half_width(x),
                    "breached": breached,
                    "escaped": escaped,
                    "active_at_horizon": active,
                }
            )
    return pd.DataFrame(rows)


def breach_run_table(
    trials: int = 100, horizon: float = 1e4, periods: Sequence[float] = BREACH_RUN_PERIODS
) -> pd.DataFrame:
    """One row per period and breach run: fates, breach games, late breaches, capture fraction.

    A breach is late when it comes more than 1e-9 after rho_T/nu from the arrival (the intruder's
    unopposed radial run); ``contact_breaches`` end before it (the contact let it run). The
    rational rows carry the paired difference of the capture fraction against apollonius_center.
    """
    rows = []
    breach_time = PAPER_PARAMS.breach_time
    for period in periods:
        fractions: dict[str, np.ndarray] = {}
        for run in ("apollonius_center", "rational"):
            counts = {"captured": 0, "breached": 0, "escaped": 0}
            durations: list[float] = []
            early = 0
            late: list[float] = []
            fr = []
            for i in range(trials):
                it = (res := _trial(period, horizon, i, breach_run=run)).tables["intruders"]
                for o, a, e in zip(it["outcome"], it["t_arrival"], it["t_end"], strict=True):
                    if o in counts:
                        counts[o] += 1
                    if o == "breached":
                        durations.append(e - a)
                        early += e - a < breach_time - 1e-9
                        if e - a > breach_time + 1e-9:
                            late.append(e - a - breach_time)
                fr.append(res.summary["capture_fraction"])
            fractions[run] = np.array(fr, dtype=float)
            row: dict[str, Any] = {
                "period": period,
                "breach_run": run,
                "trials": trials,
                "horizon": horizon,
                **counts,
                "contact_breaches": early,
                "late_breaches": len(late),
                "late_mean": float(np.mean(late)) if late else 0.0,
                "late_max": float(max(late)) if late else 0.0,
                "mean_breach_game": float(np.mean(durations)) if durations else math.nan,
                "capture_fraction": float(fractions[run].mean()),
            }
            if run == "rational":
                d = fractions["rational"] - fractions["apollonius_center"]
                row.update(
                    paired_difference=float(d.mean()),
                    paired_ci95=sample_half_width(d),
                    differing_trials=int((d != 0).sum()),
                )
            rows.append(row)
    return pd.DataFrame(rows)


def omega_cap_counts(dest: str | Path, n_radii: int = 40, n_angles: int = 90) -> tuple[list[Path], pd.DataFrame]:
    """The Omega_cap disagreement figure (`viz.capturable`) and its counts, one row per defender radius."""
    from tdsim.viz.capturable import fig_capturable_disagreement

    paths, counts = fig_capturable_disagreement(PAPER_PARAMS, dest, n_radii, n_angles)
    return paths, pd.DataFrame([{"defender_at": name, **c} for name, c in counts.items()])
