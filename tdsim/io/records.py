"""Columnar records to Arrow and Parquet: the one place where result rows become tables.

Tables (one sub-folder each under a run's output folder; read with
``pandas.read_parquet(out / "<table>")``); their columns are `tdsim.engine.schema`'s.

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

from tdsim.engine.schema import COLUMNS, FILL_FOR_OLDER_TABLES, LABELS, TABLES

# the tables' schema for readers of tables (analysis, views), which do not import the engine
__all__ = ["FILL_FOR_OLDER_TABLES", "TABLES", "merge_columns", "run_metadata", "schema", "to_arrow", "write_atomic"]

_ARROW = {"str": pa.string(), "float": pa.float64(), "int": pa.int64()}


def schema(table: str, metadata: Mapping[str, str] | None = None) -> pa.Schema:
    """The Arrow schema of a result table (labels first)."""
    if table not in COLUMNS:
        raise ValueError(f"table={table!r}: must be one of {', '.join(TABLES)}")
    fields = [*LABELS, *COLUMNS[table]]
    return pa.schema([pa.field(n, _ARROW[t]) for n, t in fields], metadata=dict(metadata or {}))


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
    """Columns -> Arrow table with the table's schema (missing label columns become nulls).

    An integer column's NaN is a null (as pandas reads an integer column holding nulls: float64 with NaN,
    e.g. ``trials.angle_candidates``), so a table read with `tdsim.analysis.load` writes back unchanged."""
    sch = schema(table, metadata)
    n = len(next(iter(columns.values()))) if columns else 0
    arrays = []
    for f in sch:
        if f.name in columns:
            arrays.append(pa.array(columns[f.name], type=f.type, from_pandas=pa.types.is_integer(f.type)))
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
