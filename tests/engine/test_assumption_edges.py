"""The edges of the paper's assumptions and of the sensing radius: a game the solver resolves plays
continuously up to its edge; a game beyond it is refused, naming the inequality and the margin.

With r_T = 10, nu = 0.5, rho_A = 1 Assumption (2b) is nu r_T = 5 <= rho_T. A defender holding at the
centre meets a fresh intruder with slack rho_T / nu - r_T (the guaranteed radius); at zero slack
every such capture is a tie that rounding decides, so the least rho_T accepted keeps the margin the
solver resolves (`tdsim.model.params.resolved_margin`).
"""

from __future__ import annotations

import pytest

from tdsim.engine import EngineOptions, TrialSpec, run_trial
from tdsim.io.trial_specs import trial_rng
from tdsim.model.arrivals import PeriodicArrivals
from tdsim.model.defender_speed import check_pairs
from tdsim.model.numeric_limits import max_horizon
from tdsim.model.params import GameParams, ParameterError, least_tsr_width, resolved_margin
from tdsim.strategies import make_strategy


def fates(p: GameParams, seed: int, horizon: float = 400.0) -> list[str]:
    spec = TrialSpec(p, PeriodicArrivals(2.0), make_strategy("weighted_distance", 0.25), horizon, EngineOptions())
    return list(run_trial(spec, trial_rng(seed, 0)).tables["intruders"]["outcome"])


@pytest.mark.parametrize("rho_t", [5.0, 5.0 * (1 - 1e-15), 5.0 * (1 - 1e-14), 5.0 * (1 - 9e-13), 5.0 * (1 + 1e-10)])
def test_2b_without_a_resolved_margin_is_refused(rho_t: float) -> None:
    with pytest.raises(
        ParameterError,
        match=r"Assumption \(2b\) of the paper, speed_ratio \* target_radius <= tsr_width, needs a margin the "
        r"solver resolves: tsr_width / speed_ratio - target_radius \(the guaranteed radius\) = \S+ is below "
        r"1.34e-09, i.e. tsr_width >= 5.00000000067",
    ):
        GameParams(10.0, 1.0, rho_t, 0.5)


def test_2b_clearly_violated_names_the_inequality() -> None:
    with pytest.raises(ParameterError, match=r"Assumption \(2b\) of the paper requires .*tsr_width >= 5 for"):
        GameParams(10.0, 1.0, 5.0 * (1 - 1e-9), 0.5)


def test_the_least_accepted_tsr_width_is_the_resolved_margin() -> None:
    least = least_tsr_width(10.0, 1.0, 0.5)
    p = GameParams(10.0, 1.0, least, 0.5)
    assert resolved_margin(p) <= p.guaranteed_radius <= 1.01 * resolved_margin(p)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_fates_are_continuous_up_to_the_2b_edge(seed: int) -> None:
    """From the least accepted rho_T to a relative 1e-6 more, not one intruder's fate moves."""
    least = least_tsr_width(10.0, 1.0, 0.5)
    edge = fates(GameParams(10.0, 1.0, least, 0.5), seed)
    assert edge.count("captured") > 0  # the defender does leave the centre (at zero margin: none did)
    for rho_t in (least * (1 + 1e-12), least * (1 + 1e-9), 5.0 * (1 + 1e-6)):
        assert fates(GameParams(10.0, 1.0, rho_t, 0.5), seed) == edge


def test_a_pair_at_the_2b_edge_is_refused_too() -> None:
    base = GameParams(10.0, 1.0, 6.0, 0.5, check_assumption=False)
    (msg,) = check_pairs(base, (0.5 / 0.6,))  # the pair's nu = 0.6: nu r_T = 6 = rho_T
    assert "defender 0" in msg and "needs a margin the solver resolves" in msg


@pytest.mark.parametrize("rho_a", [1e-9, 1e-15, 1e-21])
def test_sensing_radii_rounding_cannot_resolve_are_refused(rho_a: float) -> None:
    with pytest.raises(ParameterError, match=rf"sensing_radius={rho_a!r}: below 1e-07 \* \(target_radius"):
        GameParams(4.0, rho_a, 5.0, 0.75)


@pytest.mark.parametrize("seed", [0, 1])
def test_fates_are_continuous_as_the_sensing_radius_shrinks(seed: int) -> None:
    """rho_A from 1e-2 down to 1e-6 (r_T + rho_T): the same fates (the game's limit as rho_A -> 0)."""
    ref = fates(GameParams(4.0, 1e-2, 5.0, 0.75), seed, 100.0)
    for rho_a in (1e-3, 1e-4, 1e-5, 9e-6):
        assert max_horizon(9.0, rho_a, 1.0) > 100.0
        assert fates(GameParams(4.0, rho_a, 5.0, 0.75), seed, 100.0) == ref
