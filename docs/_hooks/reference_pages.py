"""The generated reference pages: scenario keys, result tables and the command line.

Each page is built from the code it documents, so a key, a column or a command added to tdsim
appears in the site at the next build:

* scenario keys from the pydantic sections of `tdsim.io.scenario_schema`;
* table columns from `tdsim.engine.schema` (the one schema every table is written from);
* commands from the typer app `tdsim.cli.app`, through click's own introspection.

What the code does not say (a sentence per key or column) is in the dictionaries below; the
documentation tests fail when a key or a column has no sentence or is missing from its page.
"""

from __future__ import annotations

import ast
import inspect
import itertools
import types
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Annotated, Any, Literal, Union, get_args, get_origin

import annotated_types
from pydantic import BaseModel
from pydantic_core import PydanticUndefined

# --------------------------------------------------------------------------------------------
# Scenario keys
# --------------------------------------------------------------------------------------------

SECTIONS: dict[str, str] = {
    "": "The top level of a scenario file.",
    "game": "The four parameters of the paper's game. Each may be a list: the lists sweep.",
    "arrivals": "When and where intruders appear.",
    "arrivals.angles": "The distribution of the spawn angle on the circle of radius r_T + rho_T.",
    "defender": "The defender's strategy, planner and modelling options (every defender of a team).",
    "intruders": "How intruders react to contacts and where they are taken; each intruder's own speed ratio and "
    "sensing radius.",
    "intruders.speed_ratio": "A capability drawn per arrival (when a mapping is given instead of a number).",
    "intruders.sensing_radius": "A capability drawn per arrival (when a mapping is given instead of a number).",
    "team": "Several defenders. Absent: one defender at the centre, the paper's game.",
    "run": "How many trials of what length, from which seed.",
}

DESCRIPTIONS: dict[str, str] = {
    "name": "The scenario's name; the default output folder is `results/<name>/`.",
    "description": "Free text, kept in the tables' metadata with the whole file.",
    "record": "The tables to write. `trials` is always written; `defender_path` and `intruder_path` "
    "are needed by `tdsim replay` and `tdsim animate`.",
    "game.target_radius": "r_T, the radius of the target.",
    "game.sensing_radius": "rho_A, the intruders' sensing radius.",
    "game.tsr_width": "rho_T, the width of the Target Sensing Region around the target.",
    "game.speed_ratio": "nu, the intruders' speed in units of the defender's speed 1.",
    "game.check_assumption": "Refuse parameters that break the paper's Assumption (2); `false` plays them anyway.",
    "arrivals.process": "`periodic` (one intruder every `period`), `poisson` (rate `rate`), "
    "`batch` (`size` intruders every `period`) or `sequential` (one at a time, the next when the "
    "last ends).",
    "arrivals.period": "Time between arrivals (periodic, batch).",
    "arrivals.rate": "Arrivals per time unit (poisson).",
    "arrivals.size": "Intruders per batch (batch).",
    "arrivals.count": "Sequential: the trial ends when this many intruders have ended (absent: at the horizon).",
    "arrivals.angles.distribution": "`uniform` on the circle, `von_mises` around `mu`, or `adversarial`: "
    "each spawn takes the candidate angle whose earliest capture by any defender is latest (worst-case "
    "arrivals, chosen at the spawn, no random draw; see the worst-case arrivals guide). Recorded as `trials.angles`.",
    "arrivals.angles.candidates": "Adversarial angles: how many equally spaced angles, from -pi, the spawn "
    "chooses among (default 360).",
    "arrivals.angles.mu": "The von Mises mean angle (radians).",
    "arrivals.angles.kappa": "The von Mises concentration.",
    "defender.strategy": "Which capturable intruder to pursue: a registered name (`weighted_distance`, "
    "`nearest_agent`, `earliest_breach`, `earliest_engagement`, `declining`, ...) or a plug-in "
    "`package.module:Class`.",
    "defender.weight": "The Weighted Distance weight w: score `(1-w)|x_A| + w|x_A - x_D|`; w = 0 is "
    "Earliest Breach, w = 1 Nearest Agent. NaN in the tables for strategies without one.",
    "defender.planner": "`safe`: the earliest sensing-safe engagement; `eq8`: the paper's Eq. (8) as "
    "written (its path may be sensed early).",
    "defender.replan": "`capture`: decide after each capture (Algorithm 2); `arrival`: also re-decide at "
    "arrivals while approaching a target (a hypothesis).",
    "defender.first_intruder": "`paper`: the first intruder is met at the closest engagement point, then "
    "the defender waits (section IV); `strategy`: the strategy decides from the start.",
    "defender.capture_time": "`exact`, or `printed`: captures end at the time of the section-IV remark's "
    "printed formula (a hypothesis).",
    "defender.capturable_set": "`solver`, or `interval`: a candidate must also lie in Eq. (7)'s interval "
    "`|theta_A - theta_D| <= theta_max` (a hypothesis).",
    "defender.idle_stop": "Where the idle inward run stops: the `guaranteed` radius, the `center`, or "
    "`radius` (at `idle_radius`).",
    "defender.idle_radius": "The stop radius of `idle_stop: radius` (required then), at most the capture "
    "circle's radius. Recorded as `trials.idle_radius`.",
    "defender.decline_threshold": "For strategies that take one (`declining`): engage only captures ending "
    "within this many time units of the decision; `.inf` is Earliest Breach. Recorded as "
    "`trials.decline_threshold`.",
    "defender.warning_time": "Warning time w >= 0: the defender learns each arrival's time, angle and speed "
    "ratio w time units before it spawns (at time 0 if it spawns earlier), as a long-range sensor would "
    "tell it; strategies see the announced arrivals (`DecisionContext.announced`). 0 is the paper's game. "
    "Recorded as `trials.warning_time`.",
    "defender.warned_idle": "With a warning time, what the defender does when it has nothing to capture: "
    "`waiting_point` flies to the point of the earliest announced arrival's ray farthest out that it reaches "
    "by the spawn (at most rho_A inside the spawn circle) and holds there, so the engagement can start "
    "soonest after the spawn (a team's defenders each wait for a different arrival); `idle_run` flies the "
    "idle run, as without a warning. Recorded as `trials.warned_idle`.",
    "defender.detour_sides": "Directions of the polygon that sensing-safe detours fly around the "
    "intruder's sensing disc.",
    "defender.detour_margin": "Clearance of that polygon outside the sensing disc (relative).",
    "intruders.non_target_escape": "A non-target intruder whose Apollonius circle leaves the TSR: "
    "`resume` its radial run (the paper) or `escape`.",
    "intruders.breach_run": "Where a breaching intruder runs: `rational`, the nearest target point in its "
    "Apollonius disc, or `apollonius_center`, r_T u(theta_C).",
    "intruders.capture_point": "Where an intruder whose capture is inevitable is taken, in its reachable "
    "capture set (the closed Apollonius disc): `farthest`, the point farthest from the target (Eq. 10); "
    "`lure`, the candidate that makes the defenders' earliest capture of the next arrival latest; or a "
    "plug-in `package.module:Class`. A list sweeps. Recorded as `trials.capture_point`.",
    "intruders.capture_candidates": "The points of the Apollonius circle `lure` compares, equally spaced, "
    "the farthest point first (ties keep it).",
    "intruders.speed_ratio": "Each intruder's own speed ratio: a number, or a distribution (below). "
    "Absent: `game.speed_ratio`.",
    "intruders.sensing_radius": "Each intruder's own sensing radius: a number, or a distribution (below). "
    "Absent: `game.sensing_radius`.",
    "intruders.speed_ratio.distribution": "`choice` (`values` with probabilities `p`) or `uniform` (`low` to `high`).",
    "intruders.speed_ratio.values": "The values of a `choice`.",
    "intruders.speed_ratio.p": "One probability per value of a `choice`; they sum to 1.",
    "intruders.speed_ratio.low": "The lower end of a `uniform`.",
    "intruders.speed_ratio.high": "The upper end of a `uniform`.",
    "intruders.sensing_radius.distribution": "As for `intruders.speed_ratio.distribution`.",
    "intruders.sensing_radius.values": "The values of a `choice`.",
    "intruders.sensing_radius.p": "One probability per value of a `choice`; they sum to 1.",
    "intruders.sensing_radius.low": "The lower end of a `uniform`.",
    "intruders.sensing_radius.high": "The upper end of a `uniform`.",
    "team.size": "The number of defenders.",
    "team.start": "Where the defenders start: `center`, `ring` (on the guaranteed radius, the first at "
    "angle 0) or a list of `[x, y]` points, one per defender. Default: `center` for a team of one, "
    "`ring` otherwise.",
    "team.speeds": "One speed per defender (for every size of the sweep); default 1 each.",
    "team.assignment": "How free defenders are given intruders at a team epoch: `independent`, "
    "`optimal` or a plug-in `package.module:Class`.",
    "team.contact": "`pair`: each contact is decided by that pair's Apollonius circle; `intersect`: "
    "several sensed defenders decide together.",
    "team.idle": "Where an idle defender goes: its `station`, the `center` or the `guaranteed` radius. "
    "Default: `defender.idle_stop` for a team of one, `station` otherwise.",
    "run.horizon": "The length of a trial in game time.",
    "run.trials": "Trials per cell.",
    "run.seed": "Trial i of every cell draws from `SeedSequence(seed, spawn_key=(i,))`.",
    "run.chunk": "Trials per task and per output file (default: adaptive).",
    "run.lockstep": "Cells that differ only in a pure strategy share their games (same results, less time).",
    "run.max_cells": "Refuse a grid of more cells (a typo in a list can otherwise ask for years of work).",
    "run.max_arrivals_per_trial": "Refuse a horizon and arrival rate that ask for more arrivals per trial.",
}

RULES: dict[str, str] = {
    "game.speed_ratio": "0 < nu < 1; with the other parameters it must satisfy Assumption (2)",
    "defender.strategy": "a registered name or a dotted path `package.module:Class`",
    "defender.idle_radius": "only with `idle_stop: radius`; at most the capture circle's radius",
    "defender.detour_sides": "even",
    "defender.warning_time": "finite; above 0 not with `arrivals.process: sequential` (its arrival times are "
    "not known in advance) nor with `angles.distribution: adversarial` (its angles are chosen at the spawn)",
    "arrivals.period": "required by periodic and batch; not with poisson or sequential",
    "arrivals.rate": "required by poisson; not with the other processes",
    "arrivals.count": "only with sequential",
    "arrivals.angles.candidates": "an integer from 1 to 100000; only with `distribution: adversarial`",
    "intruders.speed_ratio": "0 < value < 1 (every value of a distribution)",
    "intruders.capture_point": "`farthest`, `lure` or a dotted path `package.module:Class`; not `lure` or a "
    "plug-in with `defender.capture_time: printed`",
    "intruders.capture_candidates": "1 to 4096",
    "team.assignment": "`independent`, `optimal` or a dotted path `package.module:Class`",
    "name": "not `.` or `..`",
    "record": "table names: " + ", ".join(("trials", "intruders", "defender_path", "intruder_path", "events")),
    "intruders.speed_ratio.p": "one per value, summing to 1",
    "intruders.sensing_radius.p": "one per value, summing to 1",
    "intruders.speed_ratio.low": "low <= high",
    "intruders.sensing_radius.low": "low <= high",
}


@dataclass(frozen=True)
class Key:
    """One documented scenario key."""

    path: str
    type: str
    default: str
    rule: str
    sweeps: bool
    description: str


def _strip(annotation: Any) -> tuple[Any, list[Any]]:
    """The annotation without `Annotated`, and the metadata it carried."""
    meta: list[Any] = []
    while get_origin(annotation) is Annotated:
        args = get_args(annotation)
        annotation, meta = args[0], meta + list(args[1:])
    return annotation, meta


def _members(annotation: Any) -> list[Any]:
    annotation, _ = _strip(annotation)
    if get_origin(annotation) in (Union, types.UnionType):
        return list(get_args(annotation))
    return [annotation]


def _type_name(annotation: Any) -> str:
    annotation, _ = _strip(annotation)
    origin = get_origin(annotation)
    if origin is Literal:
        return " \\| ".join(f"`{a}`" for a in get_args(annotation))
    if origin in (Union, types.UnionType):
        return " or ".join(_type_name(a) for a in get_args(annotation) if a is not type(None))
    if origin is list:
        return f"list of {_type_name(get_args(annotation)[0])}"
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return "mapping"
    return {float: "number", int: "integer", str: "text", bool: "boolean"}.get(annotation, str(annotation))


def _constraints(annotation: Any) -> list[str]:
    """Bounds, lengths and patterns carried by the annotation (and its list items)."""
    found: list[str] = []
    for member in _members(annotation):
        member, meta = _strip(member)
        if get_origin(member) is list:
            found += _constraints(get_args(member)[0])
        for m in meta:
            for item in getattr(m, "metadata", [m]):
                text = _constraint_text(item)
                if text and text not in found:
                    found.append(text)
    return found


def _constraint_text(item: Any) -> str:
    if isinstance(item, annotated_types.Gt):
        return f"> {item.gt:g}"
    if isinstance(item, annotated_types.Ge):
        return f">= {item.ge:g}"
    if isinstance(item, annotated_types.Lt):
        return f"< {item.lt:g}"
    if isinstance(item, annotated_types.Le):
        return f"<= {item.le:g}"
    if isinstance(item, annotated_types.MinLen):
        return "not empty" if item.min_length == 1 else f"at least {item.min_length} characters"
    if isinstance(item, annotated_types.MaxLen):
        return f"at most {item.max_length} characters"
    pattern = getattr(item, "pattern", None)
    if isinstance(pattern, str):
        return f"matches `{pattern}`"
    if getattr(item, "allow_inf_nan", None) is False:
        return "finite"
    return ""


def _sweeps(annotation: Any) -> bool:
    """A key sweeps when it takes a value or a list of such values (`X | list[X]`)."""
    members = [m for m in _members(annotation) if m is not type(None)]
    scalars = [m for m in members if get_origin(_strip(m)[0]) is not list]
    lists = [get_args(_strip(m)[0])[0] for m in members if get_origin(_strip(m)[0]) is list]
    return any(_strip(s)[0] == _strip(item)[0] for s in scalars for item in lists)


def _models(annotation: Any) -> list[type[BaseModel]]:
    return [m for m in _members(annotation) if isinstance(m, type) and issubclass(m, BaseModel)]


def _default(field: Any) -> str:
    if field.default_factory is not None:
        return f"`{field.default_factory()}`"
    if field.default is PydanticUndefined:
        return "required"
    if field.default is None:
        return "absent"
    if isinstance(field.default, BaseModel):
        return "(section)"
    if isinstance(field.default, bool):
        return f"`{str(field.default).lower()}`"
    if isinstance(field.default, str):
        return f"`{field.default}`" if field.default else "empty"
    return f"`{field.default:g}`"


def attribute_docstrings(model: type[BaseModel]) -> dict[str, str]:
    """The string literal under each field of a pydantic class's source (its attribute docstring)."""
    try:
        tree = ast.parse(inspect.getsource(model))
    except (OSError, TypeError):
        return {}
    body = tree.body[0].body if tree.body and isinstance(tree.body[0], ast.ClassDef) else []
    found: dict[str, str] = {}
    for stmt, nxt in itertools.pairwise(body):
        if (
            isinstance(stmt, ast.AnnAssign)
            and isinstance(stmt.target, ast.Name)
            and isinstance(nxt, ast.Expr)
            and isinstance(nxt.value, ast.Constant)
            and isinstance(nxt.value.value, str)
        ):
            found[stmt.target.id] = " ".join(nxt.value.value.split())
    return found


def scenario_keys() -> list[Key]:
    """Every key of the scenario file, depth first, in the schema's order."""
    from tdsim.io.scenario_schema import Scenario

    return list(_walk(Scenario, ""))


def _walk(model: type[BaseModel], prefix: str) -> Iterator[Key]:
    notes = attribute_docstrings(model)
    nested: list[tuple[str, type[BaseModel]]] = []
    for name, field in model.model_fields.items():
        path = f"{prefix}{name}"
        models = _models(field.annotation)
        scalar_members = [m for m in _members(field.annotation) if m is not type(None) and m not in models]
        if models and not scalar_members:
            nested += [(path, m) for m in models]
            continue
        bounds = _constraints(field.annotation) + [text for item in field.metadata if (text := _constraint_text(item))]
        rule = "; ".join(filter(None, [", ".join(dict.fromkeys(bounds)), RULES.get(path, "")]))
        sweeps = _sweeps(field.annotation)
        scalars = [m for m in _members(field.annotation) if get_origin(_strip(m)[0]) is not list]
        yield Key(
            path=path,
            # a sweep key's type is its value's: the "a list sweeps" column says that a list is allowed
            type=" or ".join(_type_name(m) for m in scalars if m is not type(None))
            if sweeps
            else _type_name(field.annotation),
            default=_default(field),
            rule=rule,
            sweeps=sweeps,
            description=DESCRIPTIONS.get(path) or notes.get(name, ""),
        )
        nested += [(path, m) for m in models]
    for path, sub in nested:
        yield from _walk(sub, path + ".")


def scenario_page() -> str:
    """The scenario reference: one table per section."""
    keys = scenario_keys()
    by_section: dict[str, list[Key]] = {}
    for key in keys:
        by_section.setdefault(key.path.rpartition(".")[0], []).append(key)
    lines: list[str] = []
    for section, members in by_section.items():
        title = f"`{section}:`" if section else "Top level"
        lines += [f"## {title}", "", SECTIONS.get(section, ""), ""]
        lines += ["| key | type | default | rule | a list sweeps | meaning |", "|---|---|---|---|---|---|"]
        for k in members:
            name = k.path.rpartition(".")[2]
            lines.append(
                f"| `{name}` | {k.type} | {k.default} | {k.rule or ''} | {'yes' if k.sweeps else ''} | "
                f"{k.description} |"
            )
        lines.append("")
    return "\n".join(lines)


# --------------------------------------------------------------------------------------------
# Result tables
# --------------------------------------------------------------------------------------------

TABLE_NOTES: dict[str, str] = {
    "trials": "One row per trial.",
    "intruders": "One row per intruder that arrived before the horizon.",
    "defender_path": "Every defender's flown constant-velocity legs. Each defender's consecutive legs "
    "join; the speed is at most the defender's own (except the chase legs under "
    "`capture_time: printed`, which fly as fast as the printed time needs).",
    "intruder_path": "Every intruder's constant-velocity segments, joined exactly, at speed nu, the last "
    "ending at the intruder's fate (or the horizon). A non-target contact does not bend the radial run, "
    "so it stays one segment.",
    "events": "The engine's event log.",
}

COLUMN_NOTES: dict[str, str] = {
    "scenario": "The scenario's name.",
    "cell": "A stable hash of the cell's settings (the same settings always give the same key).",
    "strategy": "The defender's strategy.",
    "weight": "The Weighted Distance weight; NaN for strategies without one.",
    "period": "The arrival period (poisson: 1/rate; sequential: rho_T/nu).",
    "trial": "The trial's number i; its stream is `SeedSequence(seed, spawn_key=(i,))`.",
    "trials.seed": "The run's seed.",
    "trials.planner": "`safe` or `eq8`.",
    "trials.replan": "`capture` or `arrival`.",
    "trials.arrivals": "The arrival process and its parameters, as text.",
    "trials.angles": "The spawn angles' distribution: `uniform`, `von_mises` or `adversarial` (worst case).",
    "trials.angle_candidates": "The adversarial angles' candidate count K; NA for other angle distributions.",
    "trials.target_radius": "r_T.",
    "trials.sensing_radius": "rho_A.",
    "trials.tsr_width": "rho_T.",
    "trials.speed_ratio": "nu.",
    "trials.team_size": "The number of defenders.",
    "trials.assignment": "The team assignment rule.",
    "trials.contact": "`pair` or `intersect`.",
    "trials.capture_point": "Where inevitable captures happen: `farthest`, `lure` or the plug-in's dotted path.",
    "trials.idle_radius": "The idle stop radius of `idle_stop: radius`; NaN otherwise.",
    "trials.decline_threshold": "The declining strategy's threshold; NaN otherwise.",
    "trials.warning_time": "The warning time: how long before its spawn each arrival was announced (0: none).",
    "trials.warned_idle": "`waiting_point` or `idle_run` (what a warned defender does with nothing to capture).",
    "trials.horizon": "The trial's end (with `arrivals.count`: the instant of the N-th end).",
    "trials.n_arrived": "Intruders that arrived before the horizon.",
    "trials.n_captured": "Of them, captured.",
    "trials.n_breached": "Breached the target.",
    "trials.n_escaped": "Escaped the TSR.",
    "trials.n_active": "Still in play at the horizon.",
    "trials.capture_fraction": "n_captured / n_arrived.",
    "trials.plan_deviations": "Plans sensed early (the engagement started from another configuration).",
    "trials.events": "SimPy events processed.",
    "trials.epochs": "Decision epochs.",
    "trials.solves": "Engagement solves.",
    "trials.wall_seconds": "Engine time; in lockstep, the trial's share of the games it shared.",
    "intruders.intruder": "The intruder's id, in order of arrival.",
    "intruders.t_arrival": "Arrival time.",
    "intruders.theta_arrival": "Spawn angle (radians).",
    "intruders.outcome": "`captured`, `breached`, `escaped` or `active` (in play at the horizon).",
    "intruders.t_end": "Time of the fate (the horizon for `active`).",
    "intruders.x_end": "Position at the fate, x.",
    "intruders.y_end": "Position at the fate, y.",
    "intruders.t_sensed": "First contact with a defender; NaN if none.",
    "intruders.t_engaged": "Start of its full-information phase as a defender's target; NaN if never.",
    "intruders.captured_by": "The capturing defender; -1 when not captured.",
    "intruders.speed_ratio": "The intruder's own speed ratio; NaN: the trial's.",
    "intruders.sensing_radius": "The intruder's own sensing radius; NaN: the trial's.",
    "defender_path.defender": "The defender's id.",
    "defender_path.seg": "The leg's number, per defender.",
    "defender_path.t_start": "Start time of the leg.",
    "defender_path.t_end": "End time of the leg.",
    "defender_path.x_start": "Start position, x.",
    "defender_path.y_start": "Start position, y.",
    "defender_path.x_end": "End position, x.",
    "defender_path.y_end": "End position, y.",
    "defender_path.vx": "The velocity flown, x (exact; one derived from the end points differs by their rounding).",
    "defender_path.vy": "The velocity flown, y.",
    "defender_path.mode": "`engage`, `chase`, `idle`, `hold`, or `wait` (the flight to a waiting point of an "
    "announced arrival, with a warning time).",
    "defender_path.target": "The intruder pursued (for `wait`: the announced arrival waited for); -1 when none.",
    "intruder_path.intruder": "The intruder's id.",
    "intruder_path.seg": "The segment's number, per intruder.",
    "intruder_path.t_start": "Start time of the segment.",
    "intruder_path.t_end": "End time of the segment.",
    "intruder_path.x_start": "Start position, x.",
    "intruder_path.y_start": "Start position, y.",
    "intruder_path.x_end": "End position, x.",
    "intruder_path.y_end": "End position, y.",
    "intruder_path.vx": "Velocity, x.",
    "intruder_path.vy": "Velocity, y.",
    "intruder_path.mode": "`radial`, `capture_run`, `breach_run` or `escape_run`.",
    "intruder_path.defender": "The defender the segment reacts to; -1 on the radial run.",
    "events.t": "Time of the event.",
    "events.kind": "`announced` (with a warning time; at the spawn point), `arrival`, "
    "`epoch`, `plan`, `sensed`, `engaged`, `deviation`, `captured`, `breached` or `escaped`.",
    "events.intruder": "The intruder concerned (-1 for none).",
    "events.defender": "The defender concerned; -1 for arrivals and for the ends of radial runs.",
    "events.x": "Position of the event, x.",
    "events.y": "Position of the event, y.",
}

_TYPES = {"str": "string", "float": "float64", "int": "int64"}


def tables_page() -> str:
    """The tables reference: the label columns, then every table's own columns."""
    from tdsim.engine.schema import COLUMNS, LABELS, TABLES

    lines = [
        "## Label columns",
        "",
        "Every table starts with these columns: which run, cell and trial a row belongs to.",
        "",
        "| column | type | meaning |",
        "|---|---|---|",
    ]
    lines += [f"| `{name}` | {_TYPES[kind]} | {COLUMN_NOTES.get(name, '')} |" for name, kind in LABELS]
    lines.append("")
    for table in TABLES:
        lines += [f"## `{table}`", "", TABLE_NOTES.get(table, ""), "", "| column | type | meaning |", "|---|---|---|"]
        lines += [
            f"| `{name}` | {_TYPES[kind]} | {COLUMN_NOTES.get(f'{table}.{name}', '')} |"
            for name, kind in COLUMNS[table]
        ]
        lines.append("")
    return "\n".join(lines)


# --------------------------------------------------------------------------------------------
# Command line
# --------------------------------------------------------------------------------------------


def cli_commands() -> dict[str, Any]:
    """The commands of the typer app, by name, in the app's order (click's own objects)."""
    import typer

    from tdsim.cli import app

    group = typer.main.get_command(app)
    return dict(getattr(group, "commands", {}))


def cli_root_options() -> list[Any]:
    """The options of `tdsim` itself (before a command), `--help` excluded."""
    import typer

    from tdsim.cli import app

    group = typer.main.get_command(app)
    return [p for p in group.params if p.param_type_name == "option" and p.name != "help"]


def _prose(text: str) -> str:
    """Help text as Markdown that shows it literally: no HTML tags, no emphasis."""
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;").replace("*", "\\*")


def _escape(text: str) -> str:
    """Help text for one table cell."""
    return " ".join(_prose(text).replace("|", "\\|").split())


def _kind(parameter: Any) -> str:
    annotation = getattr(getattr(parameter, "type_descriptor", None), "annotation", None)
    names = {"Path": "path", "int": "integer", "float": "number", "str": "text", "bool": "flag"}
    return names.get(getattr(annotation, "__name__", ""), str(annotation or ""))


def cli_page() -> str:
    """The command-line reference: each command's usage, help, arguments and options."""
    lines = [
        "Every command prints `error: ...` on stderr and exits non-zero on a failure: 2 for bad input, "
        "1 for a failed run or check, 130 (Ctrl-C) or 143 (SIGTERM) when interrupted.",
        "",
    ]
    root = cli_root_options()
    if root:
        lines += ["Options of `tdsim` itself:", "", *_options_table(root)]
    for name, command in cli_commands().items():
        arguments = [p for p in command.params if p.param_type_name == "argument"]
        options = [p for p in command.params if p.param_type_name == "option" and p.name != "help"]
        usage = " ".join(["tdsim", name, "[OPTIONS]" if options else "", *(p.name.upper() for p in arguments)])
        lines += [f"## `tdsim {name}`", "", _prose(inspect.cleandoc(command.help or "")), ""]
        lines += ["```text", " ".join(usage.split()), "```", ""]
        if arguments:
            lines += ["| argument | meaning |", "|---|---|"]
            lines += [f"| `{p.name.upper()}` | {_escape(p.help or '')} |" for p in arguments]
            lines.append("")
        if options:
            lines += _options_table(options)
    return "\n".join(lines)


def _options_table(options: list[Any]) -> list[str]:
    lines = ["| option | type | default | meaning |", "|---|---|---|---|"]
    for p in options:
        names = " / ".join(f"`{o}`" for o in [*p.opts, *p.secondary_opts])
        default = p.default
        shown = "" if default is None or (p.is_flag and default is False) else f"`{default}`"
        lines.append(f"| {names} | {_kind(p)} | {shown} | {_escape(p.help or '')} |")
    lines.append("")
    return lines


GENERATORS = {"scenario-keys": scenario_page, "table-columns": tables_page, "cli-commands": cli_page}
"""Marker name -> page text; a page holds `<!-- generated: NAME -->` where the text goes."""


__all__ = [
    "GENERATORS",
    "Key",
    "cli_commands",
    "cli_page",
    "cli_root_options",
    "scenario_keys",
    "scenario_page",
    "tables_page",
]
