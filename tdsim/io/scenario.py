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

import difflib
import hashlib
import itertools
import json
import math
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, ValidationError

from tdsim.engine import EngineOptions, TeamSpec
from tdsim.engine.specification import ASSIGNMENTS
from tdsim.io.scenario_schema import (  # noqa: F401  (re-exported: the schema is part of this module's API)
    DEFAULT_MAX_ARRIVALS_PER_TRIAL,
    DEFAULT_MAX_CELLS,
    MAX_CELLS_CEILING,
    MAX_SCENARIO_BYTES,
    MAX_SEED,
    MAX_YAML_DEPTH,
    MAX_YAML_NODES,
    AnglesSection,
    ArrivalsSection,
    CapabilitySection,
    DefenderSection,
    GameSection,
    IntrudersSection,
    RunSection,
    Scenario,
    ScenarioError,
    TeamSection,
    _as_list,
)
from tdsim.io.scenario_yaml import read_yaml
from tdsim.model.arrivals import (
    AdversarialAngles,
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
from tdsim.model.intruder_types import HeterogeneousArrivals
from tdsim.model.numeric_limits import horizon_problem
from tdsim.model.params import GameParams, ParameterError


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
    team: TeamSpec = field(default_factory=TeamSpec)
    """The defenders (the default: one at the centre)."""
    strategy_options: tuple[tuple[str, float], ...] = ()
    """Constructor arguments of the strategy beyond the weight (decline_threshold)."""
    sweep: tuple[tuple[str, Any], ...] = ()
    """This cell's value of every key that sweeps (``("arrivals.period", 2.0)``, ...)."""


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


MAX_PROBLEMS_SHOWN = 10
"""An error lists this many problems, then how many more there are."""


def summarise(lines: list[str], limit: int = MAX_PROBLEMS_SHOWN) -> str:
    """The first ``limit`` distinct lines, then a count of the others (a 10^4-cell sweep has 10^4)."""
    distinct = list(dict.fromkeys(lines))
    if len(distinct) <= limit:
        return "\n".join(distinct)
    rest = len(distinct) - limit
    return "\n".join([*distinct[:limit], f"  ... and {rest} more problem{'s' if rest > 1 else ''} like these"])


def shown(value: Any, width: int = 100) -> str:
    """A value as an error shows it: lists of more than six items and long texts shortened."""
    if isinstance(value, dict):
        return "{...}"
    if isinstance(value, (list, tuple)) and len(value) > 6:
        head = ", ".join(shown(v, 20) for v in value[:3])
        return f"[{head}, ... ({len(value)} values)]"
    text = repr(value)
    return text if len(text) <= width else text[: width - 5] + " ...'"


def _model_in(annotation: Any) -> type[BaseModel] | None:
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    for arg in typing.get_args(annotation):
        found = _model_in(arg)
        if found is not None:
            return found
    return None


def _known_keys(path: list[str]) -> list[str]:
    """The keys the section at ``path`` takes (empty when the path is not a section)."""
    model: type[BaseModel] = Scenario
    for part in path:
        if part == model.__name__:
            continue
        field_info = model.model_fields.get(part)
        sub = None if field_info is None else _model_in(field_info.annotation)
        if sub is None:
            if part[:1].isupper():  # a union branch's tag (a section's class name)
                continue
            return []
        model = sub
    return list(model.model_fields)


def _did_you_mean(path: list[str]) -> str:
    """For an unknown key: the nearest known key, or the keys its section takes."""
    known = _known_keys(path[:-1])
    close = difflib.get_close_matches(path[-1], known, n=1, cutoff=0.6)
    if close:
        return f"; did you mean {close[0]}?"
    section = ".".join(path[:-1]) or "a scenario"
    return f"; {section} takes {', '.join(known)}" if known else ""


def _fmt_errors(exc: ValidationError) -> str:
    """One line per problem: dotted path, rule, value (pydantic's union-branch tags dropped);
    an unknown key names the nearest known one."""
    rows: list[tuple[str, str, Any, str]] = []
    for e in exc.errors():
        raw = [str(p) for p in e["loc"]]
        # drop union-branch tags such as 'float', 'list[...]', 'literal[...]', 'function-after[...]'
        parts = [
            p
            for p in raw
            if not ("[" in p or p in ("float", "int", "str", "bool", "constrained-float", "constrained-int"))
            and not (p[:1].isupper() and p.endswith("Section"))
        ]
        hint = _did_you_mean(parts) if e["type"] == "extra_forbidden" else ""
        rows.append((".".join(parts) or "<root>", e["msg"].removeprefix("Value error, "), e.get("input"), hint))
    # a value that fails every branch of 'number or list' also fails 'list': keep the real rule
    paths_with_rule = {r[0] for r in rows if not r[1].startswith("Input should be a valid list")}
    # a list whose items fail also fails the 'number' branch: keep the items' rules
    paths_with_items = {r[0].rsplit(".", 1)[0] for r in rows if r[0].rsplit(".", 1)[-1].isdigit()}
    lines = []
    for path, msg, val, hint in rows:
        if msg.startswith("Input should be a valid list") and path in paths_with_rule:
            continue
        if isinstance(val, list) and path in paths_with_items and msg.startswith("Input should be a valid"):
            continue
        lines.append(f"  {path}: {msg} (got {shown(val)}){hint}")
    return summarise(lines)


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
    named = [*_as_list(sc.defender.strategy), *_as_list(sc.intruders.capture_point)]
    plugins = tuple(dict.fromkeys(s for s in named if ":" in s))
    return Plan(sc, canon, cells, plugins)


def _angles(a: AnglesSection) -> AngleDistribution:
    if a.distribution == "uniform":
        return UniformAngles()
    if a.distribution == "adversarial":
        return AdversarialAngles(**({} if a.candidates is None else {"candidates": a.candidates}))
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
    warning_times: list[float] = _as_list(de.warning_time)
    warned_idles: list[str] = _as_list(de.warned_idle)
    problems: list[str] = []
    if de.decline_threshold is not None and not any(
        strategy_takes(s, "decline_threshold", trust_code) for s in strategies
    ):
        problems.append(
            f"  defender.decline_threshold: value {de.decline_threshold!r}: no strategy of the scenario "
            f"takes a threshold ({', '.join(strategies)}); use strategy: declining"
        )
    problems.extend(_repeated_values(sc))
    if trust_code:  # a capture-point plug-in is imported and constructed once, here, to check it
        from tdsim.engine.capture_points import CAPTURE_POINTS, load_plugin

        for name in _as_list(sc.intruders.capture_point):
            if name not in CAPTURE_POINTS:
                try:
                    load_plugin(name)
                except ValueError as exc:
                    problems.append(f"  intruders.capture_point: {exc}")
    cells: list[Cell] = []
    # typed as Any: a product of 17 iterables of mixed types has no useful static type
    grid: Any = itertools.product(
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
        warning_times,
        warned_idles,
        [None] if sc.team is None else _as_list(sc.team.size),
        [None] if sc.team is None else _as_list(sc.team.assignment),
        [None] if sc.team is None else _as_list(sc.team.contact),
        _as_list(sc.intruders.capture_point),
    )
    from tdsim.strategies import make_strategy
    from tdsim.strategies.teams import make_team_strategy

    seen_params: set[tuple[float, float, float, float]] = set()
    problems_seen: set[str] = set()
    for values in grid:
        *game_axes, size, assignment, contact, cpoint = values
        rt, ra, rho, nu, rate, strat, w, planner, replan, idle_r, threshold, warning, warned = game_axes
        if warning == 0 and warned != warned_idles[0]:
            continue  # without a warning the rule never applies: the game plays once, not once per rule
        if threshold is not None and not strategy_takes(strat, "decline_threshold", trust_code):
            if threshold != thresholds[0]:
                continue  # a strategy without a threshold plays once, not once per threshold
            threshold = None
        strategy_options = () if threshold is None else (("decline_threshold", float(threshold)),)
        team = TeamSpec()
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
                    contact=contact,
                    idle=tm.idle,
                )
            except ValueError as exc:
                problems.append(f"  {exc}" if str(exc).startswith("team.") else f"  team: {exc}")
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
        kinds = sc.intruders.arrivals(PeriodicArrivals(1.0))
        radii = [a for _, a in kinds.types(nu, ra)] if isinstance(kinds, HeterogeneousArrivals) else [ra]
        late = horizon_problem(sc.run.horizon, params.spawn_radius, min(radii), max(team.defender_speeds()))
        if late:
            if late not in problems_seen:
                problems.append(f"  {late}")
                problems_seen.add(late)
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
            arrivals, label, period = PeriodicArrivals(rate, angles), f"periodic(T={_exact(rate)})", rate
        elif ar.process == "batch":
            arrivals, label, period = BatchArrivals(rate, ar.size, angles), f"batch(T={_exact(rate)},n={ar.size})", rate
        elif ar.process == "sequential":
            # the period label of a sequential cell is rho_T/nu, the length of an unopposed game
            arrivals, label, period = (
                SequentialArrivals(ar.count, angles),
                f"sequential(N={ar.count})",
                params.breach_time,
            )
        else:
            arrivals, label, period = PoissonArrivals(rate, angles), f"poisson(rate={_exact(rate)})", 1.0 / rate
        arrivals = sc.intruders.arrivals(arrivals)  # capabilities are drawn after the arrivals
        options = EngineOptions(
            planner=planner,
            replan=replan,
            first_intruder=de.first_intruder,
            idle_stop=de.idle_stop,
            non_target_escape=sc.intruders.non_target_escape,
            breach_run=sc.intruders.breach_run,
            capture_time=de.capture_time,
            capturable_set=de.capturable_set,
            record_path="defender_path" in sc.record,
            record_events="events" in sc.record,
            record_intruder_path="intruder_path" in sc.record,
            planner_config=PlannerConfig(de.detour_sides, de.detour_margin),
            idle_radius=None if idle_r is None else float(idle_r),
            warning_time=float(warning) + 0.0,
            warned_idle=warned,
            capture_point=cpoint,
            capture_candidates=sc.intruders.capture_candidates,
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
            "angles": ar.angles.key_fields(),
            "strategy": strat,
            "weight": None if w is None else w + 0.0,  # + 0.0: -0.0 and 0.0 are one weight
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
            desc["idle_radius"] = float(idle_r) + 0.0
        if threshold is not None:
            desc["decline_threshold"] = float(threshold)
        if warning != 0:
            desc["warning_time"] = float(warning)
            if warned != "waiting_point":
                desc["warned_idle"] = warned
        if de.capture_time != "exact":
            desc["capture_time"] = de.capture_time
        if de.capturable_set != "solver":
            desc["capturable_set"] = de.capturable_set
        # the old default stays out of the key, so results recorded before the default became
        # 'rational' keep their key and are never resumed as rational ones
        if sc.intruders.breach_run != "apollonius_center":
            desc["breach_run"] = sc.intruders.breach_run
        if cpoint != "farthest":
            desc["capture_point"] = cpoint
            if cpoint == "lure":
                desc["capture_candidates"] = sc.intruders.capture_candidates
        if sc.team is not None:
            desc["team"] = {**sc.team.model_dump(), "size": size, "assignment": assignment, "contact": contact}
        for cap in ("speed_ratio", "sensing_radius"):
            v = getattr(sc.intruders, cap)
            if v is not None:
                desc[f"intruders.{cap}"] = v if isinstance(v, (int, float)) else v.model_dump()
        key = hashlib.sha1(json.dumps(desc, sort_keys=True).encode()).hexdigest()[:12]
        swept = tuple(values)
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
                sweep=_sweep(ar.process, swept),
            )
        )
    if problems:
        raise ScenarioError(f"{source}: invalid scenario:\n" + summarise(problems))
    keys = [c.key for c in cells]
    if len(set(keys)) != len(keys):
        raise ScenarioError(f"{source}: invalid scenario:\n  the grid repeats a cell (duplicate list values)")
    return tuple(cells)


SWEEPS = (
    "game.target_radius", "game.sensing_radius", "game.tsr_width", "game.speed_ratio", "arrivals.period",
    "arrivals.rate", "defender.strategy", "defender.weight", "defender.planner", "defender.replan",
    "defender.idle_radius", "defender.decline_threshold", "defender.warning_time", "defender.warned_idle",
    "team.size", "team.assignment", "team.contact", "intruders.capture_point",
)  # fmt: skip
"""The keys whose lists sweep (the grid is their cartesian product)."""


_GRID_KEYS = (
    "game.target_radius", "game.sensing_radius", "game.tsr_width", "game.speed_ratio", "arrivals.period",
    "defender.strategy", "defender.weight", "defender.planner", "defender.replan", "defender.idle_radius",
    "defender.decline_threshold", "defender.warning_time", "defender.warned_idle", "team.size", "team.assignment",
    "team.contact", "intruders.capture_point",
)  # fmt: skip
"""The key of each coordinate of the grid `_expand` walks (the rate of a Poisson process in place of the period)."""


def _sweep(process: str, values: tuple[Any, ...]) -> tuple[tuple[str, Any], ...]:
    """A cell's value of each grid key (a sequential process has no period)."""
    rate_key = {"poisson": "arrivals.rate", "sequential": None}.get(process, "arrivals.period")
    keys = [rate_key if k == "arrivals.period" else k for k in _GRID_KEYS]
    return tuple((k, v) for k, v in zip(keys, values, strict=True) if k is not None)


def resolved_settings(scenario: Scenario) -> dict[str, Any]:
    """Every key of the scenario with its value, defaults included (lists as written)."""
    return scenario.model_dump(mode="python")


def cell_settings(plan: Plan, cell: Cell) -> dict[str, Any]:
    """Every key of the scenario as this cell plays it: defaults included, each sweep list
    replaced by the cell's value."""
    out = resolved_settings(plan.scenario)
    for dotted, value in cell.sweep:
        section, key = dotted.split(".")
        if out.get(section) is not None:
            out[section][key] = value
    return out


def settings_differences(have: dict[str, Any], want: dict[str, Any], prefix: str = "") -> list[str]:
    """``key: old -> new`` for every dotted key whose value differs between two scenario mappings."""
    out = []
    for k in sorted(set(have) | set(want), key=lambda x: (x not in want, str(x))):
        a, b = have.get(k, "(absent)"), want.get(k, "(absent)")
        if isinstance(a, dict) and isinstance(b, dict):
            out.extend(settings_differences(a, b, f"{prefix}{k}."))
        elif a != b or repr(a) != repr(b):
            out.append(f"{prefix}{k}: {shown(a, 40)} -> {shown(b, 40)}")
    return out


def _repeated_values(sc: Scenario) -> list[str]:
    """A sweep list giving one value twice would play one cell twice (0.0 and -0.0 are one value)."""
    out = []
    for dotted in SWEEPS:
        section, key = dotted.split(".")
        values = getattr(getattr(sc, section), key) if getattr(sc, section) is not None else None
        if not isinstance(values, list):
            continue
        seen: list[Any] = []
        for v in values:
            if v in seen:
                first = seen[seen.index(v)]
                same = "" if repr(first) == repr(v) else f" ({first!r} and {v!r} are one value)"
                out.append(
                    f"  {dotted}: the list gives {first!r} twice{same}, so the grid repeats a cell: "
                    "a sweep lists each value once"
                )
                break
            seen.append(v)
    return out


def _exact(x: float) -> str:
    """A number for a label: short when that is exact, else every digit (2 and 2.000001 are two cells)."""
    short = f"{x:g}"
    return short if float(short) == x else repr(float(x))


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
