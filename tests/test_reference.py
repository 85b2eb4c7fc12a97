"""The time-stepped reference reproduces the event engine on simple arrival sequences."""

from __future__ import annotations

import numpy as np
import pytest

from tdsim.arrivals import PeriodicArrivals
from tdsim.engine import TrialSpec, run_trial
from tdsim.params import PAPER_PARAMS
from tdsim.reference import run_reference
from tdsim.runner import trial_rng
from tdsim.strategies import make_strategy


def _outcomes(res) -> dict[int, tuple[str, float]]:  # type: ignore[no-untyped-def]
    it = res.tables["intruders"]
    return {i: (o, t) for i, o, t in zip(it["intruder"], it["outcome"], it["t_end"], strict=True)}


@pytest.mark.parametrize("seed", [0, 1])
def test_long_period_same_outcomes_and_first_order_times(seed: int) -> None:
    spec = TrialSpec(PAPER_PARAMS, PeriodicArrivals(20.0), make_strategy("earliest_breach"), 100.0)
    ev = _outcomes(run_trial(spec, trial_rng(seed, 0)))
    for dt in (0.02, 0.01, 0.005):
        rv = _outcomes(run_reference(spec, trial_rng(seed, 0), dt))
        assert [ev[i][0] for i in sorted(ev)] == [rv[i][0] for i in sorted(rv)]
        err = max(abs(ev[i][1] - rv[i][1]) for i in ev if ev[i][0] != "active")
        # first order: a contact detected up to one step late shifts the whole chase by O(dt);
        # the constant (up to ~6 at dt = 0.005 on these seeds) depends on the step phase
        assert err <= 10 * dt, (dt, err)


def test_bad_dt() -> None:
    spec = TrialSpec(PAPER_PARAMS, PeriodicArrivals(20.0), make_strategy("earliest_breach"), 10.0)
    with pytest.raises(ValueError, match="dt=0"):
        run_reference(spec, np.random.default_rng(0), 0.0)
