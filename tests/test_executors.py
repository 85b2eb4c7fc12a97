"""The local process pool and a Dask cluster produce identical tables."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from tdsim.io.runner import execute
from tdsim.io.scenario import parse_scenario

pytest.importorskip("dask.distributed")

SCENARIO = """
name: executors
arrivals: {process: periodic, period: [2, 4]}
defender: {strategy: [earliest_breach, nearest_agent]}
run: {horizon: 60, trials: 3, seed: 5, chunk: 2}
record: [trials, intruders, events]
"""


def _tables(out: Path) -> dict[str, pd.DataFrame]:
    res = {}
    for t, keys in (
        ("trials", ["cell", "trial"]),
        ("intruders", ["cell", "trial", "intruder"]),
        ("events", ["cell", "trial", "t", "kind", "intruder"]),
    ):
        df = pd.read_parquet(out / t)
        df = df.drop(columns=[c for c in ("wall_seconds",) if c in df])
        res[t] = df.sort_values(keys, kind="stable").reset_index(drop=True)
    return res


def test_process_pool_and_dask_give_identical_tables(tmp_path: Path) -> None:
    plan = parse_scenario(SCENARIO)
    execute(plan, tmp_path / "pool", workers=2, executor="process", progress=False)
    execute(plan, tmp_path / "dask", workers=2, executor="dask", progress=False)
    execute(plan, tmp_path / "serial", workers=1, progress=False)
    a, b, c = _tables(tmp_path / "pool"), _tables(tmp_path / "dask"), _tables(tmp_path / "serial")
    for t in a:
        pd.testing.assert_frame_equal(a[t], b[t])
        pd.testing.assert_frame_equal(a[t], c[t])
    assert len(a["trials"]) == 4 * 3
