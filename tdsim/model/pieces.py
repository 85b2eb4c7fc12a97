"""Reach kinds: how the defender gets to a surface point, as the solver reports it.

For one branch of the surface a reach kind says how the defender reaches the surface point rho_A u(phi)
of the intruder's co-moving frame: a straight leg (Eq. (8) as written, or one that reaches the disc from
outside), the polygon detour around the disc on either side, or the tangent-and-arc infimum of the
detour (a bound, never flown). The piece functions tau(phi) - T(phi) of each kind are
`tdsim.model.solver.pieces`.
"""

from __future__ import annotations

from enum import Enum, StrEnum


class Family(Enum):
    """Which piece functions a reach kind uses."""

    LEG = "leg"
    POLYGON = "polygon"
    INFIMUM = "infimum"


class Kind(StrEnum):
    """Reach kinds. Values are the solver's historical strings (a Kind compares equal to them).

    Each kind carries its dispatch data as plain attributes (read on every solve):
    ``family`` (which piece functions), ``side`` (+1 detour counter-clockwise around the disc,
    -1 clockwise, 0 none) and ``method`` (the public `Engagement.method` of its plan; '' for
    the infimum kinds, which are bounds, never flown).
    """

    family: Family
    side: int
    method: str

    def __new__(cls, value: str, family: Family, side: int, method: str) -> Kind:
        obj = str.__new__(cls, value)
        obj._value_ = value
        obj.family, obj.side, obj.method = family, side, method
        return obj

    EQ8 = ("eq8", Family.LEG, 0, "straight")
    """The paper's Eq. (8): a straight leg, sensing ignored (its plan is a 'straight' one)."""
    STRAIGHT = ("straight", Family.LEG, 0, "straight")
    """A straight leg that reaches the disc from outside (q0 . q1 >= rho_A^2)."""
    DETOUR_CCW = ("detour-ccw", Family.POLYGON, 1, "detour-ccw")
    DETOUR_CW = ("detour-cw", Family.POLYGON, -1, "detour-cw")
    """The polygon detour around the disc, counter-clockwise or clockwise."""
    INF_CCW = ("inf-ccw", Family.INFIMUM, 1, "")
    INF_CW = ("inf-cw", Family.INFIMUM, -1, "")
    """The tangent-and-arc infimum of the detour (a bound, never flown)."""


KINDS_SAFE = (Kind.STRAIGHT, Kind.DETOUR_CCW, Kind.DETOUR_CW)
"""The executed sensing-safe plans, in tie-breaking order."""
KINDS_INF = (Kind.STRAIGHT, Kind.INF_CCW, Kind.INF_CW)
"""The infimum problem: straight where visible, tangent and arc otherwise."""
