"""`tdsim study` end to end at a tiny size: tuning, evaluation rows, bounds, clairvoyant, report, resume."""

from __future__ import annotations

import functools
import math
from pathlib import Path
from typing import Any

import pandas as pd

from tdsim.studies.study import run_study
from tdsim.studies.study_rows import BOUND_RULE, Row, evaluate_rows, rollout_factory

TINY = {
    "periods": [3.0, 8.0],
    "tune": {"run.trials": 2, "run.horizon": 25.0},
    "eval": {"trials": 2, "horizon": 40.0, "bound_trials": 2, "team_trials": 1, "warnings": [4.0]},
    "rollout": {"periods": [8.0], "trials": 1, "samples": 1, "lookahead": 5.0},
    "offline": {"periods": [8.0], "arrivals": 4, "trials": 2, "limit": 5.0},
}


def test_study_writes_its_report_and_resumes(tmp_path: Path) -> None:
    # an extra policy through the hook (here rollout under another label)
    extra = {"lookahead_10": functools.partial(rollout_factory, samples=1, lookahead=10.0)}
    path = run_study(tmp_path, workers=1, size=TINY, policies=extra)
    text = path.read_text()
    for heading in (
        "Capture fraction against T (periodic arrivals)",
        "best policy's gain over Earliest Breach",
        "Poisson arrivals of the same rate",
        "A team of 2",
        "The upper bound holds trial by trial",
        "What each yardstick is and is not",
        "Online, warned, offline and the bound, per T (short instances)",
        "Competitive ratios against the free-motion optimum",
        "The online/offline gap, decomposed",
        "The value of information",
    ):
        assert heading in text
    assert "lookahead_10" in text
    rows = pd.read_csv(tmp_path / "rows.csv")
    labels = set(rows["label"])
    assert {"earliest_breach", "best_wait", "best_decline", "rollout", "upper_bound", "lookahead_10"} <= labels
    assert {"team2_earliest_breach", "team2_upper_bound"} <= labels
    assert set(rows["process"]) == {"periodic", "poisson"}
    # tuning and evaluation use different seeds
    tune = pd.read_parquet(tmp_path / "tune" / "study-wait" / "trials")
    assert set(tune["seed"]) == {2024} and set(rows["seed"]) == {2023}
    # the chain bound holds on every trial where it was computed (same arrivals)
    bound = rows[rows["label"] == "upper_bound"].set_index(["process", "period", "trial"])["n_captured"]
    for _, r in rows[(rows["kind"] == "policy") & ~rows["label"].str.startswith("team2")].iterrows():
        key = (r["process"], r["period"], r["trial"])
        if key in bound.index:
            assert r["n_captured"] <= bound[key]
    offline = pd.read_csv(tmp_path / "offline.csv")
    assert len(offline) == 2 and (offline["horizon"] == 32.0).all()
    # the yardsticks in order on every instance: online <= free-motion optimum <= chain bound
    assert (offline["chain_bound"] >= offline["offline"]).all() and (offline["offline"] >= offline["online"]).all()
    assert (offline["offline"] >= offline["api"]).all() and offline["free_proven"].all()
    short = pd.read_csv(tmp_path / "offline_rows.csv")
    m = short.merge(offline, on=["period", "trial"])
    assert len(m) >= 2 * 4 and (m["n_captured"] <= m["offline"]).all()  # every policy there, none above
    assert set(rows["warning_time"]) == {0.0, 12.0, 32.0}  # w = 4T at T = 3 and 8
    assert set(short["warning_time"]) == {0.0, 32.0}
    for figure in ("study_capture_vs_period.png", "study_value_of_information.png"):
        assert (tmp_path / "figures" / figure).stat().st_size > 0
    assert not math.isnan(rows["capture_fraction"].mean())
    before = rows.to_dict("records")
    run_study(tmp_path, workers=1, size=TINY, policies=extra)  # everything resumes: the same rows
    assert pd.read_csv(tmp_path / "rows.csv").to_dict("records") == before


def test_the_study_command_writes_the_new_tables_and_figures(tmp_path: Path, monkeypatch: Any) -> None:
    # `tdsim study --quick` as a user runs it, with the quick size shrunk to seconds
    from typer.testing import CliRunner

    from tdsim.cli import app
    from tdsim.studies import study

    monkeypatch.setitem(study.SIZES, "quick", TINY)
    res = CliRunner().invoke(app, ["study", "--quick", "--out", str(tmp_path), "--workers", "1", "--no-progress"])
    assert res.exit_code == 0, res.output
    text = (tmp_path / "STUDY.md").read_text()
    assert "Size: **quick** (REDUCED SIZE)" in text
    per_t = text.split("## Online, warned, offline and the bound, per T (short instances)")[1].split("## ")[0]
    assert "| T | trials | proven | Earliest Breach | best online | best warned, w = 1T |" in per_t
    assert "| 8 | 2 | 2/2 |" in per_t  # one row per period of the short instances, both searches proven
    row = next(line for line in per_t.splitlines() if line.startswith("| 8 |")).split(" | ")
    assert row[5:7] == ["not run", "not run"] and row[7] != "not run"  # only w = 4T was asked for
    assert "| 8 | EB |" in text.split("## The value of information")[1]
    assert "| T | gap | recovered by warning (4T) | remains |" in text
    for name in ("offline.csv", "offline_rows.csv", "figures/study_value_of_information.png"):
        assert (tmp_path / name).stat().st_size > 0


def test_study_size_errors(tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from tdsim.cli import app

    res = CliRunner().invoke(app, ["study", "--out", str(tmp_path), "--size", "huge"])
    assert res.exit_code != 0 and "--size 'huge'" in res.output
    res = CliRunner().invoke(app, ["study", "--out", str(tmp_path), "--quick", "--size", "full"])
    assert res.exit_code != 0 and "disagree" in res.output
    assert not any(tmp_path.iterdir())  # nothing ran


def test_best_gain_picks_by_the_paired_gain_not_by_means_over_different_trials() -> None:
    from tdsim.studies.study import best_gain

    reference = [0.9, 0.9, 0.9, 0.9, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1]
    rows = []
    for period in (1.0, 2.0):
        for trial, value in enumerate(reference):
            rows.append(("earliest_breach", period, trial, value))
            # waiting gains 0.01 on every trial at T = 1 and loses 0.01 at T = 2
            rows.append(("best_wait", period, trial, value + (0.01 if period == 1.0 else -0.01)))
            if trial < 4:  # rollout plays only the first four (high) trials, equal to the reference
                rows.append(("rollout", period, trial, value))
    evaluation = pd.DataFrame(rows, columns=["label", "period", "trial", "capture_fraction"])
    evaluation["process"] = "periodic"
    evaluation["seconds"] = 0.0
    table = best_gain(evaluation).set_index("period")
    # rollout's plain mean (0.9 on its four trials) is the highest, but it gains nothing
    assert table.loc[1.0, "policy"] == "best_wait"
    assert math.isclose(table.loc[1.0, "gain"], 0.01)
    assert table.loc[1.0, "n"] == 10
    # nothing gains at T = 2: Earliest Breach is the answer, with gain 0
    assert table.loc[2.0, "policy"] == "earliest_breach"
    assert table.loc[2.0, "gain"] == 0.0


def test_windowed_bound_rows_of_another_rule_are_computed_again(tmp_path: Path) -> None:
    rows = [
        Row("upper_bound", "periodic", 4.0, kind="bound", bound_window=20.0),
        Row("one_chain", "periodic", 4.0, kind="bound"),
        Row("earliest_breach", "periodic", 4.0),
    ]
    path = tmp_path / "rows.csv"
    logs: list[str] = []
    first = evaluate_rows(path, rows, 2, 40.0, 2023, workers=1, log=logs.append)
    assert set(first["bound_rule"]) == {BOUND_RULE, "one-chain", "policy"}
    cols = ["label", "trial", "n_captured"]
    windowed = first["bound_window"] > 0.0

    def tamper(df: pd.DataFrame) -> None:
        # a wrong number on the windowed rows (a rerun must replace it), a mark on the others
        # (a rerun must keep it)
        df.loc[df["bound_window"] > 0.0, "n_captured"] = 999
        df.loc[~(df["bound_window"] > 0.0), "seconds"] = -1.0
        df.to_csv(path, index=False)

    # a file of the version before the rule was recorded: windowed bound rows of unknown rule
    old = pd.read_csv(path).drop(columns=["bound_rule"])
    tamper(old)
    logs.clear()
    again = evaluate_rows(path, rows, 2, 40.0, 2023, workers=1, log=logs.append)
    assert any("2 windowed bound row(s)" in m and "computed again" in m for m in logs)
    assert "1 task(s)" in " ".join(logs)  # only the windowed bound's trials ran again
    assert again.sort_values(cols)[cols].to_dict("records") == first.sort_values(cols)[cols].to_dict("records")
    assert (again.loc[~(again["bound_window"] > 0.0), "seconds"] == -1.0).all()
    assert int(windowed.sum()) == 2
    # a rule recorded, but another one: computed again too
    other = pd.read_csv(path)
    other.loc[other["bound_window"] > 0.0, "bound_rule"] = "contact-windows"
    tamper(other)
    logs.clear()
    third = evaluate_rows(path, rows, 2, 40.0, 2023, workers=1, log=logs.append)
    assert "1 task(s)" in " ".join(logs)
    assert third.sort_values(cols)[cols].to_dict("records") == first.sort_values(cols)[cols].to_dict("records")
    assert (third.loc[~(third["bound_window"] > 0.0), "seconds"] == -1.0).all()
