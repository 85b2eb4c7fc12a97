"""``team: {contact: intersect}`` in the engine: a hand-built two-defender case whose outcome is
known in closed form (an intruder that neither pair can capture, trapped by the intersection),
the pair rule unchanged, and the scenario key accepted."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest

from tdsim.engine import TeamContext, TeamSpec
from tdsim.io.scenario import parse_scenario
from tdsim.model.arrivals import Arrival
from tests.engine.test_teams import ALL, FixedArrivals, play

NU = 0.75
STATIONS = ((6.0, 0.8), (6.0, -0.8))
"""Two defenders holding on either side of the ray at angle 0; the intruder (spawned at (9, 0))
first senses both at (6.6, 0), distance 1, at t = 2.4 / nu = 3.2."""


class Hold:
    """A team strategy that never engages: the defenders hold at their stations."""

    name = "hold"

    def assign(self, ctx: TeamContext) -> dict[int, int | None]:
        return dict.fromkeys(ctx.free)


def _play(contact: str, non_target_escape: str = "resume") -> dict[str, list[object]]:
    team = TeamSpec(size=2, start=STATIONS, assignment=Hold(), contact=contact)  # type: ignore[arg-type]
    opts = replace(ALL, non_target_escape=non_target_escape)
    return play(FixedArrivals(Arrival(0.0, 0.0)), team, horizon=20.0, opts=opts).tables["intruders"]


def test_two_defenders_trap_an_intruder_neither_pair_can_capture() -> None:
    """Each pair's disc at the contact has |c| + r > r_T + rho_T (escape); the lens they bound spans
    x in [6, 6 + 19.2/7] on the axis, inside the TSR and off the target, so the intruder runs out to
    its vertex (6 + 19.2/7, 0) and is caught there by defender 0 (both circles bind; the lower id),
    at t = 3.2 + (19.2/7 - 0.6)/nu = 3.2 + 20/7. Defender 0 flies 20/7 at speed 1 to get there."""
    got = _play("intersect")
    assert got["outcome"] == ["captured"] and got["captured_by"] == [0]
    assert got["x_end"][0] == pytest.approx(6.0 + 19.2 / 7.0, abs=1e-9)
    assert got["y_end"][0] == pytest.approx(0.0, abs=1e-9)
    assert got["t_end"][0] == pytest.approx(3.2 + 20.0 / 7.0, abs=1e-9)
    assert got["t_sensed"][0] == pytest.approx(3.2, abs=1e-9)
    assert got["t_engaged"][0] == pytest.approx(3.2, abs=1e-9)
    assert math.hypot(6.0 + 19.2 / 7.0 - STATIONS[0][0], STATIONS[0][1]) == pytest.approx(20.0 / 7.0, abs=1e-12)


def test_under_the_pair_rule_the_same_intruder_breaches_or_escapes() -> None:
    """Nobody engages it, so by the pair rule it resumes past both and breaches at rho_T / nu; with
    non_target_escape='escape' it escapes (each pair's disc leaves the TSR). Intersect still traps it."""
    resumed = _play("pair")
    assert resumed["outcome"] == ["breached"] and resumed["t_end"][0] == pytest.approx(5.0 / NU, abs=1e-12)
    escaped = _play("pair", "escape")
    assert escaped["outcome"] == ["escaped"] and escaped["t_sensed"][0] == pytest.approx(3.2, abs=1e-9)
    assert _play("intersect", "escape")["outcome"] == ["captured"]


def test_the_scenario_key_is_accepted_and_recorded() -> None:
    text = """
name: intersect
game: {target_radius: 4, sensing_radius: 1, tsr_width: 5, speed_ratio: 0.75}
arrivals: {process: periodic, period: 2}
team: {size: 2, contact: intersect}
run: {horizon: 20, trials: 1}
"""
    plan = parse_scenario(text)
    assert plan.scenario.team is not None and plan.scenario.team.contact == "intersect"
    team = TeamSpec(size=2, contact="intersect")
    res = play(FixedArrivals(Arrival(0.0, 0.0)), team, horizon=20.0).tables
    assert res["trials"]["contact"] == ["intersect"]


@pytest.mark.parametrize("contact", ["union", "", "Intersect"])
def test_an_unknown_contact_rule_is_refused_naming_the_field(contact: str) -> None:
    with pytest.raises(ValueError, match=rf"team.contact={contact!r}: must be one of pair, intersect"):
        TeamSpec(size=2, contact=contact)  # type: ignore[arg-type]


def test_a_scenario_with_an_unknown_contact_rule_is_refused_naming_the_key() -> None:
    text = """
name: bad
game: {target_radius: 4, sensing_radius: 1, tsr_width: 5, speed_ratio: 0.75}
arrivals: {process: periodic, period: 2}
team: {size: 2, contact: union}
"""
    with pytest.raises(ValueError, match=r"team.contact: Input should be 'pair' or 'intersect' \(got 'union'\)"):
        parse_scenario(text)
