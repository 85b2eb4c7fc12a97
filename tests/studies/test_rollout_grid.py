"""`tdsim rollout-grid` (tdsim.studies.rollout_grid): rows on the same trials, paired differences, errors."""

from __future__ import annotations

import math

import pytest
from typer.testing import CliRunner

from tdsim.cli import app
from tdsim.strategies import make_strategy
from tdsim.studies.rollout_grid import grid_markdown, play, rollout_grid


def test_rows_are_paired_on_the_same_trials() -> None:
    table = rollout_grid(2.0, trials=2, horizon=20.0, grid=((1, 5.0), (2, 5.0)))
    assert list(table["policy"]) == ["Earliest Breach", "rollout M = 1, H = 5", "rollout M = 2, H = 5"]
    eb = [play(make_strategy("earliest_breach"), 2.0, 20.0, i)[0] for i in range(2)]
    assert table["capture_fraction"].iloc[0] == sum(eb) / 2
    for _, row in table.iloc[1:].iterrows():
        # the mean paired difference is the difference of the means (same trials, same order)
        assert row["minus_eb"] == pytest.approx(row["capture_fraction"] - table["capture_fraction"].iloc[0], abs=1e-12)
        assert math.isfinite(row["ci95"]) and row["ci95"] >= 0
    assert (table["ms_per_decision"] > 0).all()
    text = grid_markdown(table, 2.0, 2, 20.0)
    assert text.startswith("T = 2, 2 trials x horizon 20\n| policy |") and text.count("\n") == 6


def test_bad_sizes_are_refused() -> None:
    with pytest.raises(ValueError, match=r"trials=0: must be >= 1"):
        rollout_grid(trials=0)
    r = CliRunner().invoke(app, ["rollout-grid", "--trials", "0"])
    assert r.exit_code == 2 and "--trials=0: must be >= 1" in r.output
    r = CliRunner().invoke(app, ["rollout-grid", "--period", "-1"])
    assert r.exit_code == 2 and "both must be finite and > 0" in r.output
