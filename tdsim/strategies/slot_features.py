"""The features of one candidate intruder, as a learning agent and a scoring strategy see it.

Defined once here and used by both the environments' observation (`tdsim.envs.observation`)
and strategies that score candidates (`tdsim.strategies.linear_score`), so a policy trained in
the environment plays the same choices as a strategy inside `run_trial`.

One slot (the k-th intruder in its radial run by distance to the target centre, closest first;
ties by intruder id: `ordered`): ``valid`` (1; 0 for padding), ``x``, ``y``, ``radius``
(distance to the target centre), ``distance`` (to the defender), ``in_contact``, ``capturable``,
``tau`` (delay until the planned engagement), ``time_to_capture`` (tau + the capture run),
``time_to_breach`` (breach time of the radial run minus now). The engagement entries of a slot
that is not capturable are zeros.

Bounds (`slot_bounds`) come from the game's geometry: intruders in their radial run lie inside
the spawn circle (radius R = r_T + rho_T); the defender stays within R + 2 rho_A (its engagement
points lie on an intruder's sensing circle, its detours on a polygon circumscribed about it, its
capture points in the TSR); a radial run lasts at most rho_T/nu, and a capture run at most
rho_A/(1 - nu) (the farthest point of the Apollonius circle from the intruder is nu d/(1 - nu)
away at contact distance d = rho_A).
"""

from __future__ import annotations

from collections.abc import Sequence
from operator import attrgetter

from tdsim.engine.decisions import Candidate
from tdsim.model.engagement import Engagement
from tdsim.model.params import GameParams

SLOT_FEATURES = (
    "valid",
    "x",
    "y",
    "radius",
    "distance",
    "in_contact",
    "capturable",
    "tau",
    "time_to_capture",
    "time_to_breach",
)
BOUND_SLACK = 1e-9
"""Relative slack: a value this close outside its bound is rounding and is clamped (`clamp_near`)."""


def defender_reach(params: GameParams) -> float:
    """The largest distance of the defender from the target centre: R + 2 rho_A."""
    return params.spawn_radius + 2.0 * params.sensing_radius


def slot_bounds(params: GameParams) -> tuple[list[float], list[float]]:
    """Lower and upper bound of each entry of `SLOT_FEATURES` (module docstring)."""
    r_spawn = params.spawn_radius
    r_def = defender_reach(params)
    t_run = params.tsr_width / params.speed_ratio
    t_capture = t_run + params.sensing_radius / (1.0 - params.speed_ratio)
    low = [0.0, -r_spawn, -r_spawn, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    high = [1.0, r_spawn, r_spawn, r_spawn, r_spawn + r_def, 1.0, 1.0, t_run, t_capture, t_run]
    return low, high


_SLOT_ORDER = attrgetter("radius", "id")


def ordered(candidates: Sequence[Candidate], max_candidates: int) -> list[Candidate]:
    """The candidates shown in the slots: closest to the target centre first (ties: lower id)."""
    return sorted(candidates, key=_SLOT_ORDER)[:max_candidates]


def slot_values(candidate: Candidate, engagement: Engagement | None, time_to_breach: float) -> list[float]:
    """The raw (unclamped) `SLOT_FEATURES` of one shown candidate; ``engagement`` None: not capturable."""
    x, y = candidate.position
    contact = 1.0 if candidate.in_contact else 0.0
    if engagement is None:
        return [1.0, x, y, candidate.radius, candidate.distance, contact, 0.0, 0.0, 0.0, time_to_breach]
    tau = engagement.tau
    time_to_capture = tau + engagement.capture_duration
    return [1.0, x, y, candidate.radius, candidate.distance, contact, 1.0, tau, time_to_capture, time_to_breach]


def clamp_near(value: float, low: float, high: float) -> float:
    """``value`` clamped to [low, high] if it lies outside by at most `BOUND_SLACK` (relative).

    Rounding at a boundary (a tau equal to the breach time, a position on the spawn circle) must
    not leave the observation Box; anything farther out is a real violation and is kept, so the
    Box check reports it.
    """
    if low <= value <= high:
        return value
    slack = BOUND_SLACK * max(1.0, abs(low), abs(high))
    if low - slack <= value < low:
        return low
    if high < value <= high + slack:
        return high
    return value
