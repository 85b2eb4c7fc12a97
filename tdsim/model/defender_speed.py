"""A defender of any speed: the pair's game in its own time scale (pure, closed form).

The paper's game fixes the defender's speed at 1 and the intruder's at nu. A pair with defender
speed ``v_d`` and intruder speed ``v_a`` is that game after a change of clock: with
``t' = v_d t`` the defender moves at speed 1 and the intruder at ``nu = v_a / v_d``, on the same
points of the plane. So every spatial object of the pair (Apollonius circle, engagement surface,
capture point, sensing-safe detour) is the speed-1 game's with ``nu = v_a / v_d``, and every
duration is the speed-1 game's divided by ``v_d`` (velocities multiplied by ``v_d``).

`pair_params` is the pair's game; `at_defender_speed` maps a plan solved in the speed-1 game
back to real time. A defender of speed 1 gets its plan unchanged (the same object).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

from tdsim.model import numeric_limits
from tdsim.model.engagement import Engagement, Leg
from tdsim.model.params import GameParams, margin_2b_problem


def pair_params(intruder: GameParams, defender_speed: float, check: bool | None = None) -> GameParams:
    """The pair's game: the intruder's geometry with ``nu = v_a / v_d``.

    ``intruder.speed_ratio`` is the intruder's speed in units of the reference defender speed 1.
    ``check`` (default: the intruder's ``check_assumption``): raise `ParameterError` when the pair
    violates the paper's Assumption (2). nu >= 1 is always refused.
    """
    want = intruder.check_assumption if check is None else check
    if defender_speed == 1.0 and (intruder.check_assumption or not want):
        return intruder
    return replace(intruder, speed_ratio=intruder.speed_ratio / defender_speed, check_assumption=want)


def at_defender_speed(plan: Engagement, defender_speed: float) -> Engagement:
    """A plan of the pair's speed-1 game, in real time for a defender of ``defender_speed``."""
    if defender_speed == 1.0:
        return plan
    s = defender_speed
    legs = tuple(Leg(g.t0 / s, g.t1 / s, g.x0, g.y0, g.x1, g.y1, g.vx * s, g.vy * s) for g in plan.legs)
    return replace(
        plan,
        tau=plan.tau / s,
        capture_duration=plan.capture_duration / s,
        legs=legs,
        tau_infimum=plan.tau_infimum / s,
    )


def check_pairs(
    base: GameParams,
    speeds: Sequence[float],
    intruder_types: Sequence[tuple[float, float]] | None = None,
    check: bool = True,
) -> list[str]:
    """Every (defender, intruder type) pair that violates the paper's Assumption (2), as messages.

    ``intruder_types``: (speed_ratio, sensing_radius) of each intruder type (default: the game's).
    ``check=False``: only 0 < nu < 1 is checked (the scenario's ``game.check_assumption: false``).
    Each message names the defender, the intruder type and the inequality that fails.
    """
    types = [(base.speed_ratio, base.sensing_radius)] if intruder_types is None else list(intruder_types)
    out: list[str] = []
    rt, rho = base.target_radius, base.tsr_width
    for k, v_d in enumerate(speeds):
        for v_a, a in types:
            who = f"defender {k} (speed {v_d!r}) against intruders with speed_ratio={v_a!r}, sensing_radius={a!r}"
            nu = v_a / v_d
            if not 0.0 < nu < 1.0:
                out.append(f"{who}: the pair's nu = v_intruder / v_defender = {nu:.6g} must satisfy 0 < nu < 1")
                continue
            limits = numeric_limits.scale_problems(rt, a, rho, v_a)
            if nu < numeric_limits.MIN_SPEED_RATIO:
                limits.append(numeric_limits.speed_problem(nu, "the pair's nu = v_intruder / v_defender"))
            if limits:  # what double precision cannot resolve: refused with or without the assumptions
                out.extend(f"{who}: {m}" for m in dict.fromkeys(limits))
                continue
            if not check:
                continue
            need = (1.0 + 2.0 * nu / (1.0 - nu * nu)) * a
            if need > rho * (1.0 + 1e-12):
                out.append(
                    f"{who}: Assumption (2a) (1 + 2 nu/(1 - nu^2)) * sensing_radius <= tsr_width fails "
                    f"with nu = {nu:.6g}: {need:.6g} > {rho!r}"
                )
            if nu * rt > rho * (1.0 + 1e-12):
                out.append(
                    f"{who}: Assumption (2b) nu * target_radius <= tsr_width fails with nu = {nu:.6g}: "
                    f"{nu * rt:.6g} > {rho!r}"
                )
            elif need <= rho * (1.0 + 1e-12):
                problem = margin_2b_problem(GameParams(rt, a, rho, nu, check_assumption=False))
                if problem:
                    out.append(f"{who}, the pair's nu = {nu:.6g}: {problem}")
    return out
