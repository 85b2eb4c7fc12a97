"""The defender's legs as the contact kernels read them: segments, box and positions in one pass,
checked against `Leg`'s own methods."""

from __future__ import annotations

import math

from hypothesis import given, settings
from hypothesis import strategies as st

from tdsim.engine.bodies import Defender, leg_geometry, shifted_geometry
from tdsim.model.engagement import Leg

coord = st.floats(-50.0, 50.0)


@st.composite
def leg_lists(draw: st.DrawFn) -> list[Leg]:
    t = draw(st.floats(0.0, 100.0))
    x, y = draw(coord), draw(coord)
    legs = []
    for _ in range(draw(st.integers(1, 5))):
        dt = draw(st.sampled_from([0.0, 0.5, 1.0, 3.25]))
        x1, y1 = draw(coord), draw(coord)
        stored = draw(st.booleans()) and dt > 0
        v = ((x1 - x) / dt, (y1 - y) / dt) if stored else (math.nan, math.nan)
        legs.append(Leg(t, t + dt, x, y, x1, y1, *v))
        t, x, y = t + dt, x1, y1
    return legs


@settings(max_examples=300, deadline=None)
@given(leg_lists(), st.floats(-10.0, 130.0))
def test_leg_geometry_and_positions_match_the_legs_own_methods(legs: list[Leg], t: float) -> None:
    segs, box = leg_geometry(legs)
    want = [(g.t0, g.t1, g.x0, g.y0, *g.velocity) for g in legs if g.t1 > g.t0]
    last = legs[-1]
    assert segs == [*want, (last.t1, math.inf, last.x1, last.y1, 0.0, 0.0)]
    xs = [v for g in legs for v in (g.x0, g.x1)]
    ys = [v for g in legs for v in (g.y0, g.y1)]
    assert box == (min(xs), max(xs), min(ys), max(ys))
    d = Defender(0)
    d.legs = legs
    at = next((g.position(t) for g in legs if t <= g.t1), (last.x1, last.y1))
    assert d.pos(t) == at


@st.composite
def plans(draw: st.DrawFn) -> tuple[list[Leg], float, Leg]:
    """A plan's legs timed from 0 (some starting away from where the one before ended), a clock, a last leg."""
    t, x, y = 0.0, draw(coord), draw(coord)
    legs = []
    for _ in range(draw(st.integers(0, 8))):
        if draw(st.booleans()):
            x, y = draw(coord), draw(coord)  # a jump
        dt = draw(st.sampled_from([0.0, 1e-300, 0.5, 1.0, 3.25]))
        x1, y1 = draw(coord), draw(coord)
        stored = draw(st.booleans()) and dt > 0
        v = ((x1 - x) / dt, (y1 - y) / dt) if stored else (math.nan, math.nan)
        legs.append(Leg(t, t + dt, x, y, x1, y1, *v))
        t, x, y = t + dt, x1, y1
    now = draw(st.floats(0.0, 1e6))
    last = Leg(now + t, now + t + draw(st.sampled_from([0.0, 2.0])), x, y, draw(coord), draw(coord))
    return legs, now, last


@settings(max_examples=300, deadline=None)
@given(plans())
def test_shifted_geometry_is_leg_geometry_of_the_shifted_legs(plan: tuple[list[Leg], float, Leg]) -> None:
    plan_legs, now, last = plan
    legs, segs, box = shifted_geometry(plan_legs, now, last)
    want = [g.shifted(now) for g in plan_legs] + [last]
    assert legs == want
    assert all(type(g) is Leg for g in legs)
    want_segs, want_box = leg_geometry(want)
    assert segs == want_segs
    assert box == want_box
