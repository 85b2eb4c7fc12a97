"""Teams of defenders: a team of one is today's game; per-pair games scale with the defender's
speed; hand-built two-defender cases with known outcomes; bad team input is refused."""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import numpy as np
import pytest

from tdsim.engine import EngineOptions, TeamContext, TeamSpec, TrialResult, TrialSpec, run_trial
from tdsim.model import engagement as eng
from tdsim.model.arrivals import Arrival, PeriodicArrivals
from tdsim.model.defender_speed import at_defender_speed, check_pairs, pair_params
from tdsim.model.params import PAPER_PARAMS, GameParams
from tdsim.strategies import make_strategy
from tests.golden.cases import CASES, Case, fingerprint, load

ALL = EngineOptions(record_path=True, record_events=True, record_intruder_path=True)


class FixedArrivals:
    """Hand-chosen arrivals (an ArrivalProcess)."""

    def __init__(self, *arrivals: Arrival) -> None:
        self.arrivals = sorted(arrivals, key=lambda a: a.t)

    def schedule(self, horizon: float, rng: np.random.Generator) -> list[Arrival]:
        return [a for a in self.arrivals if a.t < horizon]


def play(
    arrivals: Any,
    team: TeamSpec,
    horizon: float = 60.0,
    p: GameParams = PAPER_PARAMS,
    opts: EngineOptions = ALL,
) -> TrialResult:
    spec = TrialSpec(p, arrivals, make_strategy("weighted_distance", 0.25), horizon, opts, team=team)
    return run_trial(spec, np.random.default_rng(0))


# -- a team of one is today's game -------------------------------------------------------------


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_team_of_one_reproduces_the_golden_set(case: Case) -> None:
    stored = load()[case.name]
    specs = case.specs()
    for k in (0, len(specs) - 1):
        spec = replace(specs[k], team=TeamSpec(size=1))
        got = fingerprint(run_trial(spec, case.rng()()))
        for table, cols in stored[k]["tables"].items():
            for col, digest in cols.items():
                assert got[table][col] == digest, f"{case.name} member {k}: {table}.{col} changed"


# -- the pair's game at another defender speed ---------------------------------------------------


def test_a_plan_at_defender_speed_2_is_the_speed_1_plan_of_nu_over_2_with_times_halved() -> None:
    fast = GameParams(4.0, 1.0, 5.0, 0.8, check_assumption=False)  # intruder speed 0.8
    pp = pair_params(fast, 2.0)
    assert pp.speed_ratio == 0.4
    slow = GameParams(4.0, 1.0, 5.0, 0.4)
    xd, xa = (1.0, -2.0), (7.5, 3.0)
    ref = eng.earliest_engagement(slow, xd, xa)
    got = eng.earliest_engagement(pp, xd, xa)
    assert ref is not None and got is not None
    plan = at_defender_speed(got, 2.0)
    assert plan.point == ref.point and plan.capture_point == ref.capture_point
    assert plan.tau == ref.tau / 2 and plan.capture_duration == ref.capture_duration / 2
    for a, b in zip(plan.legs, ref.legs, strict=True):
        assert (a.t0, a.t1) == (b.t0 / 2, b.t1 / 2)
        assert math.hypot(*a.velocity) == pytest.approx(2 * math.hypot(*b.velocity), rel=1e-12)


def test_a_whole_game_at_defender_speed_2_is_the_speed_1_game_of_nu_over_2_on_a_doubled_clock() -> None:
    """Independent construction: speed 2 against intruders of speed 0.8 arriving every 2, versus
    speed 1 against speed 0.4 arriving every 4 (same angles): the same plane, every time doubled."""
    fast = GameParams(4.0, 1.0, 5.0, 0.8, check_assumption=False)
    slow = GameParams(4.0, 1.0, 5.0, 0.4)
    a = play(PeriodicArrivals(2.0), TeamSpec(size=1, speeds=(2.0,)), 200.0, fast).tables
    b = play(PeriodicArrivals(4.0), TeamSpec(), 400.0, slow).tables
    ia, ib = a["intruders"], b["intruders"]
    assert ia["outcome"] == ib["outcome"]
    assert ia["captured_by"] == ib["captured_by"]
    for key in ("x_end", "y_end"):
        assert np.allclose(ia[key], ib[key], rtol=0, atol=1e-9)
    assert np.allclose(2 * np.asarray(ia["t_end"]), ib["t_end"], rtol=1e-12, atol=1e-9)
    assert np.allclose(2 * np.asarray(ia["t_engaged"]), ib["t_engaged"], rtol=1e-12, atol=1e-9, equal_nan=True)
    assert a["events"]["kind"] == b["events"]["kind"]


# -- hand-built two-defender cases ---------------------------------------------------------------


def _alone(start: tuple[float, float], arr: Arrival, speed: float = 1.0) -> dict[str, list[Any]]:
    """The one-defender game from ``start`` (without the paper's first-intruder rule, which only a
    team of one plays)."""
    team = TeamSpec(size=1, start=(start,), speeds=(speed,), idle="station")
    return play(FixedArrivals(arr), team, opts=replace(ALL, first_intruder="strategy")).tables["intruders"]


@pytest.mark.parametrize("assignment", ["independent", "optimal"])
def test_two_defenders_on_opposite_sides_each_capture_the_intruder_on_their_side(assignment: str) -> None:
    starts = ((6.0, 0.0), (-6.0, 0.0))
    arrs = (Arrival(0.0, 0.0), Arrival(0.0, math.pi))
    res = play(FixedArrivals(*arrs), TeamSpec(size=2, start=starts, assignment=assignment)).tables["intruders"]
    assert res["outcome"] == ["captured", "captured"]
    assert res["captured_by"] == [0, 1]
    for k in (0, 1):  # each capture is the one-defender game's from that start, to the last bit
        alone = _alone(starts[k], arrs[k])
        assert alone["outcome"] == ["captured"]
        assert res["t_end"][k] == alone["t_end"][0] and res["x_end"][k] == alone["x_end"][0]


def test_optimal_gives_the_intruder_to_the_faster_capture_and_independent_to_the_lowest_id() -> None:
    starts = ((3.0, 0.0), (6.0, 0.0))  # defender 1 is nearer the spawn point at angle 0
    arr = Arrival(0.0, 0.0)
    t = [_alone(s, arr)["t_end"][0] for s in starts]
    assert t[1] < t[0]
    opt = play(FixedArrivals(arr), TeamSpec(size=2, start=starts, assignment="optimal")).tables["intruders"]
    ind = play(FixedArrivals(arr), TeamSpec(size=2, start=starts, assignment="independent")).tables["intruders"]
    assert opt["captured_by"] == [1] and opt["t_end"] == [t[1]]
    assert ind["captured_by"] == [0] and ind["t_end"] == [t[0]]


def test_a_faster_defender_captures_sooner_and_a_defender_never_takes_anothers_target() -> None:
    arr = Arrival(0.0, 0.0)
    slow, quick = _alone((0.0, 0.0), arr, 1.0), _alone((0.0, 0.0), arr, 1.5)
    assert quick["t_end"][0] < slow["t_end"][0]
    team = TeamSpec(size=2, start="center", speeds=(1.0, 1.5), assignment="optimal")
    res = play(FixedArrivals(arr), team).tables
    assert res["intruders"]["captured_by"] == [1] and res["intruders"]["t_end"] == quick["t_end"]
    path = res["defender_path"]
    zero = {m for d, m in zip(path["defender"], path["mode"], strict=True) if d == 0}
    assert zero <= {"idle", "hold"}  # defender 0 never engaged the intruder defender 1 took


class FirstFree:
    """A plug-in team strategy: every free defender takes its first capturable candidate."""

    name = "first_free"

    def assign(self, ctx: TeamContext) -> dict[int, int | None]:
        out: dict[int, int | None] = {}
        taken: set[int] = set()
        for d in ctx.free:
            for c in ctx.candidates[d]:
                if c.id not in taken and ctx.engagement(d, c.id) is not None:
                    out[d] = c.id
                    taken.add(c.id)
                    break
        return out


class Greedy:
    name = "greedy_twice"

    def assign(self, ctx: TeamContext) -> dict[int, int | None]:
        first = min(c.id for c in ctx.candidates[ctx.free[0]])
        return dict.fromkeys(ctx.free, first)


def test_a_plug_in_team_strategy_plays_and_a_double_assignment_is_refused() -> None:
    arrs = FixedArrivals(Arrival(0.0, 0.0), Arrival(0.0, math.pi))
    res = play(arrs, TeamSpec(size=2, start=((6.0, 0.0), (-6.0, 0.0)), assignment=FirstFree())).tables
    assert res["trials"]["assignment"] == ["first_free"]
    assert sorted(res["intruders"]["captured_by"]) == [0, 1]
    with pytest.raises(ValueError, match=r"given to defenders 0 and 1"):
        play(arrs, TeamSpec(size=2, assignment=Greedy()))


def test_trials_record_the_team() -> None:
    res = play(PeriodicArrivals(3.0), TeamSpec(size=3, assignment="optimal"), 30.0).tables
    assert res["trials"]["team_size"] == [3]
    assert res["trials"]["assignment"] == ["optimal"] and res["trials"]["contact"] == ["pair"]
    assert set(res["intruders"]["speed_ratio"]) == {0.75} and set(res["intruders"]["sensing_radius"]) == {1.0}


# -- bad input -------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"size": 0}, r"team.size=0: must be an integer >= 1"),
        ({"size": 2, "speeds": (1.0, 0.0)}, r"team.speeds\[1\]=0.0: must be a finite number > 0"),
        ({"size": 2, "speeds": (-1.0, 1.0)}, r"team.speeds\[0\]=-1.0: must be a finite number > 0"),
        ({"size": 2, "speeds": (1.0,)}, r"team.speeds: 1 speeds for team.size=2"),
        ({"size": 3, "start": ((0.0, 0.0), (1.0, 0.0))}, r"team.start: 2 points for team.size=3"),
        ({"size": 2, "start": "square"}, r"team.start='square'"),
        ({"size": 2, "assignment": "best"}, r"team.assignment='best': must be one of independent, optimal"),
        ({"size": 2, "contact": "union"}, r"team.contact='union'"),
        ({"size": 2, "idle": "home"}, r"team.idle='home'"),
    ],
)
def test_bad_team_input_is_refused_naming_the_field(kwargs: dict[str, Any], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        TeamSpec(**kwargs)


def test_a_pair_violating_assumption_2_is_refused_naming_the_defender_and_the_inequality() -> None:
    problems = check_pairs(PAPER_PARAMS, (1.0, 0.8))
    assert len(problems) == 1
    assert "defender 1 (speed 0.8)" in problems[0] and "speed_ratio=0.75" in problems[0]
    assert "Assumption (2a)" in problems[0] and "<= tsr_width" in problems[0]
    assert "0 < nu < 1" in check_pairs(PAPER_PARAMS, (0.7,))[0]
    with pytest.raises(ValueError, match=r"defender 1 \(speed 0.8\).*Assumption \(2a\)"):
        play(PeriodicArrivals(2.0), TeamSpec(size=2, speeds=(1.0, 0.8)))
