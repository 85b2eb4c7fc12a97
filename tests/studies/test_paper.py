"""`tdsim paper` end to end at toy size: every table, figure and report file appears."""

from __future__ import annotations

from pathlib import Path

from tdsim.analysis.report import SECTIONS
from tdsim.studies import paper_stages
from tdsim.studies.paper import FULL, reproduce

TINY = {name: {"run.trials": 2, "run.horizon": 40.0} for name in FULL if name != "paper-robot"}
TINY["paper-robot"] = {}
TINY_STAGES = {
    "sequential-fig5": {"trials": 2, "count": 5},
    "sequential-maps": {"closed_n": 5, "sim_n": 2, "trials": 2, "count": 5},
    "capture-time-fig5": {"trials": 2, "horizon": 30.0},
    "breach-run": {"trials": 2, "horizon": 30.0},
    "omega-cap": {"radii": 4, "angles": 6},
}
STAGE_FIGURES = {
    "sequential-fig5": ["sequential_fig5"],
    "sequential-maps": ["sequential_fig6", "sequential_fig7"],
    "omega-cap": ["omega_cap_disagreement"],
}


def test_reproduce_writes_everything(tmp_path: Path) -> None:
    times = reproduce(tmp_path, workers=1, overrides=TINY, stages=TINY_STAGES)
    assert set(times) == {*TINY, *TINY_STAGES, "tables_and_figures", "total"}
    assert set(TINY_STAGES) == set(paper_stages.FULL) == set(paper_stages.QUICK)
    for name, tables in paper_stages.TABLES.items():
        for t in tables:
            assert (tmp_path / name / f"{t}.csv").exists(), (name, t)
        for stem in STAGE_FIGURES.get(name, []):
            assert (tmp_path / "figures" / name / f"{stem}.png").exists(), stem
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
    for title in (
        "Sequential arrivals: Fig. 5",
        "Figs. 6 and 7",
        "capture_time: printed",
        "The breach run",
        "Omega_cap",
    ):
        assert title in tables, title
    assert "Eq. (7)'s interval as the capturable set" in tables
    record = (tmp_path / "wall_times.txt").read_text()
    assert "paper-fig5: " in record and " 0 resumed)" in record
    # a rerun resumes: no result file is written again
    files = {p: p.stat().st_mtime_ns for p in tmp_path.glob("*/*/*.parquet")}
    assert files
    stage_files = {p: p.stat().st_mtime_ns for p in tmp_path.glob("*/*.csv")}
    # (figures=False: the figures were checked above; redrawing them is what makes this test slow)
    reproduce(tmp_path, workers=1, overrides=TINY, stages=TINY_STAGES, figures=False)
    assert {p: p.stat().st_mtime_ns for p in tmp_path.glob("*/*/*.parquet")} == files
    assert {p: p.stat().st_mtime_ns for p in tmp_path.glob("*/*.csv")} == stage_files
    # and keeps the record of the run that did the work
    assert (tmp_path / "wall_times.txt").read_text().splitlines()[:5] == record.splitlines()[:5]
