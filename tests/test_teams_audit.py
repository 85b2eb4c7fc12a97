"""The physics audit over every table of multi-defender runs (teams of 2 to 4, both assignment
rules, defenders of different speeds): each defender's path is continuous and never faster than
its own speed; no target senses its defender before the planned engagement; every capture has the
capturing defender at the capture point at the recorded time; every full-information run is what
the pair's Apollonius rule predicts from the recorded positions; no intruder has two engagers."""

from __future__ import annotations

import itertools
import math
from typing import Any

import numpy as np
import pandas as pd
import pytest

from tdsim.engine import LENGTH_TOL, EngineOptions, TeamSpec, TrialSpec, run_trial
from tdsim.model import geometry as geo
from tdsim.model.arrivals import PeriodicArrivals, PoissonArrivals
from tdsim.model.defender_speed import pair_params
from tdsim.model.params import PAPER_PARAMS
from tdsim.strategies import make_strategy

ALL = EngineOptions(record_path=True, record_events=True, record_intruder_path=True)
RUNS = [
    (2, "independent", PeriodicArrivals(1.5), None),
    (2, "optimal", PeriodicArrivals(2.0), None),
    (3, "optimal", PoissonArrivals(1.0), (1.0, 1.2, 1.1)),
    (4, "independent", PeriodicArrivals(1.0), (1.0, 1.1, 1.0, 1.3)),
    (4, "optimal", PeriodicArrivals(0.5), None),
]


def _run(size: int, assignment: str, arrivals: Any, speeds: tuple[float, ...] | None) -> dict[str, pd.DataFrame]:
    team = TeamSpec(size=size, assignment=assignment, speeds=speeds)
    spec = TrialSpec(PAPER_PARAMS, arrivals, make_strategy("weighted_distance", 0.5), 150.0, ALL, team=team)
    res = run_trial(spec, np.random.default_rng(size * 7 + len(assignment)))
    assert res.summary["plan_deviations"] == 0
    return {k: pd.DataFrame(v) for k, v in res.tables.items()}


class Path:
    """A recorded piecewise-linear path (rows of defender_path or intruder_path), as arrays."""

    def __init__(self, segs: pd.DataFrame) -> None:
        segs = segs.sort_values("seg")
        self.t0, self.t1 = segs.t_start.to_numpy(), segs.t_end.to_numpy()
        self.x0, self.y0 = segs.x_start.to_numpy(), segs.y_start.to_numpy()
        self.x1, self.y1 = segs.x_end.to_numpy(), segs.y_end.to_numpy()

    def at(self, t: float) -> tuple[float, float]:
        """Position at ``t`` (the last segment that holds t; the path's end past it)."""
        k = int(np.searchsorted(self.t0, t, side="right")) - 1
        if k < 0 or t > self.t1[k]:
            k = len(self.t0) - 1 if k >= 0 else 0
        t0, t1 = self.t0[k], self.t1[k]
        if t1 <= t0:
            return (float(self.x1[k]), float(self.y1[k]))
        s = min(1.0, max(0.0, (t - t0) / (t1 - t0)))
        return (self.x0[k] + s * (self.x1[k] - self.x0[k]), self.y0[k] + s * (self.y1[k] - self.y0[k]))


def _min_distance(a: Path, b: Path, t0: float, t1: float) -> float:
    """The closest approach of two recorded paths over [t0, t1] (closed form on each common piece)."""
    knots = np.concatenate([a.t0, a.t1, b.t0, b.t1])
    cuts = [t0, *sorted({float(x) for x in knots if t0 < x < t1}), t1]
    best = math.inf
    for s0, s1 in itertools.pairwise(cuts):
        pa0, pa1, pb0, pb1 = a.at(s0), a.at(s1), b.at(s0), b.at(s1)
        rx, ry = pb0[0] - pa0[0], pb0[1] - pa0[1]
        vx, vy = (pb1[0] - pa1[0]) - rx, (pb1[1] - pa1[1]) - ry
        v2 = vx * vx + vy * vy
        u = 0.0 if v2 == 0 else min(1.0, max(0.0, -(rx * vx + ry * vy) / v2))
        best = min(best, math.hypot(rx + u * vx, ry + u * vy))
    return best


@pytest.fixture(scope="module", params=RUNS, ids=[f"{r[0]}-{r[1]}-{k}" for k, r in enumerate(RUNS)])
def run(request: pytest.FixtureRequest) -> tuple[dict[str, pd.DataFrame], tuple[float, ...]]:
    size, assignment, arrivals, speeds = request.param
    return _run(size, assignment, arrivals, speeds), speeds or (1.0,) * size


def test_each_defender_path_is_continuous_and_never_faster_than_its_speed(run: Any) -> None:
    t, speeds = run
    path = t["defender_path"]
    assert set(path.defender) == set(range(len(speeds)))
    for d, segs in path.groupby("defender"):
        segs = segs.sort_values("seg")
        assert segs.t_start.iloc[0] == 0.0
        assert (segs.t_start.to_numpy()[1:] == segs.t_end.to_numpy()[:-1]).all()
        assert np.allclose(segs.x_start.to_numpy()[1:], segs.x_end.to_numpy()[:-1], atol=1e-9)
        assert np.allclose(segs.y_start.to_numpy()[1:], segs.y_end.to_numpy()[:-1], atol=1e-9)
        dur = (segs.t_end - segs.t_start).to_numpy()
        dist = np.hypot(segs.x_end - segs.x_start, segs.y_end - segs.y_start).to_numpy()
        moving = dur > 1e-9
        assert (dist[moving] <= speeds[int(d)] * dur[moving] * (1 + 1e-9) + 1e-9).all()
        assert (dist[~moving] <= 1e-9).all()


def test_no_target_senses_its_defender_before_the_planned_engagement(run: Any) -> None:
    t, _ = run
    ev, path, ipath = t["events"], t["defender_path"], t["intruder_path"]
    plans = ev[ev.kind == "plan"]
    assert len(plans) > 0
    for _, p in plans.iterrows():
        i, d = int(p.intruder), int(p.defender)
        later = ev[(ev.intruder == i) & (ev.defender == d) & (ev.t >= p.t) & ev.kind.isin(["sensed", "epoch"])]
        sensed = later[later.kind == "sensed"]
        end = float(sensed.t.iloc[0]) if len(sensed) else float(ev.t.max())
        segs_i, segs_d = Path(ipath[ipath.intruder == i]), Path(path[path.defender == d])
        end = min(end, float(segs_i.t1.max()))
        if end - p.t > 1e-7:
            gap = _min_distance(segs_i, segs_d, float(p.t), end - 1e-7)
            assert gap >= PAPER_PARAMS.sensing_radius - LENGTH_TOL - 1e-7, (i, d, gap)


def test_captures_happen_at_the_capturing_defender_at_the_recorded_time(run: Any) -> None:
    t, _ = run
    intr, path = t["intruders"], t["defender_path"]
    caps = intr[intr.outcome == "captured"]
    assert len(caps) > 0
    for _, r in caps.iterrows():
        d = int(r.captured_by)
        assert d >= 0
        xd = Path(path[path.defender == d]).at(float(r.t_end))
        assert math.hypot(xd[0] - r.x_end, xd[1] - r.y_end) < 1e-7


def test_full_information_runs_are_what_the_pairs_apollonius_rule_predicts(run: Any) -> None:
    t, speeds = run
    ipath, path, intr = t["intruder_path"], t["defender_path"], t["intruders"].set_index("intruder")
    want = {"capture_run": "capture", "breach_run": "breach", "escape_run": "escape"}
    runs = ipath[ipath["mode"] != "radial"]
    paths = {int(d): Path(g) for d, g in path.groupby("defender")}
    assert len(runs) > 0
    for _, s in runs.iterrows():
        d = int(s.defender)
        xd = paths[d].at(float(s.t_start))
        pp = pair_params(PAPER_PARAMS, speeds[d])
        out = geo.classify_contact(pp, (s.x_start, s.y_start), xd)
        assert out.outcome == want[s["mode"]]
        row = intr.loc[int(s.intruder)]
        if row.outcome == "active":  # cut at the horizon: on its way to the point
            hx, hy = out.point[0] - s.x_start, out.point[1] - s.y_start
            assert abs(hx * s.vy - hy * s.vx) < 1e-7 and hx * s.vx + hy * s.vy > 0
        else:
            assert math.hypot(out.point[0] - s.x_end, out.point[1] - s.y_end) < 1e-7
        if s["mode"] == "capture_run":
            assert (row.outcome, row.captured_by) in (("captured", d), ("active", -1))


def test_no_intruder_is_engaged_by_two_defenders_at_once(run: Any) -> None:
    t, _ = run
    path = t["defender_path"]
    busy = path[path["mode"].isin(["engage", "chase"]) & (path.t_end > path.t_start)]
    for _, segs in busy.groupby("target"):
        if segs.defender.nunique() < 2:
            continue
        spans = {d: (g.t_start.min(), g.t_end.max()) for d, g in segs.groupby("defender")}
        ordered = sorted(spans.values())
        for (_, e0), (s1, _) in itertools.pairwise(ordered):
            assert s1 >= e0 - 1e-9
