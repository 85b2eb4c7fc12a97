"""tdsim.analysis on a tiny real run and on a hand-made results folder."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from tdsim import analysis
from tdsim.io.records import to_arrow, write_atomic
from tdsim.io.runner import execute
from tdsim.io.scenario import parse_scenario
from tdsim.model.params import PAPER_PARAMS

HORIZON = 40.0

SCENARIO = f"""
name: test-analysis
game: {{target_radius: 4, sensing_radius: 1, tsr_width: 5, speed_ratio: 0.75}}
arrivals: {{process: periodic, period: [2, 4]}}
defender: {{strategy: weighted_distance, weight: [0, 1]}}
run: {{horizon: {HORIZON}, trials: 2, seed: 11}}
record: [trials, intruders]
"""


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("analysis") / "run"
    execute(parse_scenario(SCENARIO), out, workers=1, progress=False)
    return out


# --------------------------------------------------------------------------------------
# a results folder written by hand: every number below is checked by eye
# --------------------------------------------------------------------------------------


@pytest.fixture
def handmade(tmp_path: Path) -> Path:
    """One cell, two trials. Trial 0: arrivals at 0, 2, 4 (captured at 3, breached at 5,
    active); trial 1: no intruder at all (as a Poisson trial may have)."""
    out = tmp_path / "hand"
    lab = {
        "scenario": "hand",
        "cell": "c0",
        "strategy": "weighted_distance",
        "weight": 0.25,
        "period": 2.0,
    }
    game = PAPER_PARAMS.as_dict()
    trials = {
        **{k: [v, v] for k, v in lab.items()},
        "trial": [0, 1],
        "seed": [1, 1],
        "planner": ["safe", "safe"],
        "arrivals": ["periodic(T=2)"] * 2,
        **{k: [v, v] for k, v in game.items()},
        "horizon": [6.0, 6.0],
        "n_arrived": [3, 0],
        "n_captured": [1, 0],
        "n_breached": [1, 0],
        "n_escaped": [0, 0],
        "n_active": [1, 0],
        "capture_fraction": [1 / 3, math.nan],
        "plan_deviations": [0, 0],
        "events": [10, 0],
        "epochs": [3, 0],
        "solves": [3, 0],
        "wall_seconds": [0.01, 0.0],
    }
    intruders = {
        **{k: [v] * 3 for k, v in lab.items()},
        "trial": [0, 0, 0],
        "intruder": [0, 1, 2],
        "t_arrival": [0.0, 2.0, 4.0],
        "theta_arrival": [0.0, 1.0, 2.0],
        "outcome": ["captured", "breached", "active"],
        "t_end": [3.0, 5.0, 6.0],
        "x_end": [7.0, 2.0, -3.0],
        "y_end": [0.5, 3.0, 7.0],
        "t_sensed": [2.0, math.nan, math.nan],
        "t_engaged": [2.0, math.nan, math.nan],
    }
    write_atomic(to_arrow("trials", trials), out / "trials" / "c0-t0000000-0000002.parquet")
    write_atomic(to_arrow("intruders", intruders), out / "intruders" / "c0-t0000000-0000002.parquet")
    return out


def test_handmade_counts_over_time(handmade: Path) -> None:
    ts = [0.0, 1.0, 2.0, 2.999, 3.0, 4.0, 5.0, 6.0]
    c = analysis.capture_fraction_over_time(handmade, ts)
    assert len(c) == 2 * len(ts)
    t0 = c[c["trial"] == 0].set_index("t")
    # arrivals at 0, 2, 4 count from their instant; the capture at 3, the breach at 5
    assert t0["arrived"].tolist() == [1, 1, 2, 2, 2, 3, 3, 3]
    assert t0["captured"].tolist() == [0, 0, 0, 0, 1, 1, 1, 1]
    assert t0["breached"].tolist() == [0, 0, 0, 0, 0, 0, 1, 1]
    assert t0.loc[3.0, "capture_fraction"] == pytest.approx(0.5)
    assert t0.loc[6.0, "capture_fraction"] == pytest.approx(1 / 3)
    t1 = c[c["trial"] == 1]
    assert (t1["arrived"] == 0).all() and t1["capture_fraction"].isna().all()
    s = analysis.summarize_over_time(c)
    # trial 1 has no defined fraction: n = 1, the mean is trial 0's value, no interval
    last = s[s["t"] == 6.0].iloc[0]
    assert last["n"] == 1 and last["mean"] == pytest.approx(1 / 3)
    assert math.isnan(last["sd"]) and math.isnan(last["ci95"])
    assert last["arrived"] == pytest.approx(1.5)


def test_handmade_shares_and_summary(handmade: Path) -> None:
    sh = analysis.outcome_shares(handmade).iloc[0]
    assert (sh["arrived"], sh["captured"], sh["breached"], sh["escaped"], sh["active"]) == (
        3,
        1,
        1,
        0,
        1,
    )
    assert sh["share_captured"] == pytest.approx(1 / 3)
    assert sh["share_active"] == pytest.approx(1 / 3)
    ps = analysis.period_summary(handmade).iloc[0]
    assert ps["n"] == 1  # the NaN trial has no fraction
    assert ps["mean"] == pytest.approx(1 / 3)
    assert ps["arrivals_mean"] == pytest.approx(1.5)


def test_default_times_handmade(handmade: Path) -> None:
    ts = analysis.default_times(handmade)
    assert ts[0] == pytest.approx(2.0) and ts[-1] == pytest.approx(6.0)
    assert np.all(np.diff(np.log(ts)) > 0)


# --------------------------------------------------------------------------------------
# loading
# --------------------------------------------------------------------------------------


def test_load_dtypes(run: Path) -> None:
    tr = analysis.load(run, "trials")
    intr = analysis.load(run, "intruders")
    assert len(tr) == 4 * 2
    for df in (tr, intr):
        assert df["weight"].dtype == np.float64 and df["period"].dtype == np.float64
        assert df["trial"].dtype == np.int64
        for c in ("scenario", "cell", "strategy"):
            assert pd.api.types.is_string_dtype(df[c])
    assert pd.api.types.is_string_dtype(intr["outcome"])
    assert set(intr["outcome"]) <= set(analysis.OUTCOMES)


def test_load_errors(run: Path, tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError, match=r"events") as ei:
        analysis.load(run, "events")
    assert str(run) in str(ei.value)
    with pytest.raises(FileNotFoundError, match="nowhere"):
        analysis.load(tmp_path / "nowhere", "trials")
    (tmp_path / "empty" / "trials").mkdir(parents=True)
    with pytest.raises(FileNotFoundError, match="trials"):
        analysis.load(tmp_path / "empty", "trials")
    with pytest.raises(ValueError, match="table="):
        analysis.load(run, "nope")


# --------------------------------------------------------------------------------------
# a real run
# --------------------------------------------------------------------------------------


def test_fraction_at_horizon_matches_trials(run: Path) -> None:
    c = analysis.capture_fraction_over_time(run, [HORIZON])
    tr = analysis.load(run, "trials")
    m = c.merge(tr, on=["cell", "trial"], suffixes=("", "_tr"))
    assert len(m) == len(tr)
    assert (m["arrived"] == m["n_arrived"]).all()
    assert (m["captured"] == m["n_captured"]).all()
    assert (m["breached"] == m["n_breached"]).all()
    np.testing.assert_allclose(m["capture_fraction"], m["capture_fraction_tr"], rtol=0, atol=1e-15)


def test_counts_over_time(run: Path) -> None:
    c = analysis.capture_fraction_over_time(run)
    assert c["t"].nunique() == 60
    assert c["t"].min() == pytest.approx(2.0) and c["t"].max() == pytest.approx(HORIZON)
    assert list(c.columns[:7]) == ["cell", "strategy", "weight", "period", "planner", "replan", "trial"]
    for _, g in c.groupby(["cell", "trial"]):
        g = g.sort_values("t")
        assert (np.diff(g["arrived"]) >= 0).all() and (np.diff(g["captured"]) >= 0).all()
        assert (g["captured"] + g["breached"] <= g["arrived"]).all()
        # periodic arrivals at 0, T, 2T, ... counted inclusively: floor(t/T) + 1 before the horizon
        T = g["period"].iloc[0]
        inside = g["t"] < HORIZON - 1e-9
        expect = np.floor(g.loc[inside, "t"] / T + 1e-12) + 1
        assert (g.loc[inside, "arrived"] == expect).all()
    # section IV: the first intruder is captured at rho_T/nu + 2 gamma rho_A = 10.095...
    p = PAPER_PARAMS
    t1 = p.tsr_width / p.speed_ratio + 2 * p.gamma * p.sensing_radius
    before = analysis.capture_fraction_over_time(run, [t1 - 1e-6, t1 + 1e-6])
    assert (before[before["t"] < t1]["captured"] == 0).all()
    assert (before[before["t"] > t1]["captured"] == 1).all()


def test_summaries(run: Path) -> None:
    tr = analysis.load(run, "trials")
    ps = analysis.period_summary(run)
    assert len(ps) == 4 and (ps["n"] == 2).all()
    for r in ps.itertuples(index=False):
        sub = tr[tr["cell"] == r.cell]["capture_fraction"]
        assert r.mean == pytest.approx(sub.mean())
        assert r.ci95 == pytest.approx(1.96 * sub.std(ddof=1) / math.sqrt(2))
        assert r.lo == pytest.approx(r.mean - r.ci95) and r.hi == pytest.approx(r.mean + r.ci95)
        # arrivals at 0, T, ..., < horizon: horizon / T of them
        assert r.arrivals_mean == pytest.approx(HORIZON / r.period)
    assert set(ps["period"]) == {2.0, 4.0} and set(ps["weight"]) == {0.0, 1.0}

    sh = analysis.outcome_shares(run)
    cols = [f"share_{o}" for o in analysis.OUTCOMES]
    np.testing.assert_allclose(sh[cols].sum(axis=1), 1.0)
    intr = analysis.load(run, "intruders")
    for r in sh.itertuples(index=False):
        vc = intr[intr["cell"] == r.cell]["outcome"].value_counts()
        for o in analysis.OUTCOMES:
            assert getattr(r, o) == vc.get(o, 0)

    curves = analysis.capture_fraction_over_time(run, [10.0, 20.0, HORIZON])
    s = analysis.summarize_over_time(curves)
    assert len(s) == 4 * 3 and (s["n"] == 2).all()
    at_h = s[s["t"] == HORIZON].set_index("cell")["mean"]
    np.testing.assert_allclose(at_h.loc[ps["cell"]].to_numpy(), ps["mean"].to_numpy())
    assert analysis.game_parameters(run) == [PAPER_PARAMS.as_dict()]


def test_cell_summary_keeps_replan_cells_apart(tmp_path: Path) -> None:
    """Cells that differ only in the replan rule are summarised apart (they used to be pooled),
    and the printed summary shows the rule."""
    from tdsim.analysis import cell_summary as summarize
    from tdsim.analysis import format_summary

    text = """
name: replan-pair
arrivals: {process: periodic, period: 2}
defender: {strategy: earliest_breach, replan: [capture, arrival]}
run: {horizon: 60, trials: 3, seed: 5}
"""
    execute(parse_scenario(text), tmp_path, workers=1, progress=False)
    tr = analysis.load(tmp_path, "trials")
    assert set(tr["replan"]) == {"capture", "arrival"}
    s = summarize(tr)
    assert len(s) == 2 and set(s["replan"]) == {"capture", "arrival"}
    assert (s["trials"] == 3).all()
    for r in s.itertuples(index=False):
        sub = tr[tr["replan"] == r.replan]["capture_fraction"]
        assert r.capture_fraction == pytest.approx(sub.mean())
        assert r.ci95 == pytest.approx(1.96 * sub.std(ddof=1) / math.sqrt(3))
    text_out = format_summary(s)
    assert "replan" in text_out.splitlines()[0] and "arrival" in text_out
    single = summarize(tr[tr["replan"] == "capture"].head(1))
    assert math.isnan(single["ci95"].iloc[0]) and "n/a" in format_summary(single)


def test_the_summary_names_the_intruders_rule_of_each_cell(tmp_path: Path) -> None:
    """Cells that differ only in the capture-point rule (or the angle distribution) are printed with it:
    without the column the two rows of a farthest/lure sweep were indistinguishable."""
    from tdsim.analysis import cell_summary as summarize
    from tdsim.analysis import format_summary

    text = """
name: capture-point-pair
arrivals: {process: periodic, period: 8}
defender: {strategy: earliest_breach}
intruders: {capture_point: [farthest, lure], capture_candidates: 8}
run: {horizon: 40, trials: 2, seed: 5}
"""
    execute(parse_scenario(text), tmp_path, workers=1, progress=False)
    s = summarize(analysis.load(tmp_path, "trials"))
    assert list(s["capture_point"]) == ["farthest", "lure"] and set(s["angles"]) == {"uniform"}
    lines = format_summary(s).splitlines()
    assert "capture point" in lines[0] and "angles" not in lines[0]
    assert [line.split()[4] for line in lines[1:]] == ["farthest", "lure"]
    assert "capture point" not in format_summary(s[s["capture_point"] == "farthest"]).splitlines()[0]


CANDIDATES = """
name: candidate-pair
arrivals:
  process: periodic
  period: 8
  angles: [{distribution: adversarial, candidates: 360}, {distribution: adversarial, candidates: 359}]
defender: {strategy: weighted_distance, weight: [0, 0.5]}
run: {horizon: 40, trials: 2, seed: 3}
record: [trials]
"""


def test_cells_that_differ_only_in_the_candidate_count_stay_apart(tmp_path: Path) -> None:
    """An adversarial sweep over the candidate count: the summary, its printed text and the paired
    differences keep the 360- and 359-candidate cells apart (the printed rows used to be identical)."""
    from tdsim.analysis import cell_summary as summarize
    from tdsim.analysis import format_summary

    execute(parse_scenario(CANDIDATES), tmp_path, workers=1, progress=False)
    s = summarize(analysis.load(tmp_path, "trials"))
    assert len(s) == 4 and (s["trials"] == 2).all()
    assert sorted(s["angle_candidates"]) == [359, 359, 360, 360]
    lines = format_summary(s).splitlines()
    assert "angle candidates" in lines[0] and "angles" in lines[0]
    column = lines[0].split().index("candidates") - 1  # 'angle candidates' is two words in the header
    assert [line.split()[column] for line in lines[1:]] == ["359", "360", "359", "360"]
    assert len(set(lines[1:])) == 4
    one = format_summary(s[s["angle_candidates"] == 360]).splitlines()[0]
    assert "angles" in one and "candidates" not in one  # one count: nothing to tell apart
    d = analysis.paired_differences(tmp_path)
    assert sorted(d["angle_candidates"]) == [359, 360] and (d["n"] == 2).all()
    tr = analysis.load(tmp_path, "trials").set_index("cell")
    for r in d.itertuples(index=False):
        assert set(tr.loc[[r.ref_cell], "angle_candidates"]) == {r.angle_candidates}


def test_the_candidate_count_of_other_angles_prints_as_a_dash() -> None:
    from tdsim.analysis import format_summary

    row = {"strategy": "earliest_breach", "weight": 0.0, "period": 8.0, "planner": "safe", "replan": "capture"}
    row |= {"trials": 1, "capture_fraction": 0.5, "ci95": math.nan, "arrived": 2, "captured": 1, "breached": 1}
    row |= {"escaped": 0, "deviations": 0, "events_per_s": 1.0, "us_per_intruder": 1.0}
    df = pd.DataFrame([row | {"angles": "uniform", "angle_candidates": math.nan}])
    df = pd.concat([df, pd.DataFrame([row | {"angles": "adversarial", "angle_candidates": 24.0}])], ignore_index=True)
    lines = format_summary(df).splitlines()
    column = lines[0].split().index("candidates") - 1
    assert [line.split()[column] for line in lines[1:]] == ["-", "24"]


def test_paired_differences_pair_each_capture_point_rule_with_its_own_reference(tmp_path: Path) -> None:
    """A lure cell is paired with Earliest Breach under lure, never with Earliest Breach under farthest (a
    capture-point sweep paired every cell with both references, mixing the rules and doubling the rows)."""
    text = """
name: capture-point-pairs
arrivals: {process: periodic, period: 8}
defender: {strategy: weighted_distance, weight: [0, 0.5]}
intruders: {capture_point: [farthest, lure], capture_candidates: 8}
run: {horizon: 80, trials: 3, seed: 2}
"""
    execute(parse_scenario(text), tmp_path, workers=1, progress=False)
    tr = analysis.load(tmp_path, "trials").set_index("cell")
    d = analysis.paired_differences(tmp_path)
    assert sorted(d["capture_point"]) == ["farthest", "lure"] and (d["n"] == 3).all()
    for r in d.itertuples(index=False):
        ref = tr.loc[[r.ref_cell]]
        assert set(ref["capture_point"]) == {r.capture_point} and set(ref["weight"]) == {0.0}


def test_paired_differences_against_earliest_breach(tmp_path: Path) -> None:
    """Each cell's difference is the mean over trials of its capture fraction minus Earliest
    Breach's on the same trial (same period and replan rule); the reference is left out."""
    text = """
name: pairs
arrivals: {process: periodic, period: [1, 2]}
defender: {strategy: weighted_distance, weight: [0, 1], replan: [capture, arrival]}
run: {horizon: 80, trials: 4, seed: 11}
"""
    execute(parse_scenario(text), tmp_path, workers=1, progress=False)
    d = analysis.paired_differences(tmp_path)
    assert len(d) == 4 and set(d["weight"]) == {1.0} and (d["n"] == 4).all()
    tr = analysis.load(tmp_path, "trials")
    for r in d.itertuples(index=False):
        mine = tr[(tr["weight"] == 1.0) & (tr["period"] == r.period) & (tr["replan"] == r.replan)]
        ref = tr[(tr["weight"] == 0.0) & (tr["period"] == r.period) & (tr["replan"] == r.replan)]
        assert r.ref_cell == ref["cell"].iloc[0]
        per_trial = mine.set_index("trial")["capture_fraction"] - ref.set_index("trial")["capture_fraction"]
        assert r.mean == pytest.approx(per_trial.mean(), abs=1e-15)
        assert r.sd == pytest.approx(per_trial.std(ddof=1), abs=1e-15)
    no_ref = tr[tr["weight"] == 1.0]
    cols = {c: no_ref[c].tolist() for c in no_ref.columns}
    write_atomic(to_arrow("trials", cols), tmp_path / "x" / "trials" / "a.parquet")
    assert analysis.paired_differences(tmp_path / "x").empty
