"""The games, speeds and horizons whose results double precision can get right, and why (pure).

Every test of the simulation has a tolerance with a meaning relative to rho_A and a floor of
rounding (`tdsim.model.tolerances`). Results are right, and the same under any scaling of lengths
and times, while the floor stays a small fraction of the meaning. These limits keep it there; a
game outside them is refused before anything runs, with the rule and the reason:

* the scale, r_T + rho_T in [`MIN_SCALE`, `MAX_SCALE`]: the reach quartic's coefficients grow like
  (r_T + rho_T)^6 / beta^2 and must stay normal doubles (no overflow, no underflow);
* the sensing radius, rho_A >= `MIN_SENSING_RATIO` (r_T + rho_T): positions are rounded to
  eps (r_T + rho_T), and the sensing disc must be resolved well below the planner's detour
  clearance (1e-6 rho_A by default), else rounding decides who senses whom;
* the pair's speed ratio nu = v_intruder / v_defender >= `MIN_SPEED_RATIO`: the Apollonius circle
  at a contact has radius gamma rho_A (about nu rho_A), and its tangency test resolves
  `TANGENCY_RTOL` rho_A (1e-9 rho_A); below 1e-6 the circle is within a thousand tolerances of a
  point and capture, breach and escape are no longer told apart;
* the horizon: an event time t is one rounding of the clock, ulp(t), and a body at speed v is then
  off by v ulp(t); the graze tolerance's floor, 2 `NOISE_ULPS` (eps (r_T + rho_T) + v ulp(t)),
  must stay within `CLOCK_BUDGET` rho_A (one tenth of the planner's default detour clearance), so
  that no rounding hides a flight into the sensing disc deeper than that.
"""

from __future__ import annotations

import math

from tdsim.model.tolerances import EPS, NOISE_ULPS

MIN_SCALE, MAX_SCALE = 1e-30, 1e30
"""Accepted r_T + rho_T."""
MIN_SENSING_RATIO = 1e-7
"""Least rho_A / (r_T + rho_T)."""
MIN_SPEED_RATIO = 1e-6
"""Least nu of a (defender, intruder) pair."""
CLOCK_BUDGET = 1e-7
"""Largest graze-tolerance floor accepted at the horizon, relative to rho_A."""


def scale_problems(target_radius: float, sensing_radius: float, tsr_width: float, speed_ratio: float) -> list[str]:
    """What in the game's four numbers double precision cannot resolve (empty: none), as messages."""
    out = []
    scale = target_radius + tsr_width
    if not MIN_SCALE <= scale <= MAX_SCALE:
        out.append(
            f"target_radius + tsr_width = {scale:.6g}: must lie in [{MIN_SCALE:g}, {MAX_SCALE:g}] because the "
            "reach quartic's coefficients grow like (target_radius + tsr_width)^6 / beta^2 and must stay "
            "normal doubles"
        )
    elif sensing_radius < MIN_SENSING_RATIO * scale:
        out.append(
            f"sensing_radius={sensing_radius!r}: below {MIN_SENSING_RATIO:g} * (target_radius + tsr_width) = "
            f"{MIN_SENSING_RATIO * scale:.6g} because positions are rounded to eps (target_radius + tsr_width) "
            f"= {EPS * scale:.3g}, which the sensing disc must resolve far below the planner's detour clearance "
            "(1e-6 sensing_radius)"
        )
    if speed_ratio < MIN_SPEED_RATIO:
        out.append(speed_problem(speed_ratio, "speed_ratio"))
    return out


def speed_problem(nu: float, what: str) -> str:
    """The message for a pair's speed ratio below `MIN_SPEED_RATIO` (``what`` names it)."""
    return (
        f"{what}={nu:.6g}: below {MIN_SPEED_RATIO:g} because the Apollonius circle at a contact has radius "
        f"about nu * sensing_radius, which the tangency test (1e-9 sensing_radius) must resolve with a margin "
        "of a thousand"
    )


def max_horizon(scale: float, sensing_radius: float, speed: float) -> float:
    """The largest horizon (exclusive) at which the clock's rounding keeps the graze floor within budget:
    2 NOISE_ULPS (eps scale + speed ulp(t)) <= CLOCK_BUDGET rho_A for every t below it (0: none)."""
    room = CLOCK_BUDGET * sensing_radius / (2.0 * NOISE_ULPS) - EPS * scale
    if room <= 0.0 or speed <= 0.0:
        return 0.0
    # ulp(t) = 2^(e - 52) for 2^e <= t < 2^(e + 1): ulp(t) <= room / speed for every t < 2^(e_max + 53)
    return math.ldexp(1.0, math.floor(math.log2(room / speed)) + 53)


def horizon_problem(horizon: float, scale: float, sensing_radius: float, speed: float) -> str | None:
    """The message for a horizon the clock cannot resolve for this game (None: fine)."""
    limit = max_horizon(scale, sensing_radius, speed)
    if horizon < limit:
        return None
    return (
        f"run.horizon={horizon!r}: must be below {limit:.6g} for sensing_radius={sensing_radius!r} and a fastest "
        f"defender speed {speed!r} because at clock time t an event time is rounded to ulp(t) and a body at "
        f"that speed is then off by speed * ulp(t); beyond {limit:.6g} that exceeds {CLOCK_BUDGET:g} "
        "sensing_radius (one tenth of the planner's detour clearance) and rounding could hide a flight into "
        "the sensing disc (shorten the horizon, or scale every length up)"
    )
