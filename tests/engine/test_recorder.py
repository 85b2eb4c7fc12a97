"""The recorder's tables against the physics they describe: the intruder_path table (exact
constant-velocity segments), captured_by and the defender columns."""

from __future__ import annotations

import math
from functools import cache

import numpy as np
import pandas as pd
import pytest

from tdsim.engine import EngineOptions, TrialResult, TrialSpec, run_trial
from tdsim.engine.schema import INTRUDER_MODES, TABLES, column_names
from tdsim.model.arrivals import PeriodicArrivals, PoissonArrivals
from tdsim.model.params import PAPER_PARAMS as P
from tdsim.strategies import make_strategy

ALL = EngineOptions(record_path=True, record_events=True, record_intruder_path=True)


@cache
def run(period: float, seed: int, poisson: bool = False) -> TrialResult:
    arrivals = PoissonArrivals(1.0 / period) if poisson else PeriodicArrivals(period)
    spec = TrialSpec(P, arrivals, make_strategy("weighted_distance", 0.5), 300.0, ALL)
    return run_trial(spec, np.random.default_rng(seed))


RUNS = [(1.0, 0, False), (2.0, 1, False), (6.0, 2, False), (1.5, 3, True)]


def frames(res: TrialResult) -> dict[str, pd.DataFrame]:
    return {name: pd.DataFrame(cols) for name, cols in res.tables.items()}


def test_every_table_has_the_schema_columns_in_order() -> None:
    res = run(2.0, 1)
    assert set(res.tables) == set(TABLES)
    for name, cols in res.tables.items():
        if name == "trials":  # the runner adds the scenario's columns (seed, planner, game, ...)
            schema = column_names(name)
            assert [c for c in schema if c in cols] == list(cols)
        else:
            assert list(cols) == column_names(name)


@pytest.mark.parametrize(("period", "seed", "poisson"), RUNS)
def test_intruder_path_is_continuous_at_speed_nu_and_ends_at_the_fate(period: float, seed: int, poisson: bool) -> None:
    t = frames(run(period, seed, poisson))
    path, intr = t["intruder_path"], t["intruders"].set_index("intruder")
    assert set(path["mode"]) <= set(INTRUDER_MODES)
    assert set(path["intruder"]) == set(intr.index)
    nu, spawn = P.speed_ratio, P.spawn_radius
    for i, segs in path.groupby("intruder"):
        segs = segs.sort_values("seg")
        row = intr.loc[i]
        first, last = segs.iloc[0], segs.iloc[-1]
        assert first["t_start"] == row["t_arrival"] and first["mode"] == "radial" and first["defender"] == -1
        assert math.hypot(first["x_start"], first["y_start"]) == pytest.approx(spawn, abs=1e-12)
        assert last["t_end"] == row["t_end"]
        assert (last["x_end"], last["y_end"]) == (row["x_end"], row["y_end"])
        for k in range(len(segs) - 1):  # segments join exactly
            a, b = segs.iloc[k], segs.iloc[k + 1]
            assert (a["t_end"], a["x_end"], a["y_end"]) == (b["t_start"], b["x_start"], b["y_start"])
        for _, s in segs.iterrows():
            dt = s["t_end"] - s["t_start"]
            assert dt >= 0
            speed = math.hypot(s["vx"], s["vy"])
            assert speed == pytest.approx(nu, rel=1e-12) or speed == 0.0
            # a segment's end is its start moved by its velocity over at most its duration
            assert math.hypot(s["x_end"] - s["x_start"], s["y_end"] - s["y_start"]) <= speed * dt + 1e-9
            if s["mode"] == "radial":
                # radial: velocity points at the centre
                r = math.hypot(s["x_start"], s["y_start"])
                assert s["vx"] == pytest.approx(-nu * s["x_start"] / r, abs=1e-12)
                assert s["defender"] == -1
            else:
                assert s["defender"] == 0
        if row["outcome"] == "captured":
            assert last["mode"] == "capture_run" and row["captured_by"] == 0
        else:
            assert row["captured_by"] == -1
        if row["outcome"] == "breached":
            assert math.hypot(row["x_end"], row["y_end"]) == pytest.approx(P.target_radius, abs=1e-9)


@pytest.mark.parametrize(("period", "seed", "poisson"), RUNS)
def test_captures_happen_where_the_capturing_defender_is(period: float, seed: int, poisson: bool) -> None:
    t = frames(run(period, seed, poisson))
    intr, dpath = t["intruders"], t["defender_path"]
    captured = intr[intr["outcome"] == "captured"]
    assert len(captured) > 0
    for _, row in captured.iterrows():
        legs = dpath[(dpath["defender"] == row["captured_by"]) & (dpath["t_end"] == row["t_end"])]
        assert len(legs) >= 1
        leg = legs.iloc[0]
        assert math.hypot(leg["x_end"] - row["x_end"], leg["y_end"] - row["y_end"]) <= 1e-9


@pytest.mark.parametrize(("period", "seed", "poisson"), RUNS[:2])
def test_event_positions_lie_on_the_recorded_intruder_path(period: float, seed: int, poisson: bool) -> None:
    t = frames(run(period, seed, poisson))
    path, ev = t["intruder_path"], t["events"]
    checked = 0
    for _, e in ev[ev["kind"].isin(["arrival", "sensed", "captured", "breached", "escaped"])].iterrows():
        segs = path[(path["intruder"] == e["intruder"]) & (path["t_start"] <= e["t"]) & (path["t_end"] >= e["t"])]
        s = segs.iloc[0]
        x = s["x_start"] + s["vx"] * (e["t"] - s["t_start"])
        y = s["y_start"] + s["vy"] * (e["t"] - s["t_start"])
        assert math.hypot(x - e["x"], y - e["y"]) <= 1e-9, (e, s)
        checked += 1
    assert checked > 100


def test_defender_columns_of_events() -> None:
    ev = frames(run(2.0, 1))["events"]
    assert set(ev.loc[ev["kind"] == "arrival", "defender"]) == {-1}
    assert set(ev.loc[ev["kind"].isin(["epoch", "plan", "engaged"]), "defender"]) == {0}
    caught = ev[ev["kind"] == "captured"]
    assert len(caught) > 0 and set(caught["defender"]) == {0}


def test_paths_are_not_recorded_unless_asked() -> None:
    spec = TrialSpec(P, PeriodicArrivals(2.0), make_strategy("earliest_breach"), 50.0)
    res = run_trial(spec, np.random.default_rng(0))
    assert set(res.tables) == {"trials", "intruders"}
