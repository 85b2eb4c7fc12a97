"""Closed forms of the sequential-arrivals game (Pourghorban, Dorothy, Shishika, Von Moll, Maity,
CDC 2022, arXiv 2212.06628): one intruder at a time, the next one appears at a uniform angle
on the spawn circle the instant the current one ends.

Pure functions: no SimPy, no random numbers, no I/O.

The two-state chain
-------------------
Game k starts with the defender in one of two states:

* ``C``, at the centre (or anywhere within the guaranteed radius ``rho_T/nu - r_T``): every
  spawn is capturable (``theta_max = pi``), so the intruder is captured, on the capture circle
  ``r_c = r_T + 2 gamma rho_A``; game k + 1 starts in ``R``.
* ``R``, on the capture circle: the new intruder is capturable with probability
  ``p* = theta_max(r_c, r_T + rho_T) / pi`` (the spawn is uniform and independent of the
  defender's angle; ``theta_max`` is a half-angle). If captured, the defender is again on the
  capture circle (``R``); otherwise the intruder breaches while the defender returns towards
  the centre, and game k + 1 starts in ``C``.

The first game starts in ``C``. With ``pi_k = P(game k starts in R)``, ``pi_1 = 0`` and
``P(capture in game k) = (1 - pi_k) + pi_k p* = 1 - (1 - p*) pi_k = pi_{k+1}``. The recursion
``pi_{k+1} = 1 - (1 - p*) pi_k`` has the fixed point ``1/(2 - p*)`` and
``pi_{k+1} = (1 - (p* - 1)^k) / (2 - p*)``. Summing k = 1..N:

    E[captures] = N/(2 - p*) + (1 - p*)(1 - (p* - 1)^N) / (2 - p*)^2

and the expected percentage captured (the paper's eq. 13, derived here from the chain: the
paper's text is not on this machine, so its printed form was not compared)

    P_N = 100/(2 - p*) * [1 + (1 - p*)(1 - (p* - 1)^N) / (N (2 - p*))]

which tends to the paper's eq. 14, ``P_inf = 100 / (2 - p*)``. Checks: ``P_1 = 100`` (the first
intruder is always captured), ``P_2 = 50 (1 + p*)``.

The chain's assumptions (`sequential_assumption`)
-------------------------------------------------
1. Capture from the centre is certain: the guaranteed radius ``rho_T/nu - r_T`` is >= 0.
2. After a breach the defender is back within the guaranteed radius when the next intruder
   appears. It leaves the capture circle when the intruder it lets go appears and has that
   intruder's whole run, ``rho_T/nu``, so it is at radius ``max(r_c - rho_T/nu, 0)``;
   condition 2 is ``r_c - rho_T/nu <= rho_T/nu - r_T``. The paper's own rule, "return to the
   centre", reaches the centre in time iff ``r_c <= rho_T/nu`` (`reaches_centre` in the result).
Where 1 or 2 fails the chain is not the game and the closed forms are not its values.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TypedDict

from tdsim.model import geometry as geo
from tdsim.model.params import GameParams


class SequentialAssumption(TypedDict):
    """The two conditions under which the two-state chain is the sequential game."""

    capture_from_centre: bool
    """guaranteed radius rho_T/nu - r_T >= 0."""
    back_in_time: bool
    """radius at the next spawn after a breach, max(r_c - rho_T/nu, 0), <= the guaranteed radius."""
    reaches_centre: bool
    """r_c <= rho_T/nu: the defender is at the centre itself when the next intruder appears."""
    holds: bool
    """capture_from_centre and back_in_time."""


def _check_count(n: int) -> None:
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ValueError(f"n={n!r}: the number of intruders must be an integer >= 1")


def _check_probability(p: float) -> None:
    if not (isinstance(p, (int, float)) and 0.0 <= p <= 1.0):
        raise ValueError(f"p={p!r}: a capture probability must be a number in [0, 1]")


def capture_probability(params: GameParams) -> float:
    """p* = theta_max(r_c, r_T + rho_T) / pi, the chance a spawn is capturable from the capture circle.

    theta_max is `geometry.max_angular_separation` (Eq. 6, straight-line reach as in Eq. 8); None
    (nothing capturable) gives 0; the result is clipped to [0, 1].
    """
    t = geo.max_angular_separation(params, params.capture_radius, params.spawn_radius)
    if t is None:
        return 0.0
    return min(max(t / math.pi, 0.0), 1.0)


def expected_captures(p: float, n: int) -> float:
    """E[captures among n sequential intruders], first game from the centre (see the module docstring)."""
    _check_probability(p)
    _check_count(n)
    d = 2.0 - p
    return n / d + (1.0 - p) * (1.0 - (p - 1.0) ** n) / (d * d)


def expected_percentage(p: float, n: int) -> float:
    """Eq. 13 as derived here: 100/(2 - p) [1 + (1 - p)(1 - (p - 1)^n) / (n (2 - p))]."""
    return 100.0 * expected_captures(p, n) / n


def expected_percentage_infinite(p: float) -> float:
    """Eq. 14: 100 / (2 - p), the limit of `expected_percentage` as n grows."""
    _check_probability(p)
    return 100.0 / (2.0 - p)


def sequential_assumption(params: GameParams) -> SequentialAssumption:
    """Whether the two-state chain describes the game for these parameters (module docstring)."""
    r_g = params.guaranteed_radius
    run = params.breach_time
    r_c = params.capture_radius
    from_centre = r_g >= 0.0
    back = max(r_c - run, 0.0) <= r_g
    return SequentialAssumption(
        capture_from_centre=from_centre,
        back_in_time=back,
        reaches_centre=r_c <= run,
        holds=from_centre and back,
    )


SEQUENTIAL_COLUMNS = ("n", "p_star", "theta_max", "expected_captures", "percentage")


def sequential_table(params: GameParams, counts: Sequence[float]) -> list[dict[str, float]]:
    """One row per count n: n, p*, theta_max, E[captures], eq. 13's percentage; n = inf gives eq. 14."""
    p = capture_probability(params)
    rows: list[dict[str, float]] = []
    for n in counts:
        finite = n != math.inf
        if finite and not (isinstance(n, (int, float)) and float(n).is_integer()):
            raise ValueError(f"counts: {n!r}: a count must be an integer >= 1 or math.inf")
        rows.append(
            {
                "n": float(n),
                "p_star": p,
                "theta_max": p * math.pi,
                "expected_captures": expected_captures(p, int(n)) if finite else math.inf,
                "percentage": expected_percentage(p, int(n)) if finite else expected_percentage_infinite(p),
            }
        )
    return rows
