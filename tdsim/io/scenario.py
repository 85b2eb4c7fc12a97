"""Scenario files: YAML validated by pydantic, expanded to a grid of cells.

A scenario names one experiment. Any of the values marked "list ok" may be a
list; the scenario then expands to the cartesian product of cells, each run
for ``run.trials`` trials. Trial i of every cell uses the random stream
``SeedSequence(run.seed).spawn(run.trials)[i]``: a number depends only on
(seed, cell, trial), and cells that share the arrival process see the same
arrivals in the same trial (common random numbers across strategies).

Errors name the dotted path, the value and the rule; nothing is run or
written before the whole file validates. Types are strict (a YAML boolean is not a
number, a string is not a number), the YAML reader refuses files whose aliases expand
past `MAX_YAML_NODES` nodes, and a scenario is capped at ``run.max_cells`` cells and
``run.max_arrivals_per_trial`` arrivals per trial (both overridable in the file).

A scenario naming a strategy by dotted path (``package.module:Class``) runs that code when
it is validated or run, like any Python import: read scenario files from others first.
``parse_scenario(..., trust_code=False)`` does not import such plug-ins; it lists them in
`Plan.plugins`.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from tdsim.engine import EngineOptions, TeamSpec
from tdsim.engine.specification import ASSIGNMENTS
from tdsim.io.records import TABLES
from tdsim.model.arrivals import (
    SEQUENTIAL_ANGLE_LIMIT,
    AngleDistribution,
    ArrivalProcess,
    BatchArrivals,
    PeriodicArrivals,
    PoissonArrivals,
    SequentialArrivals,
    UniformAngles,
    VonMisesAngles,
)
from tdsim.model.defender_speed import check_pairs
from tdsim.model.engagement import PlannerConfig
from tdsim.model.intruder_types import Capability, Choice, Fixed, HeterogeneousArrivals, Uniform
from tdsim.model.params import GameParams, ParameterError


class ScenarioError(ValueError):
    """A scenario file is invalid; the message lists every problem with its dotted path."""


MAX_SCENARIO_BYTES = 1_000_000
"""Largest scenario file read (a scenario is a few hundred bytes)."""

MAX_YAML_NODES = 100_000
"""Largest number of YAML nodes a scenario may expand to, aliases counted at every use
(a few hundred bytes of nested aliases can otherwise expand to gigabytes)."""

MAX_SEED = 2**63
"""Seeds are in [0, 2^63): they are stored in an int64 column."""

DEFAULT_MAX_CELLS = 10_000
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
    distribution: Literal["uniform", "von_mises"] = "uniform"
    mu: Annotated[float, Field(allow_inf_nan=False)] = 0.0
    kappa: Annotated[float, Field(ge=0, allow_inf_nan=False)] = 1.0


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


class DefenderSection(_Model):
    """defender: strategy (list ok), weight (list ok), planner (list ok) and modelling options."""

    strategy: str | list[str] = "weighted_distance"
    weight: Annotated[float, Field(ge=0, le=1)] | list[Annotated[float, Field(ge=0, le=1)]] | None = None
    planner: Planner | list[Planner] = "safe"
    replan: Literal["capture", "arrival"] | list[Literal["capture", "arrival"]] = "capture"
    first_intruder: Literal["paper", "strategy"] = "paper"
    capture_time: Literal["exact", "printed"] = "exact"
    """printed: captures end at the time of the section-IV remark's printed formula (a hypothesis)"""
    idle_stop: Literal["guaranteed", "center", "radius"] = "guaranteed"
    idle_radius: (
        Annotated[float, Field(ge=0, allow_inf_nan=False)]
        | list[Annotated[float, Field(ge=0, allow_inf_nan=False)]]
        | None
    ) = None
    """the stop radius of idle_stop 'radius' (required then); list ok; <= the capture circle's radius"""
    decline_threshold: Annotated[float, Field(gt=0)] | list[Annotated[float, Field(gt=0)]] | None = None
    """strategies that take one (declining): engage only captures ending within it; list ok; .inf ok"""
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

    @field_validator("strategy", "weight", "planner", "replan", "idle_radius", "decline_threshold")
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
    breach_run: Literal["apollonius_center", "rational"] = "apollonius_center"
    """where a breaching intruder runs: r_T u(theta_C), or the nearest target point in its Apollonius disc"""
    speed_ratio: PosFloat | CapabilitySection | None = None
    sensing_radius: PosFloat | CapabilitySection | None = None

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
    ``size`` and ``assignment`` accept lists (sweep keys)."""

    size: Annotated[int, Field(ge=1, le=1000)] | list[Annotated[int, Field(ge=1, le=1000)]] = 1
    start: Literal["center", "ring"] | list[list[float]] | None = None
    speeds: list[PosFloat] | None = None
    assignment: str | list[str] = "independent"
    contact: Literal["pair", "intersect"] = "pair"
    idle: Literal["station", "center", "guaranteed"] | None = None

    @field_validator("size", "assignment")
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
    max_cells: Annotated[int, Field(ge=1)] = DEFAULT_MAX_CELLS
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
                [1] if self.team is None else self.team.size,
                [1] if self.team is None else self.team.assignment,
            )
        )
        if n_cells > self.run.max_cells:
            raise ValueError(
                f"the grid has {n_cells} cells, more than run.max_cells={self.run.max_cells}; "
                "shorten a list or raise run.max_cells"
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


@dataclass(frozen=True)
class Cell:
    """One point of the scenario's grid."""

    index: int
    key: str
    params: GameParams
    arrivals: ArrivalProcess
    arrivals_label: str
    period: float
    strategy: str
    weight: float | None
    options: EngineOptions
    labels: dict[str, Any] = field(default_factory=dict)
    team: TeamSpec | None = None
    """The defenders (None: one at the centre)."""
    strategy_options: tuple[tuple[str, float], ...] = ()
    """Constructor arguments of the strategy beyond the weight (decline_threshold)."""


@dataclass(frozen=True)
class Plan:
    """A validated scenario and its cells."""

    scenario: Scenario
    text: str
    cells: tuple[Cell, ...]
    plugins: tuple[str, ...] = ()
    """the dotted-path strategies the scenario names (imported only when the code is trusted)"""

    @property
    def n_trials(self) -> int:
        return len(self.cells) * self.scenario.run.trials


def _fmt_errors(exc: ValidationError) -> str:
    """One line per problem: dotted path, rule, value (pydantic's union-branch tags dropped)."""
    rows: list[tuple[str, str, Any]] = []
    for e in exc.errors():
        parts = [str(p) for p in e["loc"]]
        # drop union-branch tags such as 'float', 'list[...]', 'literal[...]', 'function-after[...]'
        parts = [
            p
            for p in parts
            if not ("[" in p or p in ("float", "int", "str", "bool", "constrained-float", "constrained-int"))
        ]
        rows.append((".".join(parts) or "<root>", e["msg"].removeprefix("Value error, "), e.get("input")))
    # a value that fails every branch of 'number or list' also fails 'list': keep the real rule
    paths_with_rule = {r[0] for r in rows if not r[1].startswith("Input should be a valid list")}
    lines = []
    for path, msg, val in rows:
        if msg.startswith("Input should be a valid list") and path in paths_with_rule:
            continue
        shown = "{...}" if isinstance(val, dict) else repr(val)
        lines.append(f"  {path}: {msg} (got {shown})")
    return "\n".join(dict.fromkeys(lines))


def load_scenario(path: str | Path, overrides: dict[str, Any] | None = None, *, trust_code: bool = True) -> Plan:
    """Read, validate and expand a scenario file. Raises ScenarioError with every problem."""
    p = Path(path)
    if not p.is_file():
        raise ScenarioError(f"scenario file {str(p)!r} does not exist (or is not a file)")
    try:
        if p.stat().st_size > MAX_SCENARIO_BYTES:
            raise ScenarioError(f"{p}: {p.stat().st_size} bytes, more than a scenario may have ({MAX_SCENARIO_BYTES})")
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioError(f"scenario file {str(p)!r} cannot be read: {exc}") from exc
    return parse_scenario(text, source=str(p), overrides=overrides, trust_code=trust_code)


def _expanded_size(node: yaml.Node, memo: dict[int, int], active: set[int]) -> int:
    """Nodes the document has once every alias is replaced by a copy of its anchor."""
    key = id(node)
    if key in memo:
        return memo[key]
    if key in active:
        raise ScenarioError("an alias refers to a node that contains it (a recursive document)")
    active.add(key)
    size = 1
    if isinstance(node, yaml.SequenceNode):
        size += sum(_expanded_size(child, memo, active) for child in node.value)
    elif isinstance(node, yaml.MappingNode):
        size += sum(_expanded_size(k, memo, active) + _expanded_size(v, memo, active) for k, v in node.value)
    active.discard(key)
    memo[key] = size
    if size > MAX_YAML_NODES:
        raise ScenarioError(f"the document expands to more than {MAX_YAML_NODES} YAML nodes (aliases of aliases?)")
    return size


def read_yaml(text: str, source: str = "<string>") -> Any:
    """``yaml.safe_load``, refusing documents whose aliases expand past `MAX_YAML_NODES` nodes."""
    if len(text) > MAX_SCENARIO_BYTES:
        raise ScenarioError(f"{source}: {len(text)} characters, more than a scenario may have ({MAX_SCENARIO_BYTES})")
    loader = yaml.SafeLoader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        try:
            _expanded_size(node, {}, set())
        except ScenarioError as exc:
            raise ScenarioError(f"{source}: refused: {exc}") from None
        except RecursionError:
            raise ScenarioError(f"{source}: refused: the document nests too deeply") from None
        return loader.construct_document(node)
    except yaml.YAMLError as exc:
        raise ScenarioError(f"{source}: not valid YAML: {exc}") from exc
    finally:
        loader.dispose()


def parse_scenario(
    text: str, source: str = "<string>", overrides: dict[str, Any] | None = None, *, trust_code: bool = True
) -> Plan:
    """Validate and expand scenario YAML text; ``overrides`` maps 'run.trials' etc. to values.

    With ``trust_code=False`` dotted-path strategies are not imported (nothing of theirs runs);
    they are listed in `Plan.plugins` and checked when the plan is run.
    """
    data = read_yaml(text, source)
    if not isinstance(data, dict):
        raise ScenarioError(
            f"{source}: a scenario is a mapping (name:, game:, arrivals:, ...), got {type(data).__name__}"
        )
    for dotted, value in (overrides or {}).items():
        if value is None:
            continue
        node = data
        *head, last = dotted.split(".")
        for h in head:
            node = node.setdefault(h, {})
            if not isinstance(node, dict):
                raise ScenarioError(f"{source}: {h} must be a mapping to override {dotted}")
        node[last] = value
    try:
        sc = Scenario.model_validate(data)
    except ValidationError as exc:
        raise ScenarioError(f"{source}: invalid scenario:\n{_fmt_errors(exc)}") from None
    cells = _expand(sc, source, trust_code)
    canon = yaml.safe_dump(data, sort_keys=False)
    plugins = tuple(dict.fromkeys(s for s in _as_list(sc.defender.strategy) if ":" in s))
    return Plan(sc, canon, cells, plugins)


def _angles(a: AnglesSection) -> AngleDistribution:
    if a.distribution == "uniform":
        return UniformAngles()
    return VonMisesAngles(a.mu, a.kappa)


def _expand(sc: Scenario, source: str, trust_code: bool = True) -> tuple[Cell, ...]:
    g, ar, de = sc.game, sc.arrivals, sc.defender
    rates: list[Any] = (
        [None] if ar.process == "sequential" else _as_list(ar.rate) if ar.process == "poisson" else _as_list(ar.period)
    )
    strategies = _as_list(de.strategy)
    weights: list[float | None] = _as_list(de.weight) if de.weight is not None else [None]
    planners = _as_list(de.planner)
    replans = _as_list(de.replan)
    idle_radii: list[float | None] = _as_list(de.idle_radius) if de.idle_radius is not None else [None]
    thresholds: list[float | None] = _as_list(de.decline_threshold) if de.decline_threshold is not None else [None]
    problems: list[str] = []
    if de.decline_threshold is not None and not any(
        strategy_takes(s, "decline_threshold", trust_code) for s in strategies
    ):
        problems.append(
            f"  defender.decline_threshold: value {de.decline_threshold!r}: no strategy of the scenario "
            f"takes a threshold ({', '.join(strategies)}); use strategy: declining"
        )
    cells: list[Cell] = []
    grid = itertools.product(
        _as_list(g.target_radius),
        _as_list(g.sensing_radius),
        _as_list(g.tsr_width),
        _as_list(g.speed_ratio),
        rates,
        strategies,
        weights,
        planners,
        replans,
        idle_radii,
        thresholds,
        [None] if sc.team is None else _as_list(sc.team.size),
        [None] if sc.team is None else _as_list(sc.team.assignment),
    )
    from tdsim.strategies import make_strategy
    from tdsim.strategies.teams import make_team_strategy

    seen_params: set[tuple[float, float, float, float]] = set()
    for rt, ra, rho, nu, rate, strat, w, planner, replan, idle_r, threshold, size, assignment in grid:
        if threshold is not None and not strategy_takes(strat, "decline_threshold", trust_code):
            if threshold != thresholds[0]:
                continue  # a strategy without a threshold plays once, not once per threshold
            threshold = None
        strategy_options = () if threshold is None else (("decline_threshold", float(threshold)),)
        team: TeamSpec | None = None
        if sc.team is not None:
            tm = sc.team
            try:
                # an untrusted plug-in is not imported (the plan is for inspection): 'independent' stands in
                rule = (
                    assignment
                    if assignment in ASSIGNMENTS
                    else make_team_strategy(assignment)
                    if trust_code
                    else "independent"
                )
                team = TeamSpec(
                    size=size,
                    start="default"
                    if tm.start is None
                    else tm.start
                    if isinstance(tm.start, str)
                    else _points(tm.start),
                    speeds=None if tm.speeds is None else tuple(tm.speeds),
                    assignment=rule,
                    contact=tm.contact,
                    idle=tm.idle,
                )
            except ValueError as exc:
                problems.append(f"  team: {exc}")
                continue
            # with a team, Assumption (2) is checked per (defender, intruder type) pair below
            try:
                params = GameParams(rt, ra, rho, nu, check_assumption=False)
            except ParameterError as exc:
                problems.append(f"  game: {exc}")
                continue
            base_arrivals = sc.intruders.arrivals(PeriodicArrivals(1.0))
            types = (
                base_arrivals.types(nu, ra)
                if isinstance(base_arrivals, HeterogeneousArrivals)
                else [(float(nu), float(ra))]
            )
            bad = check_pairs(params, team.defender_speeds(), types, check=g.check_assumption)
            if bad:
                problems.extend(f"  team: {m}" for m in bad)
                continue
        else:
            try:
                params = GameParams(rt, ra, rho, nu, check_assumption=g.check_assumption)
            except ParameterError as exc:
                pkey = (rt, ra, rho, nu)
                if pkey not in seen_params:
                    problems.append(f"  game: {exc}")
                    seen_params.add(pkey)
                continue
            if sc.intruders.speed_ratio is not None or sc.intruders.sensing_radius is not None:
                het = sc.intruders.arrivals(PeriodicArrivals(1.0))
                assert isinstance(het, HeterogeneousArrivals)
                bad = check_pairs(params, (1.0,), het.types(nu, ra), check=g.check_assumption)
                if bad:
                    problems.extend(f"  intruders: {m}" for m in bad)
                    continue
        try:
            if trust_code or ":" not in strat:
                make_strategy(strat, w, **dict(strategy_options))
        except (ValueError, TypeError) as exc:
            problems.append(f"  defender: {exc}")
            continue
        angles = _angles(ar.angles)
        arrivals: ArrivalProcess
        if ar.process == "periodic":
            arrivals, label, period = PeriodicArrivals(rate, angles), f"periodic(T={rate:g})", rate
        elif ar.process == "batch":
            arrivals, label, period = BatchArrivals(rate, ar.size, angles), f"batch(T={rate:g},n={ar.size})", rate
        elif ar.process == "sequential":
            # the period label of a sequential cell is rho_T/nu, the length of an unopposed game
            arrivals, label, period = (
                SequentialArrivals(ar.count, angles),
                f"sequential(N={ar.count})",
                params.breach_time,
            )
        else:
            arrivals, label, period = PoissonArrivals(rate, angles), f"poisson(rate={rate:g})", 1.0 / rate
        arrivals = sc.intruders.arrivals(arrivals)  # capabilities are drawn after the arrivals
        options = EngineOptions(
            planner=planner,
            replan=replan,
            first_intruder=de.first_intruder,
            idle_stop=de.idle_stop,
            non_target_escape=sc.intruders.non_target_escape,
            breach_run=sc.intruders.breach_run,
            capture_time=de.capture_time,
            record_path="defender_path" in sc.record,
            record_events="events" in sc.record,
            record_intruder_path="intruder_path" in sc.record,
            planner_config=PlannerConfig(de.detour_sides, de.detour_margin),
            idle_radius=None if idle_r is None else float(idle_r),
        )
        if idle_r is not None and idle_r > params.capture_radius:
            problems.append(
                f"  defender.idle_radius: value {idle_r!r}: must be <= the capture circle's radius "
                f"{params.capture_radius!r} (game {params.as_dict()})"
            )
            continue
        desc = {
            "game": params.as_dict(),
            "arrivals": label,
            "angles": ar.angles.model_dump(),
            "strategy": strat,
            "weight": w,
            "planner": planner,
            "first_intruder": de.first_intruder,
            "idle_stop": de.idle_stop,
            "non_target_escape": sc.intruders.non_target_escape,
            "detour": [de.detour_sides, de.detour_margin],
            "horizon": sc.run.horizon,
            "seed": sc.run.seed,
        }
        if replan != "capture":  # options added later enter the key only when set, so keys stay stable
            desc["replan"] = replan
        if idle_r is not None:
            desc["idle_radius"] = float(idle_r)
        if threshold is not None:
            desc["decline_threshold"] = float(threshold)
        if de.capture_time != "exact":
            desc["capture_time"] = de.capture_time
        if sc.intruders.breach_run != "apollonius_center":
            desc["breach_run"] = sc.intruders.breach_run
        if sc.team is not None:
            desc["team"] = {**sc.team.model_dump(), "size": size, "assignment": assignment}
        for cap in ("speed_ratio", "sensing_radius"):
            v = getattr(sc.intruders, cap)
            if v is not None:
                desc[f"intruders.{cap}"] = v if isinstance(v, (int, float)) else v.model_dump()
        key = hashlib.sha1(json.dumps(desc, sort_keys=True).encode()).hexdigest()[:12]
        cells.append(
            Cell(
                len(cells),
                key,
                params,
                arrivals,
                label,
                float(period),
                strat,
                None if w is None else float(w),
                options,
                team=team,
                strategy_options=strategy_options,
            )
        )
    if problems:
        raise ScenarioError(f"{source}: invalid scenario:\n" + "\n".join(dict.fromkeys(problems)))
    keys = [c.key for c in cells]
    if len(set(keys)) != len(keys):
        raise ScenarioError(f"{source}: invalid scenario:\n  the grid repeats a cell (duplicate list values)")
    return tuple(cells)


def strategy_takes(name: str, argument: str, trust_code: bool = True) -> bool:
    """Whether the strategy's constructor takes ``argument`` (an untrusted plug-in: False, unimported)."""
    if ":" in name and not trust_code:
        return False
    from tdsim.strategies.registry import factory_takes

    return factory_takes(name, argument)


def weight_or_nan(w: float | None) -> float:
    return math.nan if w is None else w


def _points(rows: list[list[float]]) -> tuple[tuple[float, float], ...]:
    """team.start as points; a row that is not [x, y] is refused by `TeamSpec` with its index."""
    return tuple(tuple(r) for r in rows)  # type: ignore[misc]
