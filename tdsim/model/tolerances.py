"""Every tolerance of the simulation, relative to the game's own scales, in one place (pure).

Scaling every length and time of a game by one factor leaves its fates unchanged, so no tolerance
may be a fixed number of length or time units. Each tolerance here has two parts:

* a *meaning*, relative to the sensing radius rho_A (the length every contact and engagement test
  is about; at the paper's rho_A = 1 the relative values are the absolute ones the engine has always
  used, so the paper's results are unchanged to the last bit). Times are relative to rho_A / 1, the
  time the reference defender (speed 1) needs to cross one sensing radius;
* a *floor*, what rounding leaves on a computed value: `NOISE_ULPS` rounding steps of the plane's
  coordinates (eps (r_T + rho_T): positions are of that magnitude) and of the trial's clock
  (ulp(t): an event time carries one rounding of the clock, and a body at speed v is then off by
  v ulp(t)). The floor grows with |t|, so a test late in a long trial is as sure as an early one.

A tolerance is the larger of the two. `tdsim.model.numeric_limits` refuses the games, speeds and
horizons for which the floor would not stay a small fraction of the meaning (there the tests could
no longer tell rounding from geometry).
"""

from __future__ import annotations

import math
import sys
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # params imports the numeric limits, which import this module
    from tdsim.model.params import GameParams

EPS = sys.float_info.epsilon
NOISE_ULPS = 16.0
"""Rounding steps a computed position or time may be off by (a few operations, each one rounding)."""

SENSING_RTOL = 1e-9
"""A sensing contact shallower than this times rho_A is a graze, not a contact (so rounding cannot
alternate entry and exit at one instant); a defender within it of the disc is in contact."""
PLANNED_RTOL = 1e-7
"""A planned engagement happens only if the defender is within rho_A (1 + this) of the intruder."""
TIME_RTOL = 1e-9
"""A contact within this times rho_A / 1 of the planned instant is the planned one."""
TANGENCY_RTOL = 1e-9
"""An Apollonius circle within this times rho_A of the target (or of the TSR boundary) touches it:
a tangency, which counts as capture (surface engagements are tangent by construction)."""
TINY_RTOL = 1e-12
"""Lengths below this times rho_A are no move at all (a leg that short is a hold)."""
PRUNE_RTOL = 1e-6
"""Slack of the contact prune's box test, far above the rounding of any leg position."""
SEARCH_RESOLUTION = 1e-10
"""The certified search's resolution in the engagement offset phi (radians, no unit): an interval
narrower than this that is still unsettled is skipped, so a feasible sliver where f = tau - T exceeds 0
by less than lipschitz * SEARCH_RESOLUTION / 2 can be missed (`tdsim.model.solver.search`)."""


def length_unit(params: GameParams) -> float:
    """r_T + rho_T: the magnitude of every position in the plane (the spawn circle's radius)."""
    return params.target_radius + params.tsr_width


def position_noise(params: GameParams, t: float = 0.0, speed: float = 1.0) -> float:
    """How far a position computed at clock time ``t`` of a body at ``speed`` may be off by rounding:
    `NOISE_ULPS` steps of the plane's coordinates and of the clock."""
    return NOISE_ULPS * (EPS * length_unit(params) + math.ulp(abs(t)) * speed)


def time_noise(params: GameParams, t: float) -> float:
    """How far an event time near ``t`` may be off by rounding: `NOISE_ULPS` steps of the clock and of
    the longest duration of the game (the breach time rho_T / nu)."""
    return NOISE_ULPS * (math.ulp(abs(t)) + EPS * params.breach_time)


def tie_time(params: GameParams) -> float:
    """How late a defender may reach an engagement point and still make it: a tie to rounding, `NOISE_ULPS`
    steps of the plane's coordinates and of the game's longest duration (the breach time rho_T / nu).
    A defender holding exactly on the guaranteed radius meets the intruder spawning opposite with zero
    slack, which the float radius (rounded up) turns into a deficit of about 1e-15."""
    return NOISE_ULPS * EPS * (length_unit(params) + params.breach_time)


def sensing_tol(params: GameParams, radius: float, t: float, speed: float) -> float:
    """The graze tolerance of a sensing disc of ``radius`` for a defender at ``speed`` near time ``t``."""
    return max(SENSING_RTOL * radius, 2.0 * position_noise(params, t, speed))


def planned_tol(params: GameParams, radius: float, t: float, speed: float) -> float:
    """How far outside the sensing disc a planned engagement may find the defender and still happen."""
    return max(PLANNED_RTOL * radius, 2.0 * position_noise(params, t, speed))


def time_tol(params: GameParams, t: float) -> float:
    """The tolerance of the instant of a planned contact near clock time ``t``."""
    return max(TIME_RTOL * params.sensing_radius, time_noise(params, t))


def tangency_tol(params: GameParams, t: float = 0.0, speed: float = 1.0) -> float:
    """The tangency tolerance of the Apollonius circle of bodies positioned at clock time ``t`` (the
    circle's centre alpha x_A - beta x_D and radius gamma |x_A - x_D| amplify their positions' noise
    by at most alpha + beta + 2 gamma)."""
    amplification = params.alpha + params.beta + 2.0 * params.gamma
    return max(TANGENCY_RTOL * params.sensing_radius, amplification * position_noise(params, t, speed))


def tiny_length(params: GameParams) -> float:
    """Below this a move is no move."""
    return max(TINY_RTOL * params.sensing_radius, position_noise(params))


def prune_margin(params: GameParams, t: float, speed: float) -> float:
    """The slack of the contact prune's box test."""
    return max(PRUNE_RTOL * params.sensing_radius, 4.0 * position_noise(params, t, speed))
