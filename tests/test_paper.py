"""`tdsim paper` end to end at toy size: every table, figure and report file appears."""

from __future__ import annotations

from pathlib import Path

from tdsim.analysis.report import SECTIONS
from tdsim.studies.paper import FULL, reproduce

TINY = {name: {"run.trials": 2, "run.horizon": 40.0} for name in FULL if name != "paper-robot"}
TINY["paper-robot"] = {}


def test_reproduce_writes_everything(tmp_path: Path) -> None:
    times = reproduce(tmp_path, workers=1, overrides=TINY)
    assert set(times) == {*TINY, "tables_and_figures", "total"}
    for name in TINY:
        assert (tmp_path / name / "trials").is_dir()
        assert (tmp_path / name / "summary.txt").read_text().startswith("strategy")
        pngs = sorted((tmp_path / "figures" / name).glob("*.png"))
        assert pngs, name
        assert all(p.with_suffix(".pdf").exists() for p in pngs)
    assert (tmp_path / "bound-full.csv").exists() and (tmp_path / "bound-literal.csv").exists()
    assert list((tmp_path / "figures" / "geometry").glob("*.png"))
    tables = (tmp_path / "tables.md").read_text()
    for _, title, _ in SECTIONS:
        assert f"## {title}" in tables
    assert "not available" not in tables
    assert "replan = arrival" in tables and "replan = capture" in tables
    record = (tmp_path / "wall_times.txt").read_text()
    assert "paper-fig5: " in record and " 0 resumed)" in record
    # a rerun resumes: no result file is written again
    files = {p: p.stat().st_mtime_ns for p in tmp_path.glob("*/*/*.parquet")}
    assert files
    reproduce(tmp_path, workers=1, overrides=TINY)
    assert {p: p.stat().st_mtime_ns for p in tmp_path.glob("*/*/*.parquet")} == files
    # and keeps the record of the run that did the work
    assert (tmp_path / "wall_times.txt").read_text().splitlines()[:5] == record.splitlines()[:5]
