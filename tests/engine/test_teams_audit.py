"""The physics audit over every table of multi-defender runs (teams of 2 to 4, both assignment
rules, defenders of different speeds, both contact rules): each defender's path is continuous and
never faster than its own speed; no target senses its defender before the planned engagement;
every capture has the capturing defender at the capture point at the recorded time; every
full-information run is what the Apollonius rule predicts from the recorded positions (the pair's
circle, or under ``contact: intersect`` the intersection of the discs of every defender inside the
intruder's sensing disc); no intruder has two engagers."""

from __future__ import annotations

import itertools
import math
from typing import Any

import numpy as np
import pandas as pd
import pytest

from tdsim.engine import LENGTH_TOL, EngineOptions, TeamSpec, TrialSpec, run_trial
from tdsim.engine.rules import contact_response, intersection_response, rational_breach_point
from tdsim.model import geometry as geo
from tdsim.model.arrivals import PeriodicArrivals, PoissonArrivals
from tdsim.model.defender_speed import pair_params
from tdsim.model.params import PAPER_PARAMS
from tdsim.strategies import make_strategy

ALL = EngineOptions(record_path=True, record_events=True, record_intruder_path=True)
BREACH_RUN = ALL.breach_run
"""Where a breaching intruder runs in these runs (the engine's default): the audit predicts the same point."""
RUNS = [
    (2, "independent", PeriodicArrivals(1.5), None, "pair"),
    (2, "optimal", PeriodicArrivals(2.0), None, "pair"),
    (3, "optimal", PoissonArrivals(1.0), (1.0, 1.2, 1.1), "pair"),
    (4, "independent", PeriodicArrivals(1.0), (1.0, 1.1, 1.0, 1.3), "pair"),
    (4, "optimal", PeriodicArrivals(0.5), None, "pair"),
    (4, "independent", PeriodicArrivals(1.0), (1.0, 1.1, 1.0, 1.3), "intersect"),
]
HORIZON = {"pair": 150.0, "intersect": 350.0}
"""Contacts with several sensed defenders are rare (about one per 100 time units here, since engagement
flights keep out of a teammate's reserved intruder): the intersect run is longer, so that the
intersection rule decides several of them."""


def _run(
    size: int, assignment: str, arrivals: Any, speeds: tuple[float, ...] | None, contact: Any
) -> dict[str, pd.DataFrame]:
    team = TeamSpec(size=size, assignment=assignment, speeds=speeds, contact=contact)
    spec = TrialSpec(PAPER_PARAMS, arrivals, make_strategy("weighted_distance", 0.5), HORIZON[contact], ALL, team=team)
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
    knots = knots[(knots > t0) & (knots < t1)]
    cuts = [t0, *sorted({float(x) for x in knots}), t1]
    best = math.inf
    for s0, s1 in itertools.pairwise(cuts):
        pa0, pa1, pb0, pb1 = a.at(s0), a.at(s1), b.at(s0), b.at(s1)
        rx, ry = pb0[0] - pa0[0], pb0[1] - pa0[1]
        vx, vy = (pb1[0] - pa1[0]) - rx, (pb1[1] - pa1[1]) - ry
        v2 = vx * vx + vy * vy
        u = 0.0 if v2 == 0 else min(1.0, max(0.0, -(rx * vx + ry * vy) / v2))
        best = min(best, math.hypot(rx + u * vx, ry + u * vy))
    return best


@pytest.fixture(scope="module", params=RUNS, ids=[f"{r[0]}-{r[1]}-{r[4]}-{k}" for k, r in enumerate(RUNS)])
def run(request: pytest.FixtureRequest) -> tuple[dict[str, pd.DataFrame], tuple[float, ...]]:
    size, assignment, arrivals, speeds, contact = request.param
    return _run(size, assignment, arrivals, speeds, contact), speeds or (1.0,) * size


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
    dpaths = {int(d): Path(g) for d, g in path.groupby("defender")}
    ipaths = {int(i): Path(g) for i, g in ipath.groupby("intruder")}
    by_defender = {int(d): g for d, g in ev.groupby("defender")}
    t_last = float(ev.t.max())
    for _, p in plans.iterrows():
        i, d = int(p.intruder), int(p.defender)
        mine = by_defender[d]
        mine = mine[mine.t >= p.t]
        # the plan holds until the target senses it, the defender's next epoch, or (intersect) the
        # defender taking another, trapped intruder
        ends = mine[
            ((mine.intruder == i) & (mine.kind == "sensed"))
            | ((mine.kind == "epoch") & (mine.t > p.t))
            | ((mine.kind == "engaged") & (mine.intruder != i))
        ]
        end = float(ends.t.iloc[0]) if len(ends) else t_last
        segs_i, segs_d = ipaths[i], dpaths[d]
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


def _chasing_another(chases: np.ndarray, intruder: int, t: float) -> bool | None:
    """Is the defender of ``chases`` (rows t_start, t_end, target of its chase segments) chasing
    another intruder at ``t``? None: a chase of another starts or ends at ``t`` itself (the order
    of same-instant events decides; the audit skips those)."""
    other = chases[chases[:, 2] != intruder]
    if (np.abs(other[:, :2] - t) < 1e-9).any():
        return None
    return bool(((other[:, 0] <= t) & (t < other[:, 1])).any())


def test_full_information_runs_are_what_the_apollonius_rule_predicts(run: Any) -> None:
    t, speeds = run
    ipath, path, intr = t["intruder_path"], t["defender_path"], t["intruders"].set_index("intruder")
    contact = t["trials"]["contact"].iloc[0]
    want = {"capture_run": "capture", "breach_run": "breach", "escape_run": "escape"}
    runs = ipath[ipath["mode"] != "radial"]
    paths = {int(d): Path(g) for d, g in path.groupby("defender")}
    chase = path[path["mode"] == "chase"]
    chases = {k: chase[chase.defender == k][["t_start", "t_end", "target"]].to_numpy(float) for k in paths}
    assert len(runs) > 0
    joint = skipped = 0
    for _, s in runs.iterrows():
        d, i, t0 = int(s.defender), int(s.intruder), float(s.t_start)
        xa = (s.x_start, s.y_start)
        xd = paths[d].at(t0)
        row = intr.loc[i]
        members = [d]
        if contact == "intersect":
            near = [k for k in paths if k != d and math.dist(paths[k].at(t0), xa) <= PAPER_PARAMS.sensing_radius + 1e-7]
            flags = {k: _chasing_another(chases[k], i, t0) for k in [d, *near]}
            if s["mode"] == "capture_run":
                flags[d] = False  # a capturer was not chasing another (it may have just ended a chase)
            if any(f is None for f in flags.values()):
                skipped += 1
                continue
            if not (flags[d] and s["mode"] != "capture_run"):
                members = sorted([d, *(k for k in near if not flags[k])])
        if len(members) == 1:
            pp = pair_params(PAPER_PARAMS, speeds[d])
            out = geo.classify_contact(pp, xa, xd)
            outcome, point, binding = out.outcome, out.point, [d]
            if outcome == "breach" and BREACH_RUN == "rational":  # the engine's default breach run
                point = rational_breach_point(pp, xa, xd)
        else:
            joint += 1
            res = intersection_response(
                [pair_params(PAPER_PARAMS, speeds[k]) for k in members],
                xa,
                [paths[k].at(t0) for k in members],
                True,
                "resume",
                BREACH_RUN,
            )
            outcome = res.response.action.removesuffix("_run")
            point, binding = res.response.point, [members[k] for k in res.binding]
        assert outcome == want[s["mode"]], (i, members)
        if row.outcome == "active":  # cut at the horizon: on its way to the point
            hx, hy = point[0] - s.x_start, point[1] - s.y_start
            assert abs(hx * s.vy - hy * s.vx) < 1e-7 and hx * s.vx + hy * s.vy > 0
        else:
            assert math.hypot(point[0] - s.x_end, point[1] - s.y_end) < 1e-7
        if s["mode"] == "capture_run":
            assert d in binding  # the capturer's circle is binding at the capture point
            assert (row.outcome, row.captured_by) in (("captured", d), ("active", -1))
    assert skipped <= max(1, len(runs) // 50)
    if contact == "intersect":
        assert joint >= 3  # the run exercises the intersection rule


def test_contacts_where_the_intruder_runs_on_are_what_the_rule_predicts(run: Any) -> None:
    """A sensed contact after which no full-information run starts: the rule says resume (the
    pair's circle for one sensed defender, not after the intruder; the intersection otherwise)."""
    t, speeds = run
    ev, ipath, path = t["events"], t["intruder_path"], t["defender_path"]
    contact = t["trials"]["contact"].iloc[0]
    paths = {int(d): Path(g) for d, g in path.groupby("defender")}
    chase = path[path["mode"] == "chase"]
    chases = {k: chase[chase.defender == k][["t_start", "t_end", "target"]].to_numpy(float) for k in paths}
    starts = ipath[ipath["mode"] != "radial"][["intruder", "t_start"]].to_numpy(float)
    checked = 0
    for _, e in ev[ev.kind == "sensed"].iterrows():
        i, d, t0 = int(e.intruder), int(e.defender), float(e.t)
        if ((starts[:, 0] == i) & (np.abs(starts[:, 1] - t0) < 1e-9)).any():
            continue  # a run started here: audited above
        xa = (float(e.x), float(e.y))
        members = [d]
        if contact == "intersect":
            near = [k for k in paths if k != d and math.dist(paths[k].at(t0), xa) <= PAPER_PARAMS.sensing_radius + 1e-7]
            flags = {k: _chasing_another(chases[k], i, t0) for k in [d, *near]}
            if any(f is None for f in flags.values()):
                continue
            if not flags[d]:
                members = sorted([d, *(k for k in near if not flags[k])])
        pairs = [pair_params(PAPER_PARAMS, speeds[k]) for k in members]
        xs = [paths[k].at(t0) for k in members]
        if len(members) == 1:
            action = contact_response(pairs[0], xa, xs[0], False, "resume").action
        else:
            action = intersection_response(pairs, xa, xs, False, "resume").response.action
        assert action == "resume", (i, members, action)
        checked += 1
    assert checked > 0


def test_no_intruder_is_engaged_by_two_defenders_at_once(run: Any) -> None:
    t, _ = run
    path = t["defender_path"]
    busy = path[path["mode"].isin(["engage", "chase"]) & (path.t_end > path.t_start)]
    for _, segs in busy.groupby("target"):
        if segs.defender.nunique() < 2:
            continue
        # segment by segment: a defender may drop a target and take it again later (intersect)
        rows = segs.sort_values("t_start")[["defender", "t_start", "t_end"]].to_numpy()
        for (d0, _, e0), (d1, s1, _) in itertools.pairwise(rows):
            if d0 != d1:
                assert s1 >= e0 - 1e-9
