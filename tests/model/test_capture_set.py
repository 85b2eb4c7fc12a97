"""The reachable capture set (`tdsim.model.capture_set`): the circle's candidates, membership, and
the closed-form capture at a chosen point, checked against independent constructions."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tdsim.model import capture_set as cs
from tdsim.model import geometry as geo
from tdsim.model.params import GameParams

P = GameParams(target_radius=4, sensing_radius=1, tsr_width=5, speed_ratio=0.75)
XA = (5.5, 0.0)
XD = (5.5 + math.cos(2.5), math.sin(2.5))  # at distance rho_A = 1, ahead of the intruder: a capture


def test_first_candidate_is_todays_point_bit_for_bit() -> None:
    for k in (1, 2, 7, 64):
        pts = cs.circle_points(P, XA, XD, k)
        assert len(pts) == k
        assert pts[0] == geo.capture_point(P, XA, XD) == geo.classify_contact(P, XA, XD).point


def test_candidates_equally_spaced_on_the_circle() -> None:
    cx, cy, rc = geo.apollonius_circle(P, XA, XD)
    pts = cs.circle_points(P, XA, XD, 12)
    angles = [math.atan2(y - cy, x - cx) for x, y in pts]
    for (x, y), a, b in zip(pts, angles, angles[1:] + angles[:1], strict=True):
        assert math.hypot(x - cx, y - cy) == pytest.approx(rc, rel=1e-14)
        assert geo.wrap_angle(b - a) == pytest.approx(2 * math.pi / 12, abs=1e-12)
    # the farthest point is the one farthest from the target centre
    assert max(range(12), key=lambda k: math.hypot(*pts[k])) == 0


def test_count_must_be_positive() -> None:
    with pytest.raises(ValueError, match=r"count=0: must be >= 1"):
        cs.circle_points(P, XA, XD, 0)


def test_membership_is_the_closed_disc() -> None:
    cx, cy, rc = geo.apollonius_circle(P, XA, XD)
    assert cs.in_capture_set(P, XA, XD, (cx, cy))
    assert cs.in_capture_set(P, XA, XD, XA)
    assert cs.in_capture_set(P, XA, XD, (cx + rc, cy))
    assert cs.in_capture_set(P, XA, XD, (cx + rc + 0.5e-9, cy))
    assert not cs.in_capture_set(P, XA, XD, (cx + rc + 1e-6, cy))
    assert not cs.in_capture_set(P, XA, XD, XD)  # the defender's own position: it is there first
    assert not cs.in_capture_set(P, XA, XD, (math.nan, 0.0))
    assert cs.outside_by(P, XA, XD, (cx, cy + rc + 2.0)) == pytest.approx(2.0, rel=1e-12)


def test_capture_on_the_circle_is_todays_chase() -> None:
    point = geo.capture_point(P, XA, XD)
    run = cs.capture_run(P, XA, XD, point, P.speed_ratio, 1.0)
    assert run.intruder_speed == P.speed_ratio
    assert run.duration == math.hypot(point[0] - XA[0], point[1] - XA[1]) / P.speed_ratio
    assert run.duration == pytest.approx(geo.capture_duration(P, XA, XD), rel=1e-13)


def test_capture_inside_the_disc_waits_for_the_defender() -> None:
    cx, cy, _ = geo.apollonius_circle(P, XA, XD)
    run = cs.capture_run(P, XA, XD, (cx, cy), P.speed_ratio, 1.0)
    flight = math.hypot(cx - XD[0], cy - XD[1])
    assert run.duration == flight
    assert run.intruder_speed * run.duration == pytest.approx(math.hypot(cx - XA[0], cy - XA[1]), rel=1e-15)
    assert run.intruder_speed < P.speed_ratio


def _disc_point(xa: tuple[float, float], xd: tuple[float, float], u: float, w: float) -> tuple[float, float]:
    cx, cy, rc = geo.apollonius_circle(P, xa, xd)
    r = rc * math.sqrt(u)
    return (cx + r * math.cos(w), cy + r * math.sin(w))


@settings(max_examples=200, deadline=None)
@given(
    st.floats(4.2, 9.0),
    st.floats(-math.pi, math.pi),
    st.floats(0.1, 3.0),
    st.floats(-math.pi, math.pi),
    st.floats(0.0, 1.0),
    st.floats(-math.pi, math.pi),
)
def test_no_interception_before_the_chosen_point(r: float, a: float, rho: float, e: float, u: float, w: float) -> None:
    """For every point of the disc, no point of the intruder's run is reached by the defender first:
    |Q - x_D| > the intruder's time to Q, for Q on the run before P (dense check of the convexity argument)."""
    xa = (r * math.cos(a), r * math.sin(a))
    xd = (xa[0] + rho * math.cos(e), xa[1] + rho * math.sin(e))
    point = _disc_point(xa, xd, u, w)
    run = cs.capture_run(P, xa, xd, point, P.speed_ratio, 1.0)
    assert run.intruder_speed <= P.speed_ratio
    s = np.linspace(0.0, 1.0, 201)[:-1]
    qx, qy = xa[0] + s * (point[0] - xa[0]), xa[1] + s * (point[1] - xa[1])
    t_intruder = s * run.duration
    t_defender = np.hypot(qx - xd[0], qy - xd[1])
    assert np.all(t_defender - t_intruder > -1e-9 * (1.0 + run.duration))
    # and at P they arrive together (the defender at full speed)
    assert math.hypot(point[0] - xd[0], point[1] - xd[1]) == pytest.approx(run.duration, rel=1e-9, abs=1e-12)
