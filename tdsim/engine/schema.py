"""The one schema of the result tables: names, column order and logical types.

The engine's recorder builds its rows from these lists and `tdsim.io.records` maps the logical
types to Arrow; nothing else spells a table's columns. Logical types: ``str``, ``float``, ``int``.

Tables:

* ``trials``: one row per trial.
* ``intruders``: one row per intruder.
* ``defender_path``: every defender's flown constant-velocity legs.
* ``intruder_path``: every intruder's constant-velocity segments (radial run, full-information
  run toward the capture, breach or escape point, resumed radial run).
* ``events``: the engine's event log.
"""

from __future__ import annotations

import math

TABLES = ("trials", "intruders", "defender_path", "intruder_path", "events")

LABELS: list[tuple[str, str]] = [
    ("scenario", "str"),
    ("cell", "str"),
    ("strategy", "str"),
    ("weight", "float"),
    ("period", "float"),
    ("trial", "int"),
]
"""Columns every table starts with: which run, cell and trial a row belongs to."""

COLUMNS: dict[str, list[tuple[str, str]]] = {
    "trials": [
        ("seed", "int"),
        ("planner", "str"),
        ("replan", "str"),
        ("arrivals", "str"),
        ("angles", "str"),
        ("angle_candidates", "int"),
        ("target_radius", "float"),
        ("sensing_radius", "float"),
        ("tsr_width", "float"),
        ("speed_ratio", "float"),
        ("team_size", "int"),
        ("assignment", "str"),
        ("contact", "str"),
        ("capture_point", "str"),
        ("idle_radius", "float"),
        ("decline_threshold", "float"),
        ("warning_time", "float"),
        ("warned_idle", "str"),
        ("horizon", "float"),
        ("n_arrived", "int"),
        ("n_captured", "int"),
        ("n_breached", "int"),
        ("n_escaped", "int"),
        ("n_active", "int"),
        ("capture_fraction", "float"),
        ("plan_deviations", "int"),
        ("events", "int"),
        ("epochs", "int"),
        ("solves", "int"),
        ("wall_seconds", "float"),
    ],
    "intruders": [
        ("intruder", "int"),
        ("t_arrival", "float"),
        ("theta_arrival", "float"),
        ("outcome", "str"),
        ("t_end", "float"),
        ("x_end", "float"),
        ("y_end", "float"),
        ("t_sensed", "float"),
        ("t_engaged", "float"),
        ("captured_by", "int"),
        ("speed_ratio", "float"),
        ("sensing_radius", "float"),
    ],
    "defender_path": [
        ("defender", "int"),
        ("seg", "int"),
        ("t_start", "float"),
        ("t_end", "float"),
        ("x_start", "float"),
        ("y_start", "float"),
        ("x_end", "float"),
        ("y_end", "float"),
        ("vx", "float"),
        ("vy", "float"),
        ("mode", "str"),
        ("target", "int"),
    ],
    "intruder_path": [
        ("intruder", "int"),
        ("seg", "int"),
        ("t_start", "float"),
        ("t_end", "float"),
        ("x_start", "float"),
        ("y_start", "float"),
        ("x_end", "float"),
        ("y_end", "float"),
        ("vx", "float"),
        ("vy", "float"),
        ("mode", "str"),
        ("defender", "int"),
    ],
    "events": [
        ("t", "float"),
        ("kind", "str"),
        ("intruder", "int"),
        ("defender", "int"),
        ("x", "float"),
        ("y", "float"),
    ],
}
"""Each table's own columns, after the labels."""

INTRUDER_MODES = ("radial", "capture_run", "breach_run", "escape_run")
"""``intruder_path.mode``: the radial run (first or resumed) or the full-information run's aim."""

FILL_FOR_OLDER_TABLES: dict[str, dict[str, int | float | str]] = {
    "trials": {
        "team_size": 1,
        "assignment": "independent",
        "contact": "pair",
        "capture_point": "farthest",
        "idle_radius": math.nan,
        "decline_threshold": math.nan,
        "warning_time": 0.0,
        "warned_idle": "waiting_point",
        "angle_candidates": math.nan,
    },
    "intruders": {"captured_by": -1, "speed_ratio": math.nan, "sensing_radius": math.nan},
    "defender_path": {"defender": 0},
    "events": {"defender": -1},
}
"""Columns added after tables were first written, and the value older (one-defender) tables mean
(an intruder's speed_ratio and sensing_radius: NaN, i.e. the trial's own; a trial's angle_candidates:
NaN, not recorded)."""


def column_names(table: str) -> list[str]:
    """A table's own columns (labels excluded), in schema order."""
    if table not in COLUMNS:
        raise ValueError(f"table={table!r}: must be one of {', '.join(TABLES)}")
    return [name for name, _ in COLUMNS[table]]
