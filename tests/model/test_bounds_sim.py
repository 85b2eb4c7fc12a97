"""The decisive property of section V: the bound never exceeds the simulated capture fraction.

On the paper's parameters, for every period T = 1..15, Lemma 1's c_inf (both readings
of the arc probability) must not exceed the Earliest Breach capture fraction simulated
by the engine over long horizons, within the upper end of its 95% interval.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from tdsim.engine import TrialSpec, run_trial
from tdsim.io.trial_specs import trial_rng
from tdsim.model.arrivals import PeriodicArrivals
from tdsim.model.bounds import capture_fraction_lower_bound
from tdsim.model.params import PAPER_PARAMS
from tdsim.strategies import make_strategy

HORIZON = 3000.0
TRIALS = 3


def _simulated(period: float) -> tuple[float, float]:
    strat = make_strategy("earliest_breach")
    cf = []
    for i in range(TRIALS):
        spec = TrialSpec(PAPER_PARAMS, PeriodicArrivals(period), strat, HORIZON)
        cf.append(run_trial(spec, trial_rng(7, i)).summary["capture_fraction"])
    arr = np.array(cf)
    half = 1.96 * arr.std(ddof=1) / math.sqrt(TRIALS) if TRIALS > 1 else 0.0
    return float(arr.mean()), float(half)


@pytest.mark.parametrize("period", [float(t) for t in range(1, 16)])
def test_bound_below_simulated_earliest_breach(period: float) -> None:
    mean, half = _simulated(period)
    for reading in ("full", "literal"):
        bound = capture_fraction_lower_bound(PAPER_PARAMS, period, reading=reading)
        assert 0.0 <= bound <= 1.0
        assert bound <= mean + half, f"T={period}: bound {bound:.4f} ({reading}) > simulated {mean:.4f} ± {half:.4f}"
