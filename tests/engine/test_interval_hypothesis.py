"""`defender: {capturable_set: interval}`: Omega_cap as Eq. (7)'s interval as well as the planner (a
hypothesis for the orderings of the paper's Figs. 4-5); the default (solver) is unchanged."""

from __future__ import annotations

import numpy as np
import pytest

from tdsim.engine import DecisionContext, EngineOptions, TrialSpec, run_trial
from tdsim.engine.game import INTERVAL_SAMPLES
from tdsim.io.scenario import load_scenario
from tdsim.model import engagement as eng
from tdsim.model import geometry as geo
from tdsim.model.arrivals import PeriodicArrivals
from tdsim.model.params import PAPER_PARAMS
from tdsim.strategies import make_strategy

P = PAPER_PARAMS


class Spy:
    """Earliest Breach that records, for every candidate of every epoch, what the game calls capturable."""

    name = "spy"

    def __init__(self) -> None:
        self.inner = make_strategy("earliest_breach")
        self.seen: list[tuple[tuple[float, float], tuple[float, float], bool]] = []

    def choose(self, ctx: DecisionContext) -> int | None:
        for c in ctx.candidates:
            self.seen.append((ctx.defender, c.position, ctx.capturable(c.id)))
        return self.inner.choose(ctx)


@pytest.mark.parametrize("option", ["solver", "interval"])
def test_capturable_is_the_planner_and_with_interval_also_eq7(option: str) -> None:
    spy = Spy()
    spec = TrialSpec(P, PeriodicArrivals(1.0), spy, 30.0, EngineOptions(capturable_set=option))  # type: ignore[arg-type]
    run_trial(spec, np.random.default_rng(8))
    assert len(spy.seen) > 20
    for xd, xa, capturable in spy.seen:
        solver = eng.earliest_engagement(P, xd, xa) is not None
        expected = solver and geo.is_capturable(P, xd, xa, INTERVAL_SAMPLES) if option == "interval" else solver
        assert capturable == expected, (xd, xa)


def test_the_option_is_validated_and_enters_the_cell_key(tmp_path) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(ValueError, match="capturable_set='eq7'"):
        EngineOptions(capturable_set="eq7")  # type: ignore[arg-type]
    assert EngineOptions().capturable_set == "solver"
    text = "name: x\ngame: {target_radius: 4, sensing_radius: 1, tsr_width: 5, speed_ratio: 0.75}\n"
    text += "arrivals: {process: periodic, period: 2}\ndefender: {strategy: earliest_breach%s}\n"
    keys = []
    for extra in ("", ", capturable_set: solver", ", capturable_set: interval"):
        path = tmp_path / "s.yaml"
        path.write_text(text % extra)
        plan = load_scenario(path)
        keys.append(plan.cells[0].key)
        assert plan.cells[0].options.capturable_set == (extra.split(": ")[-1] if extra else "solver")
    assert keys[0] == keys[1] != keys[2]
