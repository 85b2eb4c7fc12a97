"""`ClockTolerance` and `PairTolerances`: the cached tolerances equal the functions they cache, to the last bit."""

from __future__ import annotations

import math
from collections.abc import Callable

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tdsim.model import tolerances as tol
from tdsim.model.defender_speed import pair_params
from tdsim.model.params import PAPER_PARAMS, GameParams

SPEEDS = (1.0, 1.5, 30.0)
GAMES = (PAPER_PARAMS, GameParams(target_radius=200.0, sensing_radius=0.01, tsr_width=80.0, speed_ratio=0.3))


def references(p: GameParams, speed: float) -> dict[str, Callable[[float], float]]:
    pair = pair_params(p, speed, check=False)
    a = p.sensing_radius
    return {
        "sensing": lambda t: tol.sensing_tol(p, a, t, speed),
        "prune": lambda t: tol.prune_margin(p, t, speed),
        "planned": lambda t: tol.planned_tol(p, a, t, speed),
        "time": lambda t: tol.time_tol(p, t),
        "tangency": lambda t: tol.tangency_tol(pair, t, speed),
    }


@pytest.mark.parametrize("p", GAMES)
@pytest.mark.parametrize("speed", SPEEDS)
def test_pair_tolerances_equal_the_functions_at_every_binade_edge(p: GameParams, speed: float) -> None:
    cached = tol.PairTolerances(p, pair_params(p, speed, check=False), speed)
    for name, of in references(p, speed).items():
        c = getattr(cached, name)
        assert c.early == of(0.0)
        assert 0.0 < c.until < math.inf  # rounding overtakes every meaning at some clock time
        assert of(c.until) != c.early and of(math.nextafter(c.until, 0.0)) == c.early
        for e in range(-1074, 1024):
            for t in (math.ldexp(1.0, e), math.nextafter(math.ldexp(1.0, e), 0.0)):
                assert c.at(t) == of(t) and c.at(-t) == of(-t), (name, t)
        for t in (0.0, -0.0, math.inf, -math.inf, math.nan):
            assert c.at(t) == of(t) or (math.isnan(c.at(t)) and math.isnan(of(t)))


@settings(max_examples=300, deadline=None)
@given(
    t=st.floats(allow_nan=False),
    speed=st.sampled_from(SPEEDS),
    name=st.sampled_from(["sensing", "prune", "planned", "time", "tangency"]),
)
def test_pair_tolerances_equal_the_functions_at_any_time(t: float, speed: float, name: str) -> None:
    p = PAPER_PARAMS
    cached = tol.PairTolerances(p, pair_params(p, speed, check=False), speed)
    assert getattr(cached, name).at(t) == references(p, speed)[name](t)


@pytest.mark.parametrize("guess", [1e-300, 1.0, 3.7e5, 1e300, 0.0, -1.0, math.inf, math.nan])
def test_the_guess_changes_only_the_cost(guess: float) -> None:
    of = references(PAPER_PARAMS, 1.0)["sensing"]
    assert tol.ClockTolerance(of, guess).until == tol.ClockTolerance(of).until


def test_a_tolerance_that_never_changes_is_quiet_forever() -> None:
    c = tol.ClockTolerance(lambda t: 1e-9)
    assert c.until == math.inf and c.at(1e308) == 1e-9


def test_a_tolerance_of_pure_rounding_keeps_its_early_value_only_where_the_ulp_does() -> None:
    c = tol.ClockTolerance(lambda t: math.ulp(abs(t)))
    assert c.until == math.ldexp(
        1.0, -1021
    )  # below it every float (zero, subnormals, 2^-1022's binade) has ulp 2^-1074
    for t in (1e-300, 1.0, 1e10):
        assert c.at(t) == math.ulp(t)


def test_an_unknown_tolerance_is_an_attribute_error() -> None:
    with pytest.raises(AttributeError, match="graze"):
        _ = tol.PairTolerances(PAPER_PARAMS, PAPER_PARAMS, 1.0).graze


@pytest.mark.parametrize("speed", SPEEDS)
def test_without_the_search_the_tolerances_are_the_functions(speed: float) -> None:
    p = PAPER_PARAMS
    plain = tol.PairTolerances(p, pair_params(p, speed, check=False), speed, search=False)
    for name, of in references(p, speed).items():
        c = getattr(plain, name)
        assert c.until == 0.0
        for t in (0.0, 1.0, 3e5, 1e12, -7.0, math.inf):
            assert c.at(t) == of(t)
