"""What one trial is made of: the modelling options, the trial's specification and its result."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Literal

from tdsim.engine.decisions import Strategy
from tdsim.model.arrivals import ArrivalProcess
from tdsim.model.engagement import PlannerConfig
from tdsim.model.params import GameParams

OUTCOMES = ("captured", "breached", "escaped", "active")
TIME_TOL = 1e-9
"""Time tolerance: a contact of the target within this of the planned instant is the planned one."""
LENGTH_TOL = 1e-9
"""Length tolerance: the target senses the defender early only if it comes within rho_A - LENGTH_TOL."""


@dataclass(frozen=True, slots=True)
class EngineOptions:
    """Modelling choices the paper leaves open; each default is the paper's reading.

    planner: 'safe' (sensing-safe earliest engagement) or 'eq8' (the paper's Eq. 8
        as written; the physics decides what happens when its path is sensed early).
    first_intruder: 'paper' (closest engagement point, then wait: the rule of
        section IV, first capture at rho_T/nu + 2 gamma rho_A) or 'strategy'.
    idle_stop: where the idle radial run stops: 'guaranteed' (rho_T/nu - r_T, the
        radius Algorithm 2's text and Lemma 2 use) or 'center'.
    replan: 'capture' (Algorithm 2: decide after each capture, at arrivals only while
        idle, and when the target's fate changes) or 'arrival' (also re-decide at every
        arrival while still approaching a target, before its full-information phase; an
        explicit hypothesis for the strategy differences of the paper's Figs. 4-5).
    non_target_escape: what a non-target intruder does when its Apollonius circle
        leaves the TSR: 'resume' its radial run (paper: "a rational defender will
        not waste time engaging with an intruder that can escape", so it infers it
        is not the target) or 'escape'.
    record_path, record_intruder_path, record_events: which optional tables to record.
    """

    planner: Literal["safe", "eq8"] = "safe"
    replan: Literal["capture", "arrival"] = "capture"
    first_intruder: Literal["paper", "strategy"] = "paper"
    idle_stop: Literal["guaranteed", "center"] = "guaranteed"
    non_target_escape: Literal["resume", "escape"] = "resume"
    record_path: bool = False
    record_events: bool = False
    planner_config: PlannerConfig = field(default_factory=PlannerConfig)
    record_intruder_path: bool = False

    def __post_init__(self) -> None:
        for name, allowed in (
            ("planner", ("safe", "eq8")),
            ("replan", ("capture", "arrival")),
            ("first_intruder", ("paper", "strategy")),
            ("idle_stop", ("guaranteed", "center")),
            ("non_target_escape", ("resume", "escape")),
        ):
            v = getattr(self, name)
            if v not in allowed:
                raise ValueError(f"{name}={v!r}: must be one of {', '.join(allowed)}")


@dataclass(frozen=True)
class TrialSpec:
    """Everything one trial needs except its random stream."""

    params: GameParams
    arrivals: ArrivalProcess
    strategy: Strategy
    horizon: float
    options: EngineOptions = field(default_factory=EngineOptions)
    labels: dict[str, Any] = field(default_factory=dict)
    """Columns prepended to every record row (scenario, strategy, weight, period, trial, ...)."""

    def __post_init__(self) -> None:
        if not (isinstance(self.horizon, (int, float)) and math.isfinite(self.horizon) and self.horizon > 0):
            raise ValueError(f"horizon={self.horizon!r}: must be a finite number > 0")


@dataclass
class TrialResult:
    """Columnar records of one trial: table name -> column name -> values."""

    tables: dict[str, dict[str, list[Any]]]
    summary: dict[str, Any]


def outcome_counts(counts: dict[str, int], n: int) -> dict[str, Any]:
    """The trials-table counts of one trial: arrivals, each outcome, capture fraction."""
    return {
        "n_arrived": n,
        "n_captured": counts["captured"],
        "n_breached": counts["breached"],
        "n_escaped": counts["escaped"],
        "n_active": counts["active"],
        "capture_fraction": counts["captured"] / n if n else math.nan,
    }
