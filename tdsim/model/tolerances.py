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
from collections.abc import Callable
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


class ClockTolerance:
    """One tolerance of clock time t for a fixed game and speed, cheap where rounding is below its meaning.

    Each tolerance above depends on t only through ulp(|t|), and does not decrease with it (rounded
    sums and products are monotone); so it keeps its value at t = 0 (``early``) for every |t| below
    the first power of two at which it changes (``until``, found once). ``at(t)`` equals ``of(t)``
    to the last bit for every t; below ``until`` it costs one comparison.
    """

    __slots__ = ("early", "of", "until")

    def __init__(self, of: Callable[[float], float], guess: float = 1.0, search: bool = True) -> None:
        """``of``: the tolerance as a function of t; ``guess``: a clock time near where rounding overtakes
        its meaning (only the search's cost depends on it); ``search=False``: no search (``until`` = 0,
        ``at`` always calls ``of``), for a tolerance used a few times only."""
        self.of = of
        if search:
            self.early = of(0.0)
            self.until = _quiet_until(of, self.early, guess)
        else:
            self.early, self.until = math.nan, 0.0

    def at(self, t: float) -> float:
        return self.early if -self.until < t < self.until else self.of(t)


def _quiet_until(of: Callable[[float], float], early: float, guess: float) -> float:
    """The smallest power of two 2^e with of(2^e) != early (inf: none below the largest float)."""

    def quiet(e: int) -> bool:  # of is early on the binade [2^e, 2^(e+1)) (e = 1024: past the floats)
        return e < 1024 and of(math.ldexp(1.0, e)) == early

    e = min(max(math.frexp(guess)[1] if guess > 0.0 and math.isfinite(guess) else 0, -1074), 1024)
    step = 1
    if quiet(e):  # gallop up to a bracket quiet(lo), not quiet(hi)
        lo = e
        hi = min(e + step, 1024)
        while quiet(hi):
            lo, step = hi, 2 * step
            hi = min(lo + step, 1024)
    else:  # gallop down
        hi = e
        lo = max(e - step, -1075)
        while lo > -1075 and not quiet(lo):
            hi, step = lo, 2 * step
            lo = max(hi - step, -1075)
    while hi - lo > 1:  # quiet(lo) (or lo = -1075: below every float), not quiet(hi)
        mid = (lo + hi) // 2
        if quiet(mid):
            lo = mid
        else:
            hi = mid
    return math.inf if hi >= 1024 else math.ldexp(1.0, hi)


class PairTolerances:
    """The clock-dependent tolerances of one (intruder type, defender) pair, as `ClockTolerance`s built on
    first use: ``sensing``, ``prune``, ``planned`` (of the intruder's sensing radius and the defender's
    speed), ``time`` (the intruder's game) and ``tangency`` (the pair's game, ``pair``). ``search=False``:
    without `ClockTolerance`'s search (an intruder type met once costs no more than the functions)."""

    sensing: ClockTolerance
    prune: ClockTolerance
    planned: ClockTolerance
    time: ClockTolerance
    tangency: ClockTolerance

    def __init__(self, intruder: GameParams, pair: GameParams, speed: float, search: bool = True) -> None:
        self._intruder, self._pair, self._speed, self._search = intruder, pair, speed, search

    def __getattr__(self, name: str) -> ClockTolerance:  # only for a tolerance not built yet
        if name.startswith("_"):  # never recurse through a half-built object (copy, pickle)
            raise AttributeError(name)
        p, pair, v, search = self._intruder, self._pair, self._speed, self._search
        a = p.sensing_radius
        floor = EPS * length_unit(p)  # the clock-free part of the position noise, for the guesses
        # each guess: the ulp at which rounding reaches the meaning, then the clock time of that ulp
        of: Callable[[float], float]
        if name == "sensing":
            of, ulp, speed = (lambda t: sensing_tol(p, a, t, v)), SENSING_RTOL * a / (2.0 * NOISE_ULPS) - floor, v
        elif name == "prune":
            of, ulp, speed = (lambda t: prune_margin(p, t, v)), PRUNE_RTOL * a / (4.0 * NOISE_ULPS) - floor, v
        elif name == "planned":
            of, ulp, speed = (lambda t: planned_tol(p, a, t, v)), PLANNED_RTOL * a / (2.0 * NOISE_ULPS) - floor, v
        elif name == "time":
            of, ulp, speed = (lambda t: time_tol(p, t)), TIME_RTOL * a / NOISE_ULPS - EPS * p.breach_time, 1.0
        elif name == "tangency":
            of, speed = (lambda t: tangency_tol(pair, t, v)), v
            ulp = TANGENCY_RTOL * pair.sensing_radius / NOISE_ULPS - floor  # times 1/amplification: a guess only
        else:
            raise AttributeError(name)
        made = ClockTolerance(of, ulp / speed / EPS, search)  # the clock time whose ulp is about that much
        setattr(self, name, made)
        return made
