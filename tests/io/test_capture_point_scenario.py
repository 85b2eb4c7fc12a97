"""intruders.capture_point and capture_candidates in scenario files: the sweep, the cell keys, the
errors (before any work), untrusted plug-ins, and the recorded column from `tdsim run`."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from tdsim.io.runner import execute
from tdsim.io.scenario import ScenarioError, parse_scenario

BASE = """
name: lure-sweep
game: {target_radius: 4, sensing_radius: 1, tsr_width: 5, speed_ratio: 0.75}
arrivals: {process: periodic, period: 8}
defender: {strategy: earliest_breach}
run: {horizon: 60, trials: 2, seed: 7}
"""


def test_capture_point_sweeps_and_farthest_keeps_its_key() -> None:
    plain = parse_scenario(BASE)
    swept = parse_scenario(BASE + "intruders: {capture_point: [farthest, lure], capture_candidates: 32}\n")
    assert [c.options.capture_point for c in swept.cells] == ["farthest", "lure"]
    assert swept.cells[0].key == plain.cells[0].key  # today's cells keep their keys
    assert swept.cells[1].key != plain.cells[0].key
    assert swept.cells[1].options.capture_candidates == 32
    assert ("intruders.capture_point", "lure") in swept.cells[1].sweep
    other = parse_scenario(BASE + "intruders: {capture_point: lure, capture_candidates: 16}\n")
    assert other.cells[0].key != swept.cells[1].key  # another candidate set is another cell


@pytest.mark.parametrize(
    ("intruders", "message"),
    [
        ("{capture_point: nearest}", r"intruders\.capture_point.*'nearest': must be one of farthest, lure"),
        ("{capture_point: []}", r"intruders\.capture_point.*empty list"),
        ("{capture_point: [lure, lure]}", r"intruders\.capture_point: the list gives 'lure' twice"),
        ("{capture_candidates: 0}", r"intruders\.capture_candidates.*greater than or equal to 1"),
        ("{capture_point: 'no_such_module_xyz:Rule'}", r"capture_point: .*'no_such_module_xyz:Rule': cannot import"),
        ("{capture_point: 'tests.engine.test_capture_points:NoChoose'}", r"not a class with a choose\(ctx\) method"),
    ],
)  # fmt: skip
def test_bad_values_are_refused_with_the_field(intruders: str, message: str) -> None:
    with pytest.raises(ScenarioError, match=message):
        parse_scenario(BASE + f"intruders: {intruders}\n")


def test_printed_capture_time_needs_the_farthest_point() -> None:
    text = BASE.replace("{strategy: earliest_breach}", "{strategy: earliest_breach, capture_time: printed}")
    with pytest.raises(ScenarioError, match=r"capture_time 'printed' .* needs intruders\.capture_point 'farthest'"):
        parse_scenario(text + "intruders: {capture_point: [farthest, lure]}\n")


def test_untrusted_plugins_are_listed_not_imported() -> None:
    plan = parse_scenario(BASE + "intruders: {capture_point: 'no_such_module_xyz:Rule'}\n", trust_code=False)
    assert plan.plugins == ("no_such_module_xyz:Rule",)


def test_run_records_the_capture_point(tmp_path: Path) -> None:
    plan = parse_scenario(BASE + "intruders: {capture_point: [farthest, lure]}\n")
    execute(plan, tmp_path, workers=1, progress=False)
    trials = pd.read_parquet(tmp_path / "trials")
    assert sorted(trials["capture_point"].unique()) == ["farthest", "lure"]
    assert len(trials) == 4
