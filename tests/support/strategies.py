"""Shared hypothesis strategies for the tdsim test-suite.

Import from a test module with ``from tests.support.strategies import admissible_params``.
"""

from __future__ import annotations

import math

from hypothesis import strategies as st

from tdsim.model.params import GameParams, least_tsr_width

R_T_RANGE = (0.5, 10.0)
NU_RANGE = (0.05, 0.95)
RHO_A_RANGE = (0.1, 3.0)
SLACK_RANGE = (0.0, 2.0)


def _finite(lo: float, hi: float) -> st.SearchStrategy[float]:
    return st.floats(min_value=lo, max_value=hi, allow_nan=False, allow_infinity=False)


def assumption_tsr_width(target_radius: float, sensing_radius: float, speed_ratio: float) -> float:
    """The least rho_T allowed by Assumption (2): max((1 + 2nu/(1-nu^2)) rho_A, nu r_T), (2b) with the
    margin the solver resolves (`tdsim.model.params.least_tsr_width`)."""
    return least_tsr_width(target_radius, sensing_radius, speed_ratio)


@st.composite
def admissible_params(draw: st.DrawFn) -> GameParams:
    """GameParams drawn over the whole admissible parameter space.

    r_T in [0.5, 10], nu in [0.05, 0.95], rho_A in [0.1, 3] and
    rho_T = max((1 + 2nu/(1-nu^2)) rho_A, nu r_T) * (1 + u), u in [0, 2]
    (u = 0 puts the parameters exactly on the boundary of Assumption (2)).
    """
    r_t = draw(_finite(*R_T_RANGE))
    nu = draw(_finite(*NU_RANGE))
    rho_a = draw(_finite(*RHO_A_RANGE))
    u = draw(_finite(*SLACK_RANGE))
    rho_t = assumption_tsr_width(r_t, rho_a, nu) * (1.0 + u)
    assert math.isfinite(rho_t)
    return GameParams(target_radius=r_t, sensing_radius=rho_a, tsr_width=rho_t, speed_ratio=nu)


def angles(lo: float = -math.pi, hi: float = math.pi) -> st.SearchStrategy[float]:
    """Finite angles in [lo, hi]."""
    return _finite(lo, hi)


def unit_floats() -> st.SearchStrategy[float]:
    """Floats in [0, 1] (fractions of a range)."""
    return _finite(0.0, 1.0)
