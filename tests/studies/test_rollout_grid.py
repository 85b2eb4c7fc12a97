"""`tdsim rollout-grid` (tdsim.studies.rollout_grid): rows on the same trials, paired differences, the
quick sweep, errors."""

from __future__ import annotations

import math

import pytest
from typer.testing import CliRunner

from tdsim.cli import app
from tdsim.strategies import make_strategy
from tdsim.studies.rollout_grid import QUICK, GridSize, grid_markdown, play, rollout_grid, sweep
from tdsim.studies.study_rows import warning_supported


def test_rows_are_paired_on_the_same_trials() -> None:
    table = rollout_grid(2.0, trials=2, horizon=20.0, grid=((1, 5.0), (2, 5.0, "lost")))
    assert list(table["policy"]) == [
        "Earliest Breach",
        "rollout M = 1, H = 5, end fates",
        "rollout M = 2, H = 5, end lost",
    ]
    eb = [play(make_strategy("earliest_breach"), 2.0, 20.0, i)[0] for i in range(2)]
    assert table["capture_fraction"].iloc[0] == sum(eb) / 2
    for _, row in table.iloc[1:].iterrows():
        # the mean paired difference is the difference of the means (same trials, same order)
        assert row["minus_eb"] == pytest.approx(row["capture_fraction"] - table["capture_fraction"].iloc[0], abs=1e-12)
        assert math.isfinite(row["ci95"]) and row["ci95"] >= 0
        assert row["beats_eb"] == (row["minus_eb"] - row["ci95"] > 0)
    assert (table["ms_per_decision"] > 0).all() and (table["decisions"] > 0).all()
    text = grid_markdown(table, 2, 20.0)
    assert text.startswith("T = 2, warning 0 T, 2 trials x horizon 20\n| policy |")
    assert "ms per decision" in text and "Beats Earliest Breach (paired 95% interval above 0)" in text


def test_the_quick_sweep_crosses_samples_windows_and_ends() -> None:
    table = sweep(QUICK, skip_unsupported=True)
    rollouts = table[table["policy"] != "Earliest Breach"]
    told = 1 + len(QUICK.told)  # each rollout again, told the true arrivals ahead
    assert len(rollouts) == len(QUICK.samples) * len(QUICK.lookaheads) * len(QUICK.ends) * len(QUICK.periods) * told
    assert set(rollouts["told"]) == {0.0, *QUICK.told}
    assert set(rollouts["end"]) == set(QUICK.ends) and set(rollouts["samples"]) == set(QUICK.samples)
    r = CliRunner().invoke(app, ["rollout-grid", "--quick"])
    assert r.exit_code == 0, r.output
    assert r.output.count("| rollout M = ") == len(rollouts)


def test_bad_sizes_are_refused() -> None:
    with pytest.raises(ValueError, match=r"trials=0: must be >= 1"):
        rollout_grid(trials=0)
    with pytest.raises(ValueError, match=r"ends=\['soon'\]: give one or more of fates, lost, captures"):
        GridSize((2.0,), 1, 10.0, (1,), (5.0,), ("soon",))
    with pytest.raises(ValueError, match=r"told=\[0.0\]: give finite multiples of T > 0"):
        GridSize((2.0,), 1, 10.0, (1,), (5.0,), told=(0.0,))
    with pytest.raises(ValueError, match=r"samples=\[0\]: give one or more integers >= 1"):
        GridSize((2.0,), 1, 10.0, (0,), (5.0,))
    r = CliRunner().invoke(app, ["rollout-grid", "--trials", "0"])
    assert r.exit_code == 2 and "--trials=0: must be >= 1" in r.output
    r = CliRunner().invoke(app, ["rollout-grid", "--period", "-1"])
    assert r.exit_code == 2 and "both must be finite and > 0" in r.output
    r = CliRunner().invoke(app, ["rollout-grid", "--samples", "four"])
    assert r.exit_code == 2 and "--samples='four': give comma-separated numbers" in r.output
    r = CliRunner().invoke(app, ["rollout-grid", "--quick", "--full"])
    assert r.exit_code == 2 and "give one of them" in r.output
    # the options' own names, not the GridSize fields they fill
    for option, value, rule in (
        ("--samples", "0", "give one or more integers >= 1"),
        ("--lookahead", "-1", "give one or more finite numbers >= 0"),
        ("--end", "soon", "give one or more of fates, lost, captures"),
        ("--warning", "-1", "give one or more finite multiples of T >= 0"),
        ("--told", "0", "give finite multiples of T > 0"),
    ):
        r = CliRunner().invoke(app, ["rollout-grid", option, value])
        assert r.exit_code == 2 and f"{option}=[" in r.output and rule in r.output, (option, r.output)


def test_rows_with_warning_time_are_paired_against_earliest_breach_warned_alike() -> None:
    assert warning_supported()
    table = rollout_grid(2.0, trials=2, horizon=20.0, grid=((1, 5.0),), warning=2.0)
    assert set(table["warning"]) == {2.0}
    warned = [play(make_strategy("earliest_breach"), 2.0, 20.0, i, warning=2.0)[0] for i in range(2)]
    assert table["capture_fraction"].iloc[0] == sum(warned) / 2
    r = CliRunner().invoke(
        app, ["rollout-grid", "--warning", "0,1", "--trials", "1", "--horizon", "10", "--samples", "1"]
    )
    assert r.exit_code == 0, r.output
    assert "T = 2, warning 0 T" in r.output and "T = 2, warning 1 T" in r.output


def test_a_told_decider_sees_exactly_the_next_true_arrivals() -> None:
    from tdsim.io.trial_specs import trial_rng
    from tdsim.model.arrivals import PeriodicArrivals

    seen: list[tuple[float, tuple]] = []

    class Recorder:
        name, pure = "recorder", True

        def choose(self, ctx: object) -> int | None:
            seen.append((ctx.time, ctx.announced))  # type: ignore[attr-defined]
            return make_strategy("earliest_breach").choose(ctx)  # type: ignore[arg-type]

    told, _ = play(Recorder(), 2.0, 30.0, 1, told=3.0)
    assert told == play(make_strategy("earliest_breach"), 2.0, 30.0, 1)[0]  # telling changes no choice of EB
    arrivals = PeriodicArrivals(2.0).schedule(30.0, trial_rng(2023, 1))
    assert seen
    for now, announced in seen:
        expected = [(a.t, a.theta) for a in arrivals if now < a.t <= now + 6.0]
        assert [(a.time, a.angle) for a in announced] == expected
