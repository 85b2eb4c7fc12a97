"""defender.warning_time in scenario files: a sweep key, recorded as trials.warning_time, checked."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest
from typer.testing import CliRunner

from tdsim.cli import app
from tdsim.io.runner import execute
from tdsim.io.scenario import ScenarioError, load_scenario, parse_scenario

ROOT = Path(__file__).resolve().parents[2]

BASE = """
name: warned
arrivals: {{process: {process}}}
defender: {{strategy: earliest_breach, warning_time: {w}}}
run: {{horizon: 40, trials: 2, seed: 5}}
"""


def _text(w: str, process: str = "periodic, period: 2") -> str:
    return BASE.format(w=w, process=process)


def test_warning_time_sweeps_and_is_recorded(tmp_path: Path) -> None:
    plan = parse_scenario(_text("[0, 2, 4.5]"))
    assert [c.options.warning_time for c in plan.cells] == [0.0, 2.0, 4.5]
    assert [dict(c.sweep)["defender.warning_time"] for c in plan.cells] == [0, 2, 4.5]
    execute(plan, tmp_path / "out", workers=1, progress=False)
    trials = pd.read_parquet(tmp_path / "out" / "trials")
    assert sorted(set(trials["warning_time"])) == [0.0, 2.0, 4.5]
    assert trials["warning_time"].dtype == "float64"


def test_no_warning_keeps_the_cell_key() -> None:
    """warning_time 0 is today's game: the cell keeps the key it had before the key existed."""
    plain = parse_scenario(_text("0").replace(", warning_time: 0", ""))
    zero = parse_scenario(_text("0"))
    assert [c.key for c in zero.cells] == [c.key for c in plain.cells]
    assert parse_scenario(_text("2")).cells[0].key != zero.cells[0].key


@pytest.mark.parametrize(
    ("w", "rule"),
    [("-1", "greater than or equal to 0"), (".nan", "finite number"), (".inf", "finite number"), ("[]", "empty list"),
     ("true", "valid number"), ("'2'", "valid number")],
)  # fmt: skip
def test_bad_warning_time_names_the_field(w: str, rule: str) -> None:
    with pytest.raises(ScenarioError, match=rf"defender\.warning_time.*{rule}"):
        parse_scenario(_text(w))


def test_warning_time_refused_with_sequential_arrivals() -> None:
    with pytest.raises(ScenarioError, match=r"defender\.warning_time=\[0\.0, 3\.0\]: sequential arrivals"):
        parse_scenario(_text("[0, 3]", "sequential, count: 5"))
    parse_scenario(_text("0", "sequential, count: 5"))  # no warning: fine


def test_repeated_warning_time_refused() -> None:
    with pytest.raises(ScenarioError, match=r"defender\.warning_time: the list gives 2"):
        parse_scenario(_text("[2, 2.0]"))


def test_the_shipped_warning_time_scenario_runs(tmp_path: Path) -> None:
    path = ROOT / "scenarios" / "warning-time.yaml"
    plan = load_scenario(path)
    grid = {(c.period, c.options.warning_time) for c in plan.cells}
    for period in (2.0, 8.0):
        assert {(period, k * period) for k in (0, 1, 2, 4)} <= grid
    out = tmp_path / "out"
    res = CliRunner().invoke(app, ["run", str(path), "--out", str(out), "--trials", "1", "--horizon", "40",
                                   "--workers", "1", "--no-progress"])  # fmt: skip
    assert res.exit_code == 0, res.output
    assert "warning" in res.output
    trials = pd.read_parquet(out / "trials")
    assert len(trials) == len(plan.cells)
    assert sorted(set(trials["warning_time"])) == [0.0, 2.0, 4.0, 8.0, 16.0, 32.0]


def test_warning_time_refused_with_adversarial_angles() -> None:
    text = _text("[0, 2]", "periodic, period: 2, angles: {distribution: adversarial}")
    with pytest.raises(ScenarioError, match=r"defender\.warning_time=\[0\.0, 2\.0\]: adversarial angles"):
        parse_scenario(text)
    parse_scenario(_text("0", "periodic, period: 2, angles: {distribution: adversarial}"))
