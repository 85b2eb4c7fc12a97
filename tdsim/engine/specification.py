"""What one trial is made of: the modelling options, the trial's specification and its result."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Literal

from tdsim.engine.assignment import TeamStrategy
from tdsim.engine.capture_points import DEFAULT_CAPTURE_CANDIDATES, check_capture_point
from tdsim.engine.decisions import Strategy
from tdsim.model.arrivals import ArrivalProcess
from tdsim.model.engagement import PlannerConfig
from tdsim.model.numeric_limits import horizon_problem
from tdsim.model.params import GameParams
from tdsim.model.ring import RING_INSET

OUTCOMES = ("captured", "breached", "escaped", "active")
TIME_TOL = 1e-9
"""The time tolerance at the paper's rho_A = 1 and early in a trial (`tolerances.time_tol` in general:
relative to rho_A, never below what rounding leaves at the clock's time)."""
LENGTH_TOL = 1e-9
"""The graze tolerance at the paper's rho_A = 1 and early in a trial (`tolerances.sensing_tol` in
general): the target senses the defender early only if it comes within rho_A - that tolerance."""


@dataclass(frozen=True, slots=True)
class EngineOptions:
    """Modelling choices the paper leaves open; each default is the paper's reading.

    planner: 'safe' (sensing-safe earliest engagement) or 'eq8' (the paper's Eq. 8
        as written; the physics decides what happens when its path is sensed early).
    first_intruder: 'paper' (closest engagement point, then wait: the rule of
        section IV, first capture at rho_T/nu + 2 gamma rho_A) or 'strategy'.
    idle_stop: where the idle radial run stops: 'guaranteed' (rho_T/nu - r_T, the
        radius Algorithm 2's text and Lemma 2 use), 'center', or 'radius' (at ``idle_radius``).
    idle_radius: the stop radius of ``idle_stop='radius'`` (required then, refused otherwise);
        `TrialSpec` checks 0 <= idle_radius <= the capture circle's radius.
    replan: 'capture' (Algorithm 2: decide after each capture, at arrivals only while
        idle, and when the target's fate changes) or 'arrival' (also re-decide at every
        arrival while still approaching a target, before its full-information phase; an
        explicit hypothesis for the strategy differences of the paper's Figs. 4-5).
    non_target_escape: what a non-target intruder does when its Apollonius circle
        leaves the TSR: 'resume' its radial run (paper: "a rational defender will
        not waste time engaging with an intruder that can escape", so it infers it
        is not the target) or 'escape'.
    breach_run: where an intruder whose Apollonius disc meets the target runs:
        'rational' (the default: the target point in the disc nearest to it,
        `rules.rational_breach_point`) or 'apollonius_center' (r_T u(theta_C), the default before).
    capture_time: 'exact' (the chase to x_p at the bodies' speeds) or 'printed' (a hypothesis:
        the capture completes at the time the section-IV remark's printed formula gives, at the
        same point; both bodies' last legs then fly at the speeds that takes, the defender's
        above its own where the printed time is shorter; `rules.capture_duration_formula`).
    capturable_set: 'solver' (an intruder is capturable when the planner finds an engagement) or
        'interval' (a hypothesis for the orderings of the paper's Figs. 4-5: it must also lie in
        Eq. (7)'s interval |theta_A - theta_D| <= theta_max(r_D, r_A), `geometry.is_capturable`,
        so the strategies choose among that set; the planner still gives the engagement).
    warning_time: w >= 0 (finite): the defender learns each arrival's time, angle and speed
        ratio w time units before it spawns (at time 0 if it spawns before w), as a long-range
        sensor would tell it; deciders see them in ``DecisionContext.announced``
        (`tdsim.engine.announcements`). 0: the paper's game, nothing announced.
    warned_idle: what a warned defender with nothing to capture does (only with warning_time > 0):
        'waiting_point' (fly to the waiting point of the earliest announced arrival, on its ray,
        `tdsim.model.waiting`, and hold there; a team's defenders each wait for a different
        arrival) or 'idle_run' (the idle run, as without a warning).
    capture_point: where an intruder whose capture is inevitable is taken, in its reachable
        capture set (the closed Apollonius disc): 'farthest' (the point farthest from the target,
        Eq. 10), 'lure' (the candidate that makes the defenders' earliest capture of the next
        arrival latest) or a plug-in ``package.module:Class`` (`tdsim.engine.capture_points`).
    capture_candidates: the points of the Apollonius circle 'lure' compares (>= 1; the farthest first).
    record_path, record_intruder_path, record_events: which optional tables to record.
    """

    planner: Literal["safe", "eq8"] = "safe"
    replan: Literal["capture", "arrival"] = "capture"
    first_intruder: Literal["paper", "strategy"] = "paper"
    idle_stop: Literal["guaranteed", "center", "radius"] = "guaranteed"
    non_target_escape: Literal["resume", "escape"] = "resume"
    record_path: bool = False
    record_events: bool = False
    planner_config: PlannerConfig = field(default_factory=PlannerConfig)
    record_intruder_path: bool = False
    breach_run: Literal["apollonius_center", "rational"] = "rational"
    capture_time: Literal["exact", "printed"] = "exact"
    capturable_set: Literal["solver", "interval"] = "solver"
    idle_radius: float | None = None
    warning_time: float = 0.0
    warned_idle: Literal["waiting_point", "idle_run"] = "waiting_point"
    capture_point: str = "farthest"
    capture_candidates: int = DEFAULT_CAPTURE_CANDIDATES

    def __post_init__(self) -> None:
        for name, allowed in (
            ("planner", ("safe", "eq8")),
            ("replan", ("capture", "arrival")),
            ("first_intruder", ("paper", "strategy")),
            ("idle_stop", ("guaranteed", "center", "radius")),
            ("non_target_escape", ("resume", "escape")),
            ("breach_run", ("apollonius_center", "rational")),
            ("capture_time", ("exact", "printed")),
            ("capturable_set", ("solver", "interval")),
            ("warned_idle", ("waiting_point", "idle_run")),
        ):
            v = getattr(self, name)
            if v not in allowed:
                raise ValueError(f"{name}={v!r}: must be one of {', '.join(allowed)}")
        check_capture_point(self.capture_point)
        k = self.capture_candidates
        if isinstance(k, bool) or not isinstance(k, int) or k < 1:
            raise ValueError(f"capture_candidates={k!r}: must be an integer >= 1")
        if self.capture_time == "printed" and self.capture_point != "farthest":
            raise ValueError(
                f"capture_point={self.capture_point!r}: capture_time='printed' is a hypothesis about the farthest "
                "capture point's duration; it needs capture_point='farthest'"
            )
        r = self.idle_radius
        if self.idle_stop == "radius":
            if isinstance(r, bool) or not isinstance(r, (int, float)) or not (math.isfinite(r) and r >= 0):
                raise ValueError(f"idle_radius={r!r}: idle_stop='radius' needs a finite idle_radius >= 0")
        elif r is not None:
            raise ValueError(f"idle_radius={r!r}: given with idle_stop={self.idle_stop!r}; it needs idle_stop='radius'")
        w = self.warning_time
        if isinstance(w, bool) or not isinstance(w, (int, float)) or not (math.isfinite(w) and w >= 0):
            raise ValueError(f"warning_time={w!r}: must be a finite number >= 0 (time units before each arrival)")


ASSIGNMENTS = ("independent", "optimal")
CONTACTS = ("pair", "intersect")
IDLES = ("station", "center", "guaranteed")


@dataclass(frozen=True)
class TeamSpec:
    """The defenders; the default, ``TeamSpec()``, is the paper's game: one defender at the centre.

    size: number of defenders (>= 1).
    start: 'center', 'ring' (evenly spaced on the guaranteed radius of the game's parameters,
        `RING_INSET` inside it, the first at angle 0), a tuple of (x, y) per defender, or 'default' (centre for a team
        of one, ring otherwise).
    speeds: one per defender (default: all 1, the paper's defender speed).
    assignment: 'independent' (each free defender applies the trial's strategy, lowest id
        first), 'optimal' (maximum matching of free defenders to capturable unclaimed intruders,
        ties broken by the smallest total capture time) or a `TeamStrategy` object.
    contact: 'pair' (each contact is decided by that pair's Apollonius circle) or 'intersect'
        (while the intruder senses several defenders, the intersection of their Apollonius discs
        decides: `tdsim.engine.intersection_contacts`).
    idle: where a defender without a target goes: 'station' (its start point), 'center' (a radial
        run to the centre) or 'guaranteed' (a radial run that stops at its guaranteed radius);
        None: the options' ``idle_stop`` for a team of one (today's game), 'station' otherwise.

    A team of one with 'independent' assignment is the paper's single-defender game.
    """

    size: int = 1
    start: str | tuple[tuple[float, float], ...] = "default"
    speeds: tuple[float, ...] | None = None
    assignment: str | TeamStrategy = "independent"
    contact: Literal["pair", "intersect"] = "pair"
    idle: Literal["station", "center", "guaranteed"] | None = None

    def __post_init__(self) -> None:
        n = self.size
        if isinstance(n, bool) or not isinstance(n, int) or n < 1:
            raise ValueError(f"team.size={n!r}: must be an integer >= 1")
        if isinstance(self.start, str):
            if self.start not in ("default", "center", "ring"):
                raise ValueError(f"team.start={self.start!r}: must be 'center', 'ring' or a list of [x, y]")
        else:
            if len(self.start) != n:
                raise ValueError(
                    f"team.start: {len(self.start)} points for team.size={n}: give one [x, y] per defender"
                )
            for k, pt in enumerate(self.start):
                if len(pt) != 2 or not all(isinstance(v, (int, float)) and math.isfinite(v) for v in pt):
                    raise ValueError(f"team.start[{k}]={pt!r}: must be a point [x, y] of finite numbers")
        if self.speeds is not None:
            if len(self.speeds) != n:
                raise ValueError(f"team.speeds: {len(self.speeds)} speeds for team.size={n}: give one per defender")
            for k, v in enumerate(self.speeds):
                if isinstance(v, bool) or not isinstance(v, (int, float)) or not (math.isfinite(v) and v > 0):
                    raise ValueError(f"team.speeds[{k}]={v!r}: must be a finite number > 0")
        if isinstance(self.assignment, str):
            if self.assignment not in ASSIGNMENTS:
                raise ValueError(
                    f"team.assignment={self.assignment!r}: must be one of {', '.join(ASSIGNMENTS)} "
                    "or a team strategy object"
                )
        elif not callable(getattr(self.assignment, "assign", None)):
            raise ValueError(f"team.assignment={self.assignment!r}: a team strategy needs an assign(ctx) method")
        if self.contact not in CONTACTS:
            raise ValueError(f"team.contact={self.contact!r}: must be one of {', '.join(CONTACTS)}")
        if self.idle is not None and self.idle not in IDLES:
            raise ValueError(f"team.idle={self.idle!r}: must be one of {', '.join(IDLES)}")

    @property
    def assignment_name(self) -> str:
        a = self.assignment
        return a if isinstance(a, str) else str(getattr(a, "name", type(a).__name__))

    @property
    def single(self) -> bool:
        """One defender deciding alone with the trial's strategy: today's decision path."""
        return self.size == 1 and self.assignment == "independent"

    def defender_speeds(self) -> tuple[float, ...]:
        return tuple(float(v) for v in self.speeds) if self.speeds is not None else (1.0,) * self.size

    def start_points(self, ring_radius: float) -> tuple[tuple[float, float], ...]:
        """Each defender's start point; the ring is on ``ring_radius`` (the centre if <= 0), `RING_INSET` inside."""
        start = self.start
        if not isinstance(start, str):
            return tuple((float(x), float(y)) for x, y in start)
        if start == "center" or (start == "default" and self.size == 1):
            return ((0.0, 0.0),) * self.size
        r = max(0.0, ring_radius) * (1.0 - RING_INSET)
        return tuple(
            (r * math.cos(2.0 * math.pi * k / self.size), r * math.sin(2.0 * math.pi * k / self.size))
            for k in range(self.size)
        )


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
    team: TeamSpec = field(default_factory=TeamSpec)
    """The defenders (the default: one at the centre, the paper's game)."""

    def __post_init__(self) -> None:
        if not isinstance(self.team, TeamSpec):
            raise ValueError(f"team={self.team!r}: must be a TeamSpec (TeamSpec() is the one-defender game)")
        if not (isinstance(self.horizon, (int, float)) and math.isfinite(self.horizon) and self.horizon > 0):
            raise ValueError(f"horizon={self.horizon!r}: must be a finite number > 0")
        problem = horizon_problem(
            float(self.horizon), self.params.spawn_radius, least_sensing_radius(self.params, self.arrivals),
            max(self.team.defender_speeds()),
        )  # fmt: skip
        if problem:
            raise ValueError(problem)
        source = getattr(self.arrivals, "base", self.arrivals)
        if self.options.warning_time > 0 and getattr(source, "triggered", False):
            raise ValueError(
                f"warning_time={self.options.warning_time!r}: sequential arrivals appear when the last intruder "
                "ends, so no arrival can be announced before it spawns; use warning_time 0"
            )
        angles = getattr(source, "angles", None)
        if self.options.warning_time > 0 and getattr(angles, "chosen_at_spawn", False):
            raise ValueError(
                f"warning_time={self.options.warning_time!r}: these spawn angles are chosen at the spawn "
                f"({type(angles).__name__}), so they cannot be announced before it; use warning_time 0"
            )
        r = self.options.idle_radius
        if r is not None and r > self.params.capture_radius:
            raise ValueError(
                f"idle_radius={r!r}: must be <= the capture circle's radius {self.params.capture_radius!r}"
            )


def least_sensing_radius(params: GameParams, arrivals: ArrivalProcess) -> float:
    """The smallest sensing radius of the trial's intruders (the game's, or its intruder types' least)."""
    types = getattr(arrivals, "types", None)
    if not callable(types):
        return params.sensing_radius
    return min(a for _, a in types(params.speed_ratio, params.sensing_radius))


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
