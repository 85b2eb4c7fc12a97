"""`tdsim teams-breaches` (tdsim.studies.team_breaches): each breach of a covered cell, replayed and
classified; the replay reproduces the run; errors name the folder."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest
from typer.testing import CliRunner

from tdsim.cli import app
from tdsim.io.runner import execute
from tdsim.io.scenario import load_scenario
from tdsim.studies.team_breaches import breach_summary, classify

# T = 6 >= A/3 (A = 17.03, the pooled availability bound): covered, and no trial breaches (a team's flights keep
# out of the intruders a teammate is about to engage; before those rules, trial 13 lost one)
SCENARIO = """name: team-periodic
game: {target_radius: 4, sensing_radius: 1, tsr_width: 5, speed_ratio: 0.75}
arrivals: {process: periodic, period: [6]}
defender: {strategy: weighted_distance, weight: 0.25}
team: {size: [3], assignment: [independent], contact: pair}
run: {horizon: 2000, trials: 14, seed: 2023}
record: [trials]
"""
# T = 5 < A/3 = 5.68: not covered, and it breaches; the radial idle run's bound (14.857/3 = 4.95, ``radial``)
# selects it, so the classifier has breaches to replay
UNCOVERED = SCENARIO.replace("period: [6]", "period: [5]").replace("trials: 14", "trials: 2")


def _execute(root: Path, text: str) -> tuple[Path, Path]:
    scenario = root / "team.yaml"
    scenario.write_text(text)
    execute(load_scenario(scenario), root / "run", workers=1, progress=False)
    return scenario, root / "run"


@pytest.fixture(scope="module")
def team_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    return _execute(tmp_path_factory.mktemp("breaches"), SCENARIO)


@pytest.fixture(scope="module")
def uncovered_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    return _execute(tmp_path_factory.mktemp("uncovered"), UNCOVERED)


def test_a_covered_cell_has_no_breach(team_run: tuple[Path, Path]) -> None:
    scenario, run = team_run
    trials = pd.read_parquet(run / "trials")
    assert len(trials) == 14 and int(trials["n_breached"].sum()) == 0 and int(trials["n_escaped"].sum()) == 0
    table = classify(run, None, None, scenario)
    assert table.empty
    assert breach_summary(table) == "no breach in a cell the pooled argument covers\n"


def test_every_breach_of_a_selected_cell_is_classified(uncovered_run: tuple[Path, Path]) -> None:
    scenario, run = uncovered_run
    trials = pd.read_parquet(run / "trials")
    table = classify(run, None, None, scenario, radial=True)
    assert len(table) == int(trials["n_breached"].sum()) > 0
    assert set(table["team_size"]) == {3} and set(table["period"]) == {5.0}
    assert classify(run, None, None, scenario).empty  # the pooled bound does not cover T = 5
    interference = table["interference"].astype(bool)
    # interference: a defender planned the intruder, and another one's contact started its breach run
    other = (table["planned_by"] >= 0) & (table["breach_contact"] != table["planned_by"])
    assert (interference == other).all()
    text = breach_summary(table)
    assert text.endswith(
        f"{int(interference.sum())} of {len(table)} breaches: a teammate's contact started the breach run\n"
    )


def test_the_command_prints_the_summary(team_run: tuple[Path, Path], uncovered_run: tuple[Path, Path]) -> None:
    for (scenario, run), extra in ((team_run, []), (uncovered_run, ["--radial"])):
        r = CliRunner().invoke(app, ["teams-breaches", "--run", str(run), "--scenario", str(scenario), *extra])
        assert r.exit_code == 0, r.output
        assert r.output == breach_summary(classify(run, None, None, scenario, radial=bool(extra)))


def test_no_breach_and_bad_folders(tmp_path: Path) -> None:
    assert breach_summary(pd.DataFrame()) == "no breach in a cell the pooled argument covers\n"
    r = CliRunner().invoke(app, ["teams-breaches", str(tmp_path)])
    assert r.exit_code == 2 and "not a tdsim results folder (no trials table)" in r.output
    r = CliRunner().invoke(app, ["teams-breaches"])
    assert r.exit_code == 2 and "give a `tdsim teams` folder or --run DIR" in r.output
