"""tdsim.analysis.positions: exact positions from the recorded paths.

Checked against an independent interpolation of the tables (between the segments' recorded end
points, not along their velocities) at random times, and against the events table's positions
at every event time, on a hand-made game and on a real run (the engine's recorded table).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from tdsim import analysis
from tdsim.analysis.positions import PathsError, load_paths
from tdsim.io.runner import execute
from tdsim.io.scenario import parse_scenario
from tests.support import synthetic_game as sg

INTRUDER_EVENTS = ("arrival", "sensed", "captured", "breached", "escaped")
DEFENDER_EVENTS = ("engaged", "epoch", "deviation")

REAL = """
name: test-positions
game: {target_radius: 4, sensing_radius: 1, tsr_width: 5, speed_ratio: 0.75}
arrivals: {process: periodic, period: [2, 8]}
defender: {strategy: weighted_distance, weight: 0.25}
run: {horizon: 60, trials: 2, seed: 7}
record: [trials, intruders, defender_path, intruder_path, events]
"""


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return sg.write(tmp_path_factory.mktemp("positions") / "synthetic")


@pytest.fixture(scope="module")
def real(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("positions") / "real"
    execute(parse_scenario(REAL), out, workers=1, progress=False)
    return out


class _Interpolation:
    """Linear interpolation between a body's recorded end points (not along its velocities)."""

    def __init__(self, seg: pd.DataFrame) -> None:
        seg = seg.sort_values("seg")
        self.ts = np.r_[seg["t_start"].to_numpy(float), seg["t_end"].to_numpy(float)[-1:]]
        self.xs = np.r_[seg["x_start"].to_numpy(float), seg["x_end"].to_numpy(float)[-1:]]
        self.ys = np.r_[seg["y_start"].to_numpy(float), seg["y_end"].to_numpy(float)[-1:]]

    def __call__(self, t: float) -> tuple[float, float] | None:
        """None outside the path's time span."""
        if not self.ts[0] <= t <= self.ts[-1]:
            return None
        return float(np.interp(t, self.ts, self.xs)), float(np.interp(t, self.ts, self.ys))


def _check_random_times(out: Path, cell: str, trial: int, n: int, rng: np.random.Generator) -> None:
    paths = load_paths(out, cell, trial)
    dp = analysis.load(out, "defender_path")
    ip = analysis.load(out, "intruder_path")
    defender = _Interpolation(dp[(dp["cell"] == cell) & (dp["trial"] == trial)])
    ip = ip[(ip["cell"] == cell) & (ip["trial"] == trial)]
    bodies = {int(i): _Interpolation(g) for i, g in ip.groupby("intruder")}
    times = np.r_[rng.uniform(0.0, paths.horizon, n), 0.0, paths.horizon]
    for t in times:
        pos = paths.at(float(t))
        want_d = defender(float(t))
        assert want_d is not None
        assert pos.defenders[0] == pytest.approx(want_d, abs=1e-9)
        want = {i: f(float(t)) for i, f in bodies.items()}
        want = {i: xy for i, xy in want.items() if xy is not None}
        assert set(pos.intruders) == set(want), t
        for i, xy in want.items():
            assert pos.intruders[i] == pytest.approx(xy, abs=1e-9), (t, i)


def _check_event_times(out: Path, cell: str, trial: int) -> int:
    paths = load_paths(out, cell, trial)
    assert paths.events is not None
    checked = 0
    for e in paths.events.itertuples(index=False):
        pos = paths.at(e.t)
        if e.kind in INTRUDER_EVENTS:
            assert e.intruder in pos.intruders, (e.kind, e.t, e.intruder)
            got = pos.intruders[e.intruder]
        elif e.kind in DEFENDER_EVENTS:
            got = pos.defenders[0]
        else:
            continue  # 'plan' logs the planned point, not a body
        assert got == pytest.approx((e.x, e.y), abs=1e-9), (e.kind, e.t, e.intruder)
        checked += 1
    return checked


def test_synthetic_positions_equal_an_independent_interpolation(synthetic: Path) -> None:
    _check_random_times(synthetic, sg.CELL, 0, 400, np.random.default_rng(3))


def test_synthetic_positions_at_event_times_equal_the_events_table(synthetic: Path) -> None:
    assert _check_event_times(synthetic, sg.CELL, 0) == len(load_paths(synthetic).events) - 1  # all but 'plan'


def test_synthetic_known_instants(synthetic: Path) -> None:
    p = analysis.positions(synthetic, None, None, 6.0)
    assert p.defenders == [(4.5, 1.0)]
    assert p.intruders[0] == (4.5, 0.0)
    assert set(p.intruders) == {0, 1, 2, 3}  # 4 and 5 have not arrived
    later = analysis.positions(synthetic, sg.CELL[:6], 0, 2.0 + 5.0 / 0.75 + 1e-9)
    assert 1 not in later.intruders  # breached an instant before
    end = analysis.positions(synthetic, None, 0, sg.HORIZON)
    assert set(end.intruders) == {4, 5}  # active at the horizon: still drawn there
    assert math.hypot(*end.intruders[4]) == pytest.approx(sg.RS - 0.75 * 4.0, abs=1e-12)
    assert end.state()["intruders"]["4"] == list(end.intruders[4])


def test_real_run_positions(real: Path) -> None:
    trials = analysis.load(real, "trials")
    rng = np.random.default_rng(11)
    checked = 0
    for r in trials.itertuples(index=False):
        _check_random_times(real, r.cell, r.trial, 60, rng)
        checked += _check_event_times(real, r.cell, r.trial)
    assert checked > 100


def test_missing_intruder_path_names_the_record_key(tmp_path: Path) -> None:
    out = sg.write(tmp_path / "no-ipath", skip=("intruder_path",))
    with pytest.raises(PathsError, match=r"no 'intruder_path' table.*`record:`.*intruder_path"):
        analysis.positions(out, None, None, 1.0)
    out = sg.write(tmp_path / "no-dpath", skip=("defender_path",))
    with pytest.raises(PathsError, match=r"no 'defender_path' table.*record"):
        load_paths(out)


def test_unknown_cell_or_trial_is_named(synthetic: Path) -> None:
    with pytest.raises(PathsError, match=r"cell='zz'.*matches no cell.*synthetic0cell \(weighted_distance"):
        load_paths(synthetic, "zz")
    with pytest.raises(PathsError, match=r"trial=3: cell synthetic0cell has paths for trials 0..0"):
        load_paths(synthetic, None, 3)
    with pytest.raises(PathsError, match=r"t=nan"):
        load_paths(synthetic).at(math.nan)


def test_older_defender_path_without_defender_column_means_defender_0(tmp_path: Path) -> None:
    tables = sg.game()
    del tables["defender_path"]["defender"]  # written as nulls, as by the one-defender engine
    out = sg.write(tmp_path / "old", tables)
    assert load_paths(out).at(6.0).defenders == [(4.5, 1.0)]
