"""`tdsim paper --stage NAME`: only the named stages run, their tables are printed, a rerun resumes."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from typer.testing import CliRunner

from tdsim.cli import app
from tdsim.studies import paper_stages


@pytest.fixture
def tiny_omega_cap(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(paper_stages.QUICK, "omega-cap", {"radii": 4, "angles": 6})


def test_one_stage_runs_alone_and_prints_its_tables(tmp_path: Path, tiny_omega_cap: None) -> None:
    r = CliRunner().invoke(app, ["paper", "--stage", "omega-cap", "--quick", "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output
    assert r.output.startswith("## Omega_cap: Eq. (7)'s interval against the solvers\n")
    assert r.output.count("## ") == 1
    assert "| capture circle | 24 |" in r.output  # 4 radii x 6 angles
    assert sorted(p.name for p in tmp_path.iterdir()) == ["figures", "omega-cap"]  # no scenario ran
    counts = tmp_path / "omega-cap" / "counts.csv"
    assert (tmp_path / "figures" / "omega-cap" / "omega_cap_disagreement.png").exists()
    before = counts.stat().st_mtime_ns
    again = CliRunner().invoke(app, ["paper", "--stage", "omega-cap", "--quick", "--out", str(tmp_path)])
    assert again.exit_code == 0 and again.output == r.output
    assert counts.stat().st_mtime_ns == before  # resumed: the table was not written again


def test_markdown_of_chosen_stages_only(tmp_path: Path, tiny_omega_cap: None) -> None:
    paper_stages.run_stages(tmp_path, ["omega-cap"], quick=True)
    assert "Omega_cap" in paper_stages.markdown(tmp_path)
    assert paper_stages.markdown(tmp_path, only=["breach-run"]) == ""


def test_an_unknown_stage_is_refused_before_anything_runs(tmp_path: Path) -> None:
    r = CliRunner().invoke(app, ["paper", "--stage", "omega_cap", "--out", str(tmp_path / "out")])
    assert r.exit_code == 2
    assert "--stage 'omega_cap': unknown; stages: sequential-fig5, sequential-maps," in r.output
    assert not (tmp_path / "out").exists()
    with pytest.raises(ValueError, match=r"stage 'nope': unknown"):
        paper_stages.run_stages(tmp_path, ["nope"])


def test_stage_sizes_replace_the_defaults(tmp_path: Path) -> None:
    r = CliRunner().invoke(
        app,
        [
            "paper",
            "--stage",
            "omega-cap",
            "--stage-size",
            "radii=3",
            "--stage-size",
            "angles=5",
            "--out",
            str(tmp_path),
        ],
    )
    assert r.exit_code == 0, r.output
    assert "| capture circle | 15 |" in r.output  # 3 radii x 5 angles
    assert '"angles": 5.0' in (tmp_path / "omega-cap" / "size.json").read_text()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--stage", "omega-cap", "--stage-size", "trials=3"], r"stage 'omega-cap': unknown size keys \['trials'\]"),
        (["--stage", "omega-cap", "--stage-size", "radii"], r"--stage-size='radii': give KEY=VALUE"),
        (["--stage", "omega-cap", "--stage-size", "radii=-2"], r"a finite value > 0"),
        (["--stage-size", "radii=3"], r"--stage-size: give the stage too"),
    ],
)
def test_bad_stage_sizes_are_refused_before_anything_runs(tmp_path: Path, args: list[str], message: str) -> None:
    r = CliRunner().invoke(app, ["paper", *args, "--out", str(tmp_path / "out")])
    assert r.exit_code == 2
    assert re.search(message, r.output), r.output
    assert not (tmp_path / "out").exists()
