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


def test_dask_workers_write_under_the_drivers_relative_out(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A relative --out means the driver's folder, not one under each worker's working directory."""
    from dask.distributed import LocalCluster

    elsewhere = tmp_path / "workers-cwd"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)  # the workers start here ...
    with LocalCluster(n_workers=1, processes=True, host="127.0.0.1", dashboard_address=None) as cluster:
        here = tmp_path / "driver-cwd"
        here.mkdir()
        monkeypatch.chdir(here)  # ... and the driver then runs from here
        stats = execute(
            parse_scenario(SCENARIO), Path("rel"), executor="dask", scheduler=cluster.scheduler_address, progress=False
        )
    assert stats["trials_run"] == 12
    assert not (elsewhere / "rel").exists()
    assert len(list((here / "rel" / "trials").glob("*.parquet"))) == 8


def test_a_dask_cluster_without_workers_is_an_error_not_a_hang(tmp_path: Path) -> None:
    from dask.distributed import LocalCluster

    from tdsim.io.runner import RunError

    cluster = LocalCluster(n_workers=0, processes=True, host="127.0.0.1", dashboard_address=None)
    with cluster, pytest.raises(RunError, match=r"no worker for 3 s"):
        execute(
            parse_scenario(SCENARIO),
            tmp_path / "out",
            executor="dask",
            scheduler=cluster.scheduler_address,
            progress=False,
            no_worker_seconds=3,
        )
