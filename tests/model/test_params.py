"""Tests of tdsim.model.params: derived quantities and validation of GameParams."""

from __future__ import annotations

import dataclasses
import math
import re

import pytest
from hypothesis import given, settings

from tdsim.model.params import PAPER_PARAMS, GameParams, ParameterError, resolved_margin
from tests.support.strategies import admissible_params

# rounding tolerance for "exact" values: a few ulps
EXACT = 4 * 2.0**-52

P = PAPER_PARAMS
NU = 0.75
ALPHA = 16.0 / 7.0  # 1 / (1 - 9/16)
GAMMA = 12.0 / 7.0  # nu * alpha
BETA = 9.0 / 7.0  # nu * gamma


def exact(x: float) -> object:
    return pytest.approx(x, rel=EXACT, abs=0.0)


# --------------------------------------------------------------------------------------
# derived values on the paper's parameters
# --------------------------------------------------------------------------------------


def test_paper_params_fields() -> None:
    assert (P.target_radius, P.sensing_radius, P.tsr_width, P.speed_ratio) == (4.0, 1.0, 5.0, 0.75)
    assert P.as_dict() == {
        "target_radius": 4.0,
        "sensing_radius": 1.0,
        "tsr_width": 5.0,
        "speed_ratio": 0.75,
    }


def test_paper_apollonius_coefficients() -> None:
    assert P.alpha == exact(1.0 / (1.0 - NU**2))
    assert P.alpha == exact(ALPHA)
    assert P.gamma == exact(GAMMA)
    assert P.beta == exact(BETA)
    # the identities behind Eq. (3)
    assert P.gamma == exact(NU * P.alpha)
    assert P.beta == exact(NU * P.gamma)
    assert P.alpha == exact(1.0 + P.beta)


def test_paper_radii_and_times() -> None:
    assert P.capture_radius == exact(52.0 / 7.0)
    assert P.capture_radius == exact(4.0 + 2.0 * GAMMA * 1.0)
    assert P.guaranteed_radius == exact(8.0 / 3.0)
    assert P.spawn_radius == exact(9.0)
    assert P.breach_time == exact(20.0 / 3.0)  # rho_T / nu


def test_paper_surface_radial_range() -> None:
    lo, hi = P.surface_radial_range
    assert lo == exact(4.0 + 3.0 / 7.0)
    assert hi == exact(7.0)
    # the closed forms r_T + (gamma -+ beta) rho_A
    assert lo == exact(P.target_radius + (P.gamma - P.beta) * P.sensing_radius)
    assert hi == exact(P.target_radius + (P.gamma + P.beta) * P.sensing_radius)
    # gamma - beta = nu / (1 + nu), gamma + beta = nu / (1 - nu)
    assert lo == exact(4.0 + NU / (1.0 + NU))
    assert hi == exact(4.0 + NU / (1.0 - NU))


@settings(max_examples=200, deadline=None)
@given(admissible_params())
def test_derived_identities_everywhere(p: GameParams) -> None:
    nu, r_t, a, w = p.speed_ratio, p.target_radius, p.sensing_radius, p.tsr_width
    tol = 1e-13
    assert p.alpha == pytest.approx(1.0 / (1.0 - nu * nu), rel=tol)
    assert p.gamma == pytest.approx(nu / (1.0 - nu * nu), rel=tol)
    assert p.beta == pytest.approx(nu * nu / (1.0 - nu * nu), rel=tol)
    assert p.spawn_radius == pytest.approx(r_t + w, rel=tol)
    assert p.capture_radius == pytest.approx(r_t + 2.0 * nu / (1.0 - nu * nu) * a, rel=tol)
    assert p.guaranteed_radius == pytest.approx(w / nu - r_t, rel=tol, abs=tol * (w / nu))
    assert p.breach_time == pytest.approx(w / nu, rel=tol)
    lo, hi = p.surface_radial_range
    assert lo == pytest.approx(r_t + nu / (1.0 + nu) * a, rel=tol)
    assert hi == pytest.approx(r_t + nu / (1.0 - nu) * a, rel=tol)
    # ordering of the radii: target < lo < hi < capture circle < spawn circle (2 gamma >
    # gamma + beta since nu < 1; Assumption (2a) leaves at least rho_A beyond the capture circle)
    assert r_t < lo < hi < p.capture_radius
    assert p.capture_radius + (1.0 - 1e-12) * a <= p.spawn_radius
    # Assumption (2b) makes the guaranteed radius non-negative
    assert p.guaranteed_radius >= -1e-12 * r_t


def test_int_fields_are_converted_to_float() -> None:
    p = GameParams(target_radius=4, sensing_radius=1, tsr_width=5, speed_ratio=0.75)
    assert type(p.target_radius) is float
    assert type(p.sensing_radius) is float
    assert type(p.tsr_width) is float
    assert p == P


def test_check_assumption_not_part_of_equality() -> None:
    q = GameParams(4.0, 1.0, 5.0, 0.75, check_assumption=False)
    assert q == P
    assert hash(q) == hash(P)


# --------------------------------------------------------------------------------------
# validation messages: field, value and rule
# --------------------------------------------------------------------------------------

GOOD = {"target_radius": 4.0, "sensing_radius": 1.0, "tsr_width": 5.0, "speed_ratio": 0.75}


def make(**overrides: object) -> GameParams:
    kwargs = dict(GOOD)
    kwargs.update(overrides)
    return GameParams(**kwargs)  # type: ignore[arg-type]


@pytest.mark.parametrize("name", ["target_radius", "sensing_radius", "tsr_width"])
@pytest.mark.parametrize(("value", "shown"), [(0.0, "0.0"), (0, "0.0"), (-1.5, "-1.5"), (-0.0, "-0.0")])
def test_nonpositive_radius(name: str, value: float, shown: str) -> None:
    with pytest.raises(ParameterError, match=rf"^{name}={re.escape(shown)}: must be > 0$"):
        make(**{name: value})


@pytest.mark.parametrize("name", ["target_radius", "sensing_radius", "tsr_width"])
def test_nonpositive_radius_not_waived(name: str) -> None:
    with pytest.raises(ParameterError, match=rf"^{name}=-2\.0: must be > 0$"):
        make(**{name: -2.0, "check_assumption": False})


SPEED_RULE = re.escape("must satisfy 0 < speed_ratio < 1")


@pytest.mark.parametrize(("value", "shown"), [(0.0, "0.0"), (-0.25, "-0.25"), (0, "0.0")])
def test_speed_ratio_not_positive(value: float, shown: str) -> None:
    with pytest.raises(ParameterError, match=rf"^speed_ratio={re.escape(shown)}: {SPEED_RULE}"):
        make(speed_ratio=value)


@pytest.mark.parametrize(("value", "shown"), [(1.0, "1.0"), (1, "1.0"), (1.5, "1.5")])
def test_speed_ratio_not_below_one(value: float, shown: str) -> None:
    with pytest.raises(ParameterError, match=rf"^speed_ratio={re.escape(shown)}: {SPEED_RULE}"):
        make(speed_ratio=value, check_assumption=False)


@pytest.mark.parametrize("name", list(GOOD))
@pytest.mark.parametrize(("value", "shown"), [(math.nan, "nan"), (math.inf, "inf"), (-math.inf, "-inf")])
def test_non_finite(name: str, value: float, shown: str) -> None:
    with pytest.raises(ParameterError, match=rf"^{name}={shown}: must be finite$"):
        make(**{name: value})


@pytest.mark.parametrize("name", list(GOOD))
@pytest.mark.parametrize("value", ["4", None, [1.0], 1 + 0j])
def test_non_numeric(name: str, value: object) -> None:
    with pytest.raises(ParameterError, match=rf"^{name}={re.escape(repr(value))}: must be a real number$"):
        make(**{name: value})


@pytest.mark.parametrize("name", list(GOOD))
@pytest.mark.parametrize("value", [True, False])
def test_bool_rejected(name: str, value: bool) -> None:
    with pytest.raises(ParameterError, match=rf"^{name}={value!r}: must be a real number$"):
        make(**{name: value})


def test_parameter_error_is_value_error() -> None:
    assert issubclass(ParameterError, ValueError)
    with pytest.raises(ValueError):
        make(target_radius=-1.0)


# Assumption (2a): (1 + 2 nu / (1 - nu^2)) rho_A <= rho_T. With nu = 0.75 the factor is 31/7,
# so rho_A = 1.2 needs rho_T >= 5.31429 > 5 while (2b) nu r_T = 3 <= 5 holds.
RULE_2A = re.escape("(1 + 2*nu/(1-nu^2)) * sensing_radius <= tsr_width")
# Assumption (2b): nu r_T <= rho_T. r_T = 10 needs rho_T >= 7.5 > 5 while (2a) 31/7 <= 5 holds.
RULE_2B = re.escape("speed_ratio * target_radius <= tsr_width")


def test_assumption_2a_violated() -> None:
    pattern = (
        rf"^tsr_width=5\.0: Assumption \(2a\) of the paper requires {RULE_2A}"
        r".*tsr_width >= 5\.31429 for sensing_radius=1\.2, speed_ratio=0\.75"
        r".*check_assumption=False"
    )
    with pytest.raises(ParameterError, match=pattern):
        make(sensing_radius=1.2)


def test_assumption_2b_violated() -> None:
    pattern = (
        rf"^tsr_width=5\.0: Assumption \(2b\) of the paper requires {RULE_2B}"
        r".*tsr_width >= 7\.5\b.*check_assumption=False"
    )
    with pytest.raises(ParameterError, match=pattern):
        make(target_radius=10.0)


def test_assumption_2a_reported_first_when_both_fail() -> None:
    with pytest.raises(ParameterError, match=r"Assumption \(2a\)"):
        make(sensing_radius=1.2, target_radius=10.0)


@pytest.mark.parametrize(
    "overrides",
    [
        {"sensing_radius": 1.2},
        {"target_radius": 10.0},
        {"sensing_radius": 1.2, "target_radius": 10.0},
    ],
)
def test_check_assumption_false_waives(overrides: dict[str, float]) -> None:
    p = make(**overrides, check_assumption=False)
    for name, value in overrides.items():
        assert getattr(p, name) == value
    assert p.tsr_width == 5.0


def test_assumption_boundary_accepted() -> None:
    # exactly on the (2a) boundary; (2b) with the least margin the solver resolves
    make(sensing_radius=5.0 * 7.0 / 31.0)
    make(target_radius=5.0 / 0.75 - 4.0 * resolved_margin(make()))
    # on the (2b) boundary itself a capture from the centre is a tie that rounding decides: refused
    with pytest.raises(ParameterError, match=r"\(2b\).*needs a margin the solver resolves.* = 0 is below \d"):
        make(target_radius=5.0 / 0.75)
    # clearly beyond them (relative 1e-9) rejected
    with pytest.raises(ParameterError, match=r"\(2a\)"):
        make(sensing_radius=5.0 * 7.0 / 31.0 * (1 + 1e-9))
    with pytest.raises(ParameterError, match=r"\(2b\)"):
        make(target_radius=5.0 / 0.75 * (1 + 1e-9))


# --------------------------------------------------------------------------------------
# frozen
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", [*GOOD, "check_assumption"])
def test_frozen_fields(name: str) -> None:
    p = make()
    with pytest.raises(dataclasses.FrozenInstanceError):
        setattr(p, name, 2.0)
    assert getattr(p, name) == {**GOOD, "check_assumption": True}[name]


def test_derived_properties_read_only() -> None:
    # Non-field names: CPython 3.11's frozen+slots dataclass __setattr__ raises TypeError
    # (zero-argument super() in the regenerated slots class, CPython gh-90562) instead of
    # FrozenInstanceError; either way the assignment must fail and change nothing.
    with pytest.raises((AttributeError, TypeError)):
        P.alpha = 3.0  # type: ignore[misc]
    with pytest.raises((AttributeError, TypeError)):
        P.extra = 1.0  # type: ignore[attr-defined]
    assert P.alpha == exact(ALPHA)
    assert not hasattr(P, "extra")
