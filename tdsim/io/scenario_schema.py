"""The scenario file's schema: pydantic sections, each field with its rule, and the limits.

`tdsim.io.scenario` reads a file against `Scenario` and expands it into cells; this module says
what a valid file is. Errors name the dotted path, the value and the rule.
"""

from __future__ import annotations

import math
import re
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from tdsim.engine.capture_points import DEFAULT_CAPTURE_CANDIDATES, check_capture_point
from tdsim.engine.specification import ASSIGNMENTS
from tdsim.io.records import TABLES
from tdsim.model.arrivals import (
    SEQUENTIAL_ANGLE_LIMIT,
    AdversarialAngles,
    ArrivalProcess,
)
from tdsim.model.intruder_types import Capability, Choice, Fixed, HeterogeneousArrivals, Uniform


class ScenarioError(ValueError):
    """A scenario file is invalid; the message lists every problem with its dotted path."""


MAX_SCENARIO_BYTES = 1_000_000
"""Largest scenario file read (a scenario is a few hundred bytes)."""

MAX_YAML_NODES = 100_000
"""Largest number of YAML nodes a scenario may expand to, aliases counted at every use
(a few hundred bytes of nested aliases can otherwise expand to gigabytes)."""

MAX_SEED = 2**63
"""Seeds are in [0, 2^63): they are stored in an int64 column."""

MAX_YAML_DEPTH = 50
"""Deepest nesting of a scenario document (a scenario needs four or five levels; a reader that
recursed through thousands of levels once crashed)."""

DEFAULT_MAX_CELLS = 10_000
MAX_CELLS_CEILING = 100_000
"""The largest run.max_cells accepted: validating 10^6 cells took two minutes and 1 GB; split
such a sweep into several scenarios."""
DEFAULT_MAX_ARRIVALS_PER_TRIAL = 1_000_000

_DOTTED_PATH = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*:[A-Za-z_][A-Za-z0-9_]*$")


PosFloat = Annotated[float, Field(gt=0, allow_inf_nan=False)]


def _as_list(v: Any) -> list[Any]:
    return list(v) if isinstance(v, (list, tuple)) else [v]


def _nonempty_list(v: Any) -> Any:
    if isinstance(v, list) and not v:
        raise ValueError("empty list: give at least one value")
    return v


class _Model(BaseModel):
    # strict: YAML's yes/on/true are booleans, never numbers; "4" is a string, never a number
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)


class GameSection(_Model):
    """game: the four parameters (each: number or list of numbers)."""

    target_radius: PosFloat | list[PosFloat] = 4.0
    sensing_radius: PosFloat | list[PosFloat] = 1.0
    tsr_width: PosFloat | list[PosFloat] = 5.0
    speed_ratio: float | list[float] = 0.75
    check_assumption: bool = True

    @field_validator("speed_ratio")
    @classmethod
    def _nu(cls, v: float | list[float]) -> float | list[float]:
        for x in _as_list(v):
            if not (isinstance(x, (int, float)) and 0.0 < x < 1.0):
                raise ValueError(f"value {x!r}: must satisfy 0 < speed_ratio < 1")
        return v

    @field_validator("target_radius", "sensing_radius", "tsr_width", "speed_ratio")
    @classmethod
    def _nonempty(cls, v: Any) -> Any:
        return _nonempty_list(v)


class AnglesSection(_Model):
    """arrivals.angles: uniform, von_mises (mu, kappa) or adversarial (candidates: the worst of K angles)."""

    distribution: Literal["uniform", "von_mises", "adversarial"] = "uniform"
    mu: Annotated[float, Field(allow_inf_nan=False)] = 0.0
    kappa: Annotated[float, Field(ge=0, allow_inf_nan=False)] = 1.0
    candidates: Annotated[int, Field(ge=1, le=100_000)] | None = None
    """adversarial: how many equally spaced angles the spawn chooses among (default 360)"""

    @model_validator(mode="after")
    def _candidates_only_adversarial(self) -> AnglesSection:
        if self.candidates is not None and self.distribution != "adversarial":
            raise ValueError(f"'candidates' is an option of distribution 'adversarial', not of {self.distribution!r}")
        return self

    def key_fields(self) -> dict[str, Any]:
        """The fields a cell's key hashes: the first three always (keys recorded before 'adversarial'
        existed stay valid), 'candidates' only for adversarial angles."""
        out: dict[str, Any] = {"distribution": self.distribution, "mu": self.mu, "kappa": self.kappa}
        if self.distribution == "adversarial":
            out["candidates"] = AdversarialAngles().candidates if self.candidates is None else self.candidates
        return out


class ArrivalsSection(_Model):
    """arrivals: process periodic (period), poisson (rate), batch (period, size) or sequential (count)."""

    process: Literal["periodic", "poisson", "batch", "sequential"] = "periodic"
    period: PosFloat | list[PosFloat] | None = None
    rate: PosFloat | list[PosFloat] | None = None
    size: Annotated[int, Field(ge=1)] = 2
    count: Annotated[int, Field(ge=1)] | None = None
    """sequential: the trial ends when this many intruders have ended (absent: at the horizon)"""
    angles: AnglesSection = AnglesSection()

    @field_validator("period", "rate")
    @classmethod
    def _nonempty(cls, v: Any) -> Any:
        return _nonempty_list(v)

    @model_validator(mode="after")
    def _needs(self) -> ArrivalsSection:
        if self.process == "sequential" and (self.period is not None or self.rate is not None):
            raise ValueError(
                "process 'sequential' takes neither 'period' nor 'rate': the next intruder appears when the last ends"
            )
        if self.process != "sequential" and self.count is not None:
            raise ValueError(f"'count' is an option of process 'sequential', not of {self.process!r}")
        if self.process in ("periodic", "batch") and self.period is None:
            raise ValueError(f"process {self.process!r} needs 'period' (a number > 0 or a list)")
        if self.process == "poisson" and self.rate is None:
            raise ValueError("process 'poisson' needs 'rate' (a number > 0 or a list)")
        if self.process == "poisson" and self.period is not None:
            raise ValueError("process 'poisson' takes 'rate', not 'period'")
        if self.process not in ("poisson", "sequential") and self.rate is not None:
            raise ValueError(f"process {self.process!r} takes 'period', not 'rate'")
        if isinstance(self.period, list) and not self.period:
            raise ValueError("period: empty list")
        return self


Planner = Literal["safe", "eq8"]
WarnedIdle = Literal["waiting_point", "idle_run"]


class DefenderSection(_Model):
    """defender: strategy (list ok), weight (list ok), planner (list ok) and modelling options."""

    strategy: str | list[str] = "weighted_distance"
    weight: Annotated[float, Field(ge=0, le=1)] | list[Annotated[float, Field(ge=0, le=1)]] | None = None
    planner: Planner | list[Planner] = "safe"
    replan: Literal["capture", "arrival"] | list[Literal["capture", "arrival"]] = "capture"
    first_intruder: Literal["paper", "strategy"] = "paper"
    capture_time: Literal["exact", "printed"] = "exact"
    """printed: captures end at the time of the section-IV remark's printed formula (a hypothesis)"""
    capturable_set: Literal["solver", "interval"] = "solver"
    """interval: a candidate must also lie in Eq. (7)'s interval (a hypothesis for Figs. 4-5's orderings)"""
    idle_stop: Literal["guaranteed", "center", "radius"] = "guaranteed"
    idle_radius: (
        Annotated[float, Field(ge=0, allow_inf_nan=False)]
        | list[Annotated[float, Field(ge=0, allow_inf_nan=False)]]
        | None
    ) = None
    """the stop radius of idle_stop 'radius' (required then); list ok; <= the capture circle's radius"""
    decline_threshold: Annotated[float, Field(gt=0)] | list[Annotated[float, Field(gt=0)]] | None = None
    """strategies that take one (declining): engage only captures ending within it; list ok; .inf ok"""
    warning_time: (
        Annotated[float, Field(ge=0, allow_inf_nan=False)] | list[Annotated[float, Field(ge=0, allow_inf_nan=False)]]
    ) = 0.0
    """the defender learns each arrival's time and angle this long before it spawns; list ok"""
    warned_idle: WarnedIdle | list[WarnedIdle] = "waiting_point"
    """with a warning time and nothing to capture: fly to an announced arrival's waiting point, or the idle run"""
    detour_sides: Annotated[int, Field(ge=16, le=4096)] = 256
    detour_margin: Annotated[float, Field(gt=0, lt=1e-2)] = 1e-6

    @field_validator("strategy")
    @classmethod
    def _known(cls, v: str | list[str]) -> str | list[str]:
        from tdsim.strategies import registered

        for s in _as_list(v):
            if ":" in s and not _DOTTED_PATH.match(s):
                raise ValueError(f"value {s!r}: a dotted path must look like package.module:Class")
            if ":" not in s and s not in registered():
                raise ValueError(
                    f"value {s!r}: unknown strategy; registered: {', '.join(registered())} "
                    "(or a dotted path package.module:Class)"
                )
        return v

    @model_validator(mode="after")
    def _idle_radius_iff_radius(self) -> DefenderSection:
        if self.idle_stop == "radius" and self.idle_radius is None:
            raise ValueError("idle_stop 'radius' needs idle_radius (a number >= 0 or a list)")
        if self.idle_stop != "radius" and self.idle_radius is not None:
            raise ValueError(f"idle_radius={self.idle_radius!r} needs idle_stop 'radius' (got {self.idle_stop!r})")
        return self

    @field_validator(
        "strategy", "weight", "planner", "replan", "idle_radius", "decline_threshold", "warning_time", "warned_idle"
    )
    @classmethod
    def _nonempty(cls, v: Any) -> Any:
        return _nonempty_list(v)

    @field_validator("detour_sides")
    @classmethod
    def _even(cls, v: int) -> int:
        if v % 2:
            raise ValueError(f"value {v!r}: must be even")
        return v


class CapabilitySection(_Model):
    """An intruder capability drawn per arrival: {distribution: choice, values, p} or
    {distribution: uniform, low, high}."""

    distribution: Literal["choice", "uniform"]
    values: list[PosFloat] | None = None
    p: list[Annotated[float, Field(ge=0, allow_inf_nan=False)]] | None = None
    low: PosFloat | None = None
    high: PosFloat | None = None

    @model_validator(mode="after")
    def _needs(self) -> CapabilitySection:
        if self.distribution == "choice":
            if not self.values or self.p is None or self.low is not None or self.high is not None:
                raise ValueError("distribution 'choice' takes 'values' and 'p' (one probability per value)")
            if len(self.p) != len(self.values):
                raise ValueError(f"p: {len(self.p)} probabilities for {len(self.values)} values: give one per value")
            if abs(sum(self.p) - 1.0) > 1e-9:
                raise ValueError(f"p={self.p!r}: probabilities must sum to 1 (they sum to {sum(self.p)!r})")
        else:
            if self.low is None or self.high is None or self.values is not None or self.p is not None:
                raise ValueError("distribution 'uniform' takes 'low' and 'high'")
            if self.low > self.high:
                raise ValueError(f"low={self.low!r} > high={self.high!r}: must have low <= high")
        return self

    def capability(self) -> Capability:
        if self.distribution == "choice":
            assert self.values is not None and self.p is not None
            return Choice(tuple(self.values), tuple(self.p))
        assert self.low is not None and self.high is not None
        return Uniform(self.low, self.high)


class IntrudersSection(_Model):
    """intruders: the non-target rule, and each intruder's own speed ratio and sensing radius
    (a number, or a distribution drawn per arrival from the trial's stream after its arrivals)."""

    non_target_escape: Literal["resume", "escape"] = "resume"
    breach_run: Literal["apollonius_center", "rational"] = "rational"
    """where a breaching intruder runs: the nearest target point in its Apollonius disc (default), or r_T u(theta_C)"""
    speed_ratio: PosFloat | CapabilitySection | None = None
    sensing_radius: PosFloat | CapabilitySection | None = None
    capture_point: str | list[str] = "farthest"
    """where an intruder whose capture is inevitable is taken: farthest, lure or package.module:Class; list ok"""
    capture_candidates: Annotated[int, Field(ge=1, le=4096)] = DEFAULT_CAPTURE_CANDIDATES
    """the points of the Apollonius circle lure compares, the farthest first"""

    @field_validator("capture_point")
    @classmethod
    def _capture_point(cls, v: str | list[str]) -> str | list[str]:
        _nonempty_list(v)
        for x in _as_list(v):
            check_capture_point(x)
        return v

    @field_validator("speed_ratio")
    @classmethod
    def _below_one(cls, v: float | CapabilitySection | None) -> float | CapabilitySection | None:
        xs = [v] if isinstance(v, (int, float)) else [] if v is None else [*(v.values or []), v.low, v.high]
        for x in xs:
            if x is not None and not 0.0 < x < 1.0:
                raise ValueError(f"value {x!r}: must satisfy 0 < speed_ratio < 1 (in units of defender speed 1)")
        return v

    def arrivals(self, base: ArrivalProcess) -> ArrivalProcess:
        if self.speed_ratio is None and self.sensing_radius is None:
            return base
        return HeterogeneousArrivals(base, _capability(self.speed_ratio), _capability(self.sensing_radius))


def _capability(v: float | CapabilitySection | None) -> Capability | None:
    if v is None:
        return None
    return Fixed(float(v)) if isinstance(v, (int, float)) else v.capability()


class TeamSection(_Model):
    """team: the defenders (absent: one defender at the centre, the paper's game).
    ``size``, ``assignment`` and ``contact`` accept lists (sweep keys)."""

    size: Annotated[int, Field(ge=1, le=1000)] | list[Annotated[int, Field(ge=1, le=1000)]] = 1
    start: Literal["center", "ring"] | list[list[float]] | None = None
    speeds: list[PosFloat] | None = None
    assignment: str | list[str] = "independent"
    contact: Literal["pair", "intersect"] | list[Literal["pair", "intersect"]] = "pair"
    idle: Literal["station", "center", "guaranteed"] | None = None

    @field_validator("size", "assignment", "contact")
    @classmethod
    def _nonempty(cls, v: Any) -> Any:
        return _nonempty_list(v)

    @field_validator("assignment")
    @classmethod
    def _known(cls, v: str | list[str]) -> str | list[str]:
        for a in _as_list(v):
            if a not in ASSIGNMENTS and not _DOTTED_PATH.match(a):
                raise ValueError(
                    f"value {a!r}: must be one of {', '.join(ASSIGNMENTS)} or a dotted path package.module:Class"
                )
        return v


class RunSection(_Model):
    horizon: PosFloat = 1000.0
    trials: Annotated[int, Field(ge=1, le=10_000_000)] = 10
    seed: Annotated[int, Field(ge=0, lt=MAX_SEED)] = 2023
    chunk: Annotated[int, Field(ge=1)] | None = None
    """trials per task and per output file (default: adaptive)"""
    lockstep: bool = True
    """run cells that differ only in a pure strategy together on shared games (same results, less time)"""
    max_cells: Annotated[int, Field(ge=1, le=MAX_CELLS_CEILING)] = DEFAULT_MAX_CELLS
    """refuse a grid of more cells (a typo in a list can otherwise ask for years of work)"""
    max_arrivals_per_trial: Annotated[int, Field(ge=1)] = DEFAULT_MAX_ARRIVALS_PER_TRIAL
    """refuse a horizon and arrival rate that ask for more arrivals per trial (expected, for Poisson)"""


class Scenario(_Model):
    """A whole scenario file."""

    name: Annotated[str, Field(min_length=1, max_length=100, pattern=r"^[A-Za-z0-9_.-]+$")]
    description: str = ""
    game: GameSection = GameSection()
    arrivals: ArrivalsSection
    defender: DefenderSection = DefenderSection()
    intruders: IntrudersSection = IntrudersSection()
    team: TeamSection | None = None
    run: RunSection = RunSection()
    record: list[str] = Field(default_factory=lambda: ["trials", "intruders"])

    @field_validator("name")
    @classmethod
    def _not_a_relative_folder(cls, v: str) -> str:
        if v in (".", ".."):
            raise ValueError(f"value {v!r}: a name may not be '.' or '..' (it names the output folder)")
        return v

    @model_validator(mode="after")
    def _caps(self) -> Scenario:
        g, ar, de = self.game, self.arrivals, self.defender
        n_cells = math.prod(
            len(_as_list(x))
            for x in (
                g.target_radius,
                g.sensing_radius,
                g.tsr_width,
                g.speed_ratio,
                ar.rate if ar.process == "poisson" else [None] if ar.process == "sequential" else ar.period,
                de.strategy,
                [None] if de.weight is None else de.weight,
                de.planner,
                de.replan,
                de.warning_time,
                de.warned_idle,
                [1] if self.team is None else self.team.size,
                [1] if self.team is None else self.team.assignment,
                [1] if self.team is None else self.team.contact,
                self.intruders.capture_point,
            )
        )
        if self.defender.capture_time == "printed" and any(
            c != "farthest" for c in _as_list(self.intruders.capture_point)
        ):
            raise ValueError(
                "defender.capture_time 'printed' is a hypothesis about the farthest capture point's duration; "
                f"it needs intruders.capture_point 'farthest' (got {self.intruders.capture_point!r})"
            )
        if n_cells > self.run.max_cells:
            raise ValueError(
                f"the grid has {n_cells} cells, more than run.max_cells={self.run.max_cells}; "
                "shorten a list or raise run.max_cells"
            )
        if ar.angles.distribution == "adversarial" and any(w > 0 for w in _as_list(de.warning_time)):
            raise ValueError(
                f"defender.warning_time={de.warning_time!r}: adversarial angles are chosen at each spawn, so none "
                "can be announced before it; use warning_time 0 or another angle distribution"
            )
        if ar.process == "sequential" and any(w > 0 for w in _as_list(de.warning_time)):
            raise ValueError(
                f"defender.warning_time={de.warning_time!r}: sequential arrivals appear when the last intruder "
                "ends, so none can be announced before it spawns; use warning_time 0 or another process"
            )
        if ar.process == "sequential":
            per_trial = float(SEQUENTIAL_ANGLE_LIMIT if ar.count is None else ar.count)
        elif ar.process == "poisson":
            per_trial = self.run.horizon * max(_as_list(ar.rate))
        else:
            per_trial = (self.run.horizon / min(_as_list(ar.period)) + 1) * (ar.size if ar.process == "batch" else 1)
        if per_trial > self.run.max_arrivals_per_trial:
            raise ValueError(
                f"a trial would have about {per_trial:.3g} arrivals (run.horizon={self.run.horizon:g}), more than "
                f"run.max_arrivals_per_trial={self.run.max_arrivals_per_trial}; shorten the horizon or raise the cap"
            )
        return self

    @field_validator("record")
    @classmethod
    def _tables(cls, v: list[str]) -> list[str]:
        for t in v:
            if t not in TABLES:
                raise ValueError(f"value {t!r}: unknown table; choose from {', '.join(TABLES)}")
        if "trials" not in v:
            v = ["trials", *v]
        return list(dict.fromkeys(v))
