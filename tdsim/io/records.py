"""Columnar records to Arrow and Parquet: the one place where result rows become tables.

Tables (one sub-folder each under a run's output folder; read with
``pandas.read_parquet(out / "<table>")``):

* ``trials``: one row per trial.
* ``intruders``: one row per intruder.
* ``defender_path``: the defender's flown constant-velocity legs.
* ``events``: the engine's event log.

Files are written under a hidden temporary name and renamed into place, so a
file that exists is complete; dataset readers ignore names starting with '.'.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

TABLES = ("trials", "intruders", "defender_path", "events")

_LABELS = [
    ("scenario", pa.string()),
    ("cell", pa.string()),
    ("strategy", pa.string()),
    ("weight", pa.float64()),
    ("period", pa.float64()),
    ("trial", pa.int64()),
]

_COLUMNS: dict[str, list[tuple[str, pa.DataType]]] = {
    "trials": [
        ("seed", pa.int64()),
        ("planner", pa.string()),
        ("replan", pa.string()),
        ("arrivals", pa.string()),
        ("target_radius", pa.float64()),
        ("sensing_radius", pa.float64()),
        ("tsr_width", pa.float64()),
        ("speed_ratio", pa.float64()),
        ("horizon", pa.float64()),
        ("n_arrived", pa.int64()),
        ("n_captured", pa.int64()),
        ("n_breached", pa.int64()),
        ("n_escaped", pa.int64()),
        ("n_active", pa.int64()),
        ("capture_fraction", pa.float64()),
        ("plan_deviations", pa.int64()),
        ("events", pa.int64()),
        ("epochs", pa.int64()),
        ("solves", pa.int64()),
        ("wall_seconds", pa.float64()),
    ],
    "intruders": [
        ("intruder", pa.int64()),
        ("t_arrival", pa.float64()),
        ("theta_arrival", pa.float64()),
        ("outcome", pa.string()),
        ("t_end", pa.float64()),
        ("x_end", pa.float64()),
        ("y_end", pa.float64()),
        ("t_sensed", pa.float64()),
        ("t_engaged", pa.float64()),
    ],
    "defender_path": [
        ("seg", pa.int64()),
        ("t_start", pa.float64()),
        ("t_end", pa.float64()),
        ("x_start", pa.float64()),
        ("y_start", pa.float64()),
        ("x_end", pa.float64()),
        ("y_end", pa.float64()),
        ("vx", pa.float64()),
        ("vy", pa.float64()),
        ("mode", pa.string()),
        ("target", pa.int64()),
    ],
    "events": [
        ("t", pa.float64()),
        ("kind", pa.string()),
        ("intruder", pa.int64()),
        ("x", pa.float64()),
        ("y", pa.float64()),
    ],
}


def schema(table: str, metadata: Mapping[str, str] | None = None) -> pa.Schema:
    """The Arrow schema of a result table (labels first)."""
    if table not in _COLUMNS:
        raise ValueError(f"table={table!r}: must be one of {', '.join(TABLES)}")
    fields = list(_LABELS)
    if table != "trials":
        fields = [f for f in fields]
    fields += _COLUMNS[table]
    return pa.schema([pa.field(n, t) for n, t in fields], metadata=dict(metadata or {}))


def merge_columns(parts: Iterable[Mapping[str, Sequence[Any]]]) -> dict[str, list[Any]]:
    """Concatenate columnar dicts with the same keys."""
    out: dict[str, list[Any]] = {}
    for part in parts:
        if not out:
            out = {k: list(v) for k, v in part.items()}
            continue
        for k, v in part.items():
            out[k].extend(v)
    return out


def to_arrow(table: str, columns: Mapping[str, Sequence[Any]], metadata: Mapping[str, str] | None = None) -> pa.Table:
    """Columns -> Arrow table with the table's schema (missing label columns become nulls)."""
    sch = schema(table, metadata)
    n = len(next(iter(columns.values()))) if columns else 0
    arrays = []
    for f in sch:
        if f.name in columns:
            arrays.append(pa.array(columns[f.name], type=f.type))
        else:
            arrays.append(pa.nulls(n, type=f.type))
    return pa.Table.from_arrays(arrays, schema=sch)


def write_atomic(tab: pa.Table, path: Path) -> None:
    """Write a Parquet file so that it either exists complete or not at all."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    pq.write_table(tab, tmp)
    os.replace(tmp, path)


def run_metadata(scenario_yaml: str, version: str, extra: Mapping[str, Any] | None = None) -> dict[str, str]:
    """Schema metadata stored in every file: the scenario text and the tdsim version."""
    md = {"tdsim.version": version, "tdsim.scenario": scenario_yaml}
    if extra:
        md["tdsim.extra"] = json.dumps(dict(extra), sort_keys=True, default=str)
    return md
