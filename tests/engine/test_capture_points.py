"""Capture points (`intruders.capture_point`): farthest unchanged, lure by construction and on exact
cases, the plug-in contract and its errors, and the recorded column."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from tdsim.engine import EngineOptions, Game, TeamSpec, TrialSpec, run_trial
from tdsim.engine import capture_points as cp
from tdsim.engine.bodies import Intruder
from tdsim.engine.capture_points import CaptureContext
from tdsim.model import engagement as eng
from tdsim.model import geometry as geo
from tdsim.model.arrivals import AdversarialAngles, Arrival, PeriodicArrivals, SequentialArrivals
from tdsim.model.params import GameParams
from tdsim.strategies import make_strategy

P = GameParams(target_radius=4, sensing_radius=1, tsr_width=5, speed_ratio=0.75)
HERE = "tests.engine.test_capture_points"


class Farthest:
    """Today's point, through the plug-in path."""

    def choose(self, ctx: CaptureContext) -> tuple[float, float]:
        return ctx.farthest


class Centre:
    """The disc's centre: inside the reachable set, so the intruder slows to meet the defender there."""

    def choose(self, ctx: CaptureContext) -> tuple[float, float]:
        return ctx.centre


class Outside:
    def choose(self, ctx: CaptureContext) -> tuple[float, float]:
        return (ctx.centre[0] + 2.0 * ctx.radius, ctx.centre[1])


class NotAPoint:
    def choose(self, ctx: CaptureContext) -> Any:
        return "north"


class Fails:
    def choose(self, ctx: CaptureContext) -> tuple[float, float]:
        raise ZeroDivisionError("no idea")


class NeedsArgument:
    def __init__(self, x: float) -> None:
        self.x = x

    def choose(self, ctx: CaptureContext) -> tuple[float, float]:
        return ctx.farthest


class NoChoose:
    pass


SEEN: list[CaptureContext] = []


class Records:
    def choose(self, ctx: CaptureContext) -> tuple[float, float]:
        SEEN.append(ctx)
        return ctx.farthest


def _spec(capture_point: str = "farthest", period: float = 2.0, horizon: float = 60.0, **kw: Any) -> TrialSpec:
    options = EngineOptions(
        capture_point=capture_point, record_events=True, record_path=True, record_intruder_path=True, **kw
    )
    return TrialSpec(P, PeriodicArrivals(period), make_strategy("earliest_breach"), horizon, options)


def _tables(spec: TrialSpec, seed: int = 3) -> dict[str, dict[str, list[Any]]]:
    return run_trial(spec, np.random.default_rng(seed)).tables


def _same_except_column(a: dict[str, dict[str, list[Any]]], b: dict[str, dict[str, list[Any]]]) -> None:
    assert a.keys() == b.keys()
    for table in a:
        for col in a[table]:
            if (table, col) in (("trials", "capture_point"), ("trials", "wall_seconds")):
                continue
            assert a[table][col] == b[table][col], f"{table}.{col}"


def test_farthest_through_the_plugin_path_is_bit_identical() -> None:
    for seed in (3, 4):
        base = _tables(_spec(), seed)
        plug = _tables(_spec(f"{HERE}:Farthest"), seed)
        _same_except_column(base, plug)
        assert base["trials"]["capture_point"] == ["farthest"]
        assert plug["trials"]["capture_point"] == [f"{HERE}:Farthest"]
        assert base["trials"]["n_captured"][0] > 5


def test_lure_with_one_candidate_is_farthest() -> None:
    base = _tables(_spec(period=8.0, horizon=120.0))
    one = _tables(_spec("lure", period=8.0, horizon=120.0, capture_candidates=1))
    _same_except_column(base, one)


def _spy_lure(monkeypatch: pytest.MonkeyPatch) -> list[tuple[list[float], int]]:
    """Every lure decision of the trials played after it, as (each candidate's value, the chosen index)."""
    decisions: list[tuple[list[float], int]] = []
    real = cp.lure_index

    def spy(game: Game, it: Intruder, d: Any, now: float, xa: Any, xd: Any, points: Any) -> int:
        k = real(game, it, d, now, xa, xd, points)
        decisions.append((cp.lure_values(game, it, d, now, xa, xd, points), k))
        return k

    monkeypatch.setattr(cp, "lure_index", spy)
    return decisions


def test_lure_never_makes_the_next_capture_earlier(monkeypatch: pytest.MonkeyPatch) -> None:
    """Per decision: the chosen candidate's earliest next capture >= the farthest point's, and it is the
    first maximiser; on these games lure moves at least one capture point and changes the trial."""
    decisions = _spy_lure(monkeypatch)
    lure = _tables(_spec("lure", period=8.0, horizon=200.0))
    assert decisions
    moved = 0
    for values, k in decisions:
        assert values[k] >= values[0]
        assert values[k] == max(values) and values.index(max(values)) == k
        moved += k != 0
        if k != 0:
            assert values[k] > values[0]
    assert moved > 0
    base = _tables(_spec(period=8.0, horizon=200.0))
    assert lure["intruders"]["x_end"] != base["intruders"]["x_end"]


def test_lure_under_adversarial_arrivals_foresees_the_rule(monkeypatch: pytest.MonkeyPatch) -> None:
    """The next angle is the adversarial rule's: each candidate's value is the rule's value with the chaser
    ready at the candidate; the choice is the first maximiser, so never earlier than the farthest point's."""
    decisions = _spy_lure(monkeypatch)
    options = EngineOptions(capture_point="lure", capture_candidates=12)
    arrivals = PeriodicArrivals(15.0, AdversarialAngles(12))
    team = TeamSpec(size=2, start="ring")  # one defender: the farthest point already leaves the next uncapturable
    spec = TrialSpec(P, arrivals, make_strategy("earliest_breach"), 120.0, options, team=team)
    res = run_trial(spec, np.random.default_rng(2))
    assert decisions and res.tables["trials"]["angles"] == ["adversarial"]
    for values, k in decisions:
        assert values[k] >= values[0] and values.index(max(values)) == k
    assert any(k != 0 for _, k in decisions)


class NoAngle:
    def choose_angle(self, game: Any, arrival: Any, now: float) -> float:
        return 0.0


def test_lure_refuses_an_angle_rule_it_cannot_foresee() -> None:
    game = Game(_spec("lure", period=8.0, horizon=100.0), np.random.default_rng(3))
    game.angle_rule = NoAngle()
    with pytest.raises(ValueError, match=r"chosen at its spawn by NoAngle, which the intruders cannot foresee"):
        game.run()


def _sequential_game(theta_next: float) -> tuple[Game, Intruder]:
    options = EngineOptions(capture_point="lure", capture_candidates=16, idle_stop="center")
    spec = TrialSpec(P, SequentialArrivals(3), make_strategy("earliest_breach"), 500.0, options)
    game = Game(spec, np.random.default_rng(0))
    game.schedule = [Arrival(0.0, 0.0), Arrival(math.nan, theta_next)]
    it = Intruder(0, game.schedule[0], P)
    it.pair_p = [P]
    game.intruders = [it]
    return game, it


def test_next_capture_is_the_planners_from_the_capture_point() -> None:
    """Sequential arrivals: the next intruder spawns at the capture instant, the defender plans from the point."""
    game, it = _sequential_game(0.4)
    d = game.defenders[0]
    xa, xd = (5.5, 0.0), (5.5 + math.cos(2.5), math.sin(2.5))
    assert geo.classify_contact(P, xa, xd).outcome == "capture"
    points = game.capture_points.circle(it, d, xa, xd)  # type: ignore[union-attr]
    values = cp.lure_values(game, it, d, 10.0, xa, xd, points)
    for point, value in zip(points, values, strict=True):
        t_c = 10.0 + math.hypot(point[0] - xa[0], point[1] - xa[1]) / P.speed_ratio
        spawn = (P.spawn_radius * math.cos(0.4), P.spawn_radius * math.sin(0.4))
        plan = eng.earliest_engagement(P, point, spawn)
        assert value == (math.inf if plan is None else t_c + plan.tau + plan.capture_duration)
    assert any(math.isfinite(v) for v in values)
    assert len(set(values)) > 1


def test_lure_is_mirror_symmetric() -> None:
    """Mirror the contact and the next spawn across the x axis: the chosen point mirrors (k -> K - k)."""
    xa = (5.5, 0.0)
    xd = (5.5 + math.cos(2.5), math.sin(2.5))
    xd_mirror = (xd[0], -xd[1])
    chosen = []
    for theta, defender in ((0.4, xd), (-0.4, xd_mirror)):
        game, it = _sequential_game(theta)
        d = game.defenders[0]
        points = game.capture_points.circle(it, d, xa, defender)  # type: ignore[union-attr]
        k = cp.lure_index(game, it, d, 10.0, xa, defender, points)
        chosen.append((k, points[k]))
    (k1, p1), (k2, p2) = chosen
    assert k1 != 0
    assert (k1 + k2) % 16 == 0
    assert p2[0] == pytest.approx(p1[0], abs=1e-12) and p2[1] == pytest.approx(-p1[1], abs=1e-12)


def test_no_next_arrival_keeps_the_farthest_point() -> None:
    game, it = _sequential_game(1.3)
    game.schedule = game.schedule[:1]
    d = game.defenders[0]
    xa, xd = (5.5, 0.0), (5.5 + math.cos(2.5), math.sin(2.5))
    points = game.capture_points.circle(it, d, xa, xd)  # type: ignore[union-attr]
    assert cp.lure_index(game, it, d, 10.0, xa, xd, points) == 0


def test_interior_point_capture_is_closed_form() -> None:
    res = _tables(_spec(f"{HERE}:Centre"))
    ev = res["events"]
    intr = res["intruders"]
    checked = 0
    for i, outcome in enumerate(intr["outcome"]):
        if outcome != "captured":
            continue
        k = next(
            j
            for j, (kind, who) in enumerate(zip(ev["kind"], ev["intruder"], strict=True))
            if kind == "engaged" and who == i
        )
        t0, xd = ev["t"][k], (ev["x"][k], ev["y"][k])
        s = next(
            j
            for j, (kind, who) in enumerate(zip(ev["kind"], ev["intruder"], strict=True))
            if kind == "sensed" and who == i and ev["t"][j] == t0
        )
        xa = (ev["x"][s], ev["y"][s])
        cx, cy, _ = geo.apollonius_circle(P, xa, xd)
        assert (intr["x_end"][i], intr["y_end"][i]) == pytest.approx((cx, cy), abs=1e-12)
        assert intr["t_end"][i] == pytest.approx(t0 + math.hypot(cx - xd[0], cy - xd[1]), abs=1e-12)
        checked += 1
    assert checked > 5


def test_plugin_sees_what_an_intruder_knows() -> None:
    SEEN.clear()
    run_trial(_spec(f"{HERE}:Records", horizon=20.0), np.random.default_rng(3))
    assert SEEN
    ctx = SEEN[0]
    assert ctx.contains(ctx.farthest) and ctx.contains(ctx.centre)
    assert ctx.circle_points(4)[0] == ctx.farthest
    assert ctx.intruder_speed == P.speed_ratio and ctx.defender_speed == 1.0
    assert all(a.t > ctx.time for a in ctx.schedule) and not ctx.sequential
    assert math.hypot(ctx.intruder_xy[0] - ctx.defender_xy[0], ctx.intruder_xy[1] - ctx.defender_xy[1]) == (
        pytest.approx(P.sensing_radius, abs=1e-7)
    )


@pytest.mark.parametrize(
    ("name", "message"),
    [
        ("Outside", r"capture_point='tests\.engine\.test_capture_points:Outside': the point \(.+\) chosen at t=.+ "
         r"for intruder \d+ is outside its reachable capture set, the Apollonius disc of centre"),
        ("NotAPoint", r"choose\(\) returned 'north' .*a point is a pair \(x, y\) of numbers"),
        ("Fails", r"choose\(\) failed at t=.+ for intruder \d+ \(ZeroDivisionError: no idea\)"),
    ],
)  # fmt: skip
def test_plugin_errors_name_the_plugin_and_the_point(name: str, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        run_trial(_spec(f"{HERE}:{name}"), np.random.default_rng(3))


@pytest.mark.parametrize(
    ("name", "message"),
    [
        (f"{HERE}:NoChoose", r"not a class with a choose\(ctx\) method \(nothing was called\)"),
        (f"{HERE}:SEEN", r"names list 'SEEN', not a class"),
        (f"{HERE}:NeedsArgument", r"cannot be constructed without arguments"),
        (f"{HERE}:Missing", r"cannot import 'Missing' from 'tests\.engine\.test_capture_points'"),
        ("no_such_module_xyz:Rule", r"cannot import 'Rule' from 'no_such_module_xyz'"),
    ],
)
def test_plugin_loading_errors(name: str, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        Game(_spec(name), np.random.default_rng(0))


def test_options_refuse_bad_values() -> None:
    with pytest.raises(ValueError, match=r"capture_point='nearest': must be one of farthest, lure or a dotted path"):
        EngineOptions(capture_point="nearest")
    with pytest.raises(ValueError, match=r"capture_candidates=0: must be an integer >= 1"):
        EngineOptions(capture_point="lure", capture_candidates=0)
    with pytest.raises(ValueError, match=r"capture_time='printed' .* needs capture_point='farthest'"):
        EngineOptions(capture_point="lure", capture_time="printed")


def test_lure_with_a_team_and_the_recorded_column() -> None:
    team = TeamSpec(size=2, start="ring")
    spec = TrialSpec(
        P, PeriodicArrivals(3.0), make_strategy("earliest_breach"), 80.0, EngineOptions(capture_point="lure"), team=team
    )
    res = run_trial(spec, np.random.default_rng(5)).tables
    assert res["trials"]["capture_point"] == ["lure"]
    assert res["trials"]["n_captured"][0] > 0


def test_lure_in_lockstep_equals_alone() -> None:
    from tdsim.engine import run_lockstep

    options = EngineOptions(capture_point="lure", capture_candidates=16, record_events=True)
    specs = [
        TrialSpec(P, PeriodicArrivals(3.0), make_strategy(name, *w), 90.0, options)
        for name, w in (("weighted_distance", (0.25,)), ("weighted_distance", (0.5,)), ("earliest_breach", ()))
    ]
    together = run_lockstep(specs, lambda: np.random.default_rng(8))
    for spec, res in zip(specs, together, strict=True):
        alone = run_trial(spec, np.random.default_rng(8))
        for table in ("intruders", "events"):
            assert repr(res.tables[table]) == repr(alone.tables[table])
