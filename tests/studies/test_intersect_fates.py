"""`tdsim teams-intersect` (tdsim.studies.intersect_fates): pair against intersect on the same trials."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

import tdsim.engine.game as game_module
from tdsim.cli import app
from tdsim.engine.intersection_contacts import joint_full_info
from tdsim.studies.intersect_fates import SCENARIO, fates_text, intersect_fates


def test_the_rules_differ_only_where_the_intersection_decided() -> None:
    table = intersect_fates(trials=1, horizon=60.0, periods=(2.0,))
    assert game_module.joint_full_info is joint_full_info  # the counting wrapper is gone
    assert sorted(zip(table["team_size"], table["assignment"], strict=True)) == [
        (size, rule) for size in (2, 3, 4) for rule in ("independent", "optimal")
    ]
    assert set(table["period"]) == {2.0}
    assert (table["traps"] <= table["joint_captures"]).all()
    assert (table["joint_captures"] <= table["joint_contacts"]).all()
    assert (table["changed"] <= table["intruders"]).all()
    alike = table[table["joint_contacts"] == 0]  # nothing for the intersection to decide: the same game
    assert ((alike["changed"] == 0) & (alike["pair"] == alike["intersect"])).all()
    assert (table["joint_contacts"] > 0).any()
    text = fates_text(table, SCENARIO, 1, 60.0, 2023)
    assert text.startswith("team-periodic.yaml: 1 trials x horizon 60, seed 2023") and text.count("\n") == 2 + len(
        table
    )


def test_bad_options_are_refused() -> None:
    with pytest.raises(ValueError, match=r"trials=0: must be >= 1"):
        intersect_fates(trials=0)
    r = CliRunner().invoke(app, ["teams-intersect", "--periods", "1,x"])
    assert r.exit_code == 2 and "--periods='1,x': give comma-separated numbers" in r.output
