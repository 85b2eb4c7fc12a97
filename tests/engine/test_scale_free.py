"""Results that do not depend on units or on the clock's reading: scaling every length and time by
10^k, or shifting a trial late into a long run, leaves every intruder's fate unchanged; one defender
at T >= 14.857 captures everyone at any accepted horizon."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from tdsim.engine import EngineOptions, TeamSpec, TrialSpec, run_trial
from tdsim.io.trial_specs import trial_rng
from tdsim.model.arrivals import Arrival, ArrivalProcess, PeriodicArrivals
from tdsim.model.numeric_limits import max_horizon
from tdsim.model.params import PAPER_PARAMS, GameParams
from tdsim.strategies import make_strategy

FAST = settings(max_examples=12, deadline=None, derandomize=True)


@dataclass(frozen=True)
class Shifted:
    """A base process's schedule, every arrival ``offset`` later (the trial starts at 0 regardless)."""

    base: ArrivalProcess
    offset: float

    def schedule(self, horizon: float, rng: np.random.Generator) -> list[Arrival]:
        return [replace(a, t=a.t + self.offset) for a in self.base.schedule(horizon - self.offset, rng)]


def fates(
    params: GameParams, arrivals: ArrivalProcess, horizon: float, seed: int, weight: float, speed: float = 1.0
) -> list[tuple[str, int]]:
    spec = TrialSpec(
        params, arrivals, make_strategy("weighted_distance", weight), horizon, EngineOptions(),
        team=TeamSpec(speeds=(speed,)),
    )  # fmt: skip
    intr = run_trial(spec, trial_rng(seed, 0)).tables["intruders"]
    return list(zip(intr["outcome"], intr["captured_by"], strict=True))


def scaled(p: GameParams, s: float) -> GameParams:
    return GameParams(p.target_radius * s, p.sensing_radius * s, p.tsr_width * s, p.speed_ratio)


@FAST
@given(
    k=st.integers(-25, 25),
    seed=st.integers(0, 2**31),
    weight=st.sampled_from([0.0, 0.25, 0.75]),
    period=st.sampled_from([1.0, 2.0, 5.0]),
)
def test_fates_do_not_depend_on_units(k: int, seed: int, weight: float, period: float) -> None:
    base = fates(PAPER_PARAMS, PeriodicArrivals(period), 200.0, seed, weight)
    s = 10.0**k
    assert fates(scaled(PAPER_PARAMS, s), PeriodicArrivals(period * s), 200.0 * s, seed, weight) == base


@FAST
@given(
    offset=st.floats(1e3, max_horizon(PAPER_PARAMS.spawn_radius, 1.0, 1.0) - 100.0),
    seed=st.integers(0, 2**31),
    weight=st.sampled_from([0.0, 0.25, 0.75]),
)
def test_fates_do_not_depend_on_the_clock(offset: float, seed: int, weight: float) -> None:
    early = fates(PAPER_PARAMS, Shifted(PeriodicArrivals(2.0), 0.0), 60.0, seed, weight)
    assert fates(PAPER_PARAMS, Shifted(PeriodicArrivals(2.0), offset), offset + 60.0, seed, weight) == early


@settings(max_examples=6, deadline=None, derandomize=True)
@given(period=st.floats(14.857, 1e5), seed=st.integers(0, 2**31))
def test_one_defender_at_long_periods_captures_everyone_late(period: float, seed: int) -> None:
    """The guarantee holds to the last arrival of the longest accepted horizon (the 100 arrivals
    before it: the run up to there has nothing to decide)."""
    limit = max_horizon(PAPER_PARAMS.spawn_radius, 1.0, 1.0)
    start = np.floor((limit - 100 * period) / period) * period
    out = fates(PAPER_PARAMS, Shifted(PeriodicArrivals(period), max(0.0, start)), limit * (1 - 1e-12), seed, 0.25)
    assert out and all(outcome in ("captured", "active") for outcome, _ in out), out
