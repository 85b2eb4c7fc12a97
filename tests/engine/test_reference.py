"""The time-stepped reference reproduces the event engine on simple arrival sequences."""

from __future__ import annotations

import numpy as np
import pytest

from tdsim.engine import TrialSpec, run_trial
from tdsim.io.trial_specs import trial_rng
from tdsim.model.arrivals import PeriodicArrivals
from tdsim.model.params import PAPER_PARAMS
from tdsim.reference import run_reference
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


def test_order_of_convergence_is_one() -> None:
    """Event times converge to the engine's at first order in dt.

    A single event's error depends on the step phase (a contact is detected between 0 and 1
    step late, and the chase that follows inherits it), so the order is fitted over nine
    steps spanning two decades, pooling every ended intruder of three trials: measured 1.00
    (mean error, 1.6-2.9 dt) and 0.99 (max error, 3.3-5.4 dt). A half-order scheme (errors
    ~ sqrt(dt)) would fit 0.5, a missed event would break the outcome check first.
    """
    spec = TrialSpec(PAPER_PARAMS, PeriodicArrivals(20.0), make_strategy("earliest_breach"), 100.0)
    seeds = (0, 1, 2)
    exact = {s: _outcomes(run_trial(spec, trial_rng(s, 0))) for s in seeds}
    dts = np.logspace(-1, -3, 9)
    mean_err, max_err = [], []
    for dt in dts:
        errs = []
        for s in seeds:
            ev, rv = exact[s], _outcomes(run_reference(spec, trial_rng(s, 0), float(dt)))
            assert {i: o for i, (o, _) in ev.items()} == {i: o for i, (o, _) in rv.items()}, dt
            errs += [abs(ev[i][1] - rv[i][1]) for i in ev if ev[i][0] != "active"]
        mean_err.append(float(np.mean(errs)))
        max_err.append(float(np.max(errs)))
        assert mean_err[-1] <= 4.0 * dt
    order_mean = float(np.polyfit(np.log(dts), np.log(mean_err), 1)[0])
    order_max = float(np.polyfit(np.log(dts), np.log(max_err), 1)[0])
    assert 0.85 <= order_mean <= 1.15, order_mean
    assert 0.85 <= order_max <= 1.15, order_max


@pytest.mark.parametrize("seed", [0, 1])
def test_captures_in_the_same_order(seed: int) -> None:
    """The same intruders are captured, in the same order (T = 4: several engagements overlap)."""
    spec = TrialSpec(PAPER_PARAMS, PeriodicArrivals(4.0), make_strategy("earliest_breach"), 60.0)
    ev = _outcomes(run_trial(spec, trial_rng(seed, 0)))
    rv = _outcomes(run_reference(spec, trial_rng(seed, 0), 0.005))

    def order(o: dict[int, tuple[str, float]]) -> list[int]:
        return sorted((i for i in o if o[i][0] == "captured"), key=lambda i: o[i][1])

    assert order(ev) and order(ev) == order(rv)
