"""The intersection of Apollonius discs (tdsim.model.apollonius_intersection), each closed form
against an independent construction: the disc from the race condition |X - A| < nu |X - D|
sampled point by point, extrema against the boundary found by casting rays from an interior
point (quadratic exits, no vertex enumeration), emptiness against dense boundary samples."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from tdsim.engine.rules import intersection_response, rational_breach_point
from tdsim.model import apollonius_intersection as ai
from tdsim.model import geometry as geo
from tdsim.model.params import PAPER_PARAMS, GameParams

finite = st.floats(min_value=-8.0, max_value=8.0, allow_nan=False, allow_infinity=False)
speed = st.floats(min_value=0.1, max_value=0.95, allow_nan=False)
RAYS = 8000


@settings(max_examples=25, deadline=None)
@given(finite, finite, finite, finite, speed)
def test_the_apollonius_disc_is_where_the_intruder_arrives_first(
    ax: float, ay: float, dx: float, dy: float, nu: float
) -> None:
    """Centre (A - nu^2 D)/(1 - nu^2), radius nu |A - D|/(1 - nu^2): geometry's circle is the race's boundary."""
    a, d = (ax, ay), (dx, dy)
    sep = math.hypot(dx - ax, dy - ay)
    if sep < 1e-3:
        return
    p = GameParams(4.0, 1.0, 100.0, nu, check_assumption=False)
    cx, cy, r = geo.apollonius_circle(p, a, d)
    k = 1.0 - nu * nu
    assert math.isclose(cx, (ax - nu * nu * dx) / k, rel_tol=1e-12, abs_tol=1e-12)
    assert math.isclose(cy, (ay - nu * nu * dy) / k, rel_tol=1e-12, abs_tol=1e-12)
    assert math.isclose(r, nu * sep / k, rel_tol=1e-12)
    th = np.linspace(0.0, 2.0 * math.pi, 64, endpoint=False)
    for scale, sign in ((1.0, 0.0), (0.99, -1.0), (1.01, 1.0)):
        x, y = cx + scale * r * np.cos(th), cy + scale * r * np.sin(th)
        race = np.hypot(x - ax, y - ay) - nu * np.hypot(x - dx, y - dy)  # < 0: the intruder first
        if sign == 0.0:
            assert np.allclose(race, 0.0, atol=1e-9 * (1 + r))
        else:
            assert (np.sign(race) == sign).all()


@st.composite
def discs_around_a_point(draw: st.DrawFn) -> tuple[tuple[float, float], float, list[ai.Disc]]:
    """2 to 4 discs that all hold the disc of radius ``m`` about P (K is fat: rays from P exit once)."""
    px, py = draw(finite), draw(finite)
    m = draw(st.floats(min_value=0.3, max_value=1.0))
    n = draw(st.integers(min_value=2, max_value=4))
    out = []
    for _ in range(n):
        ang = draw(st.floats(min_value=-math.pi, max_value=math.pi))
        off = draw(st.floats(min_value=0.0, max_value=5.0))
        extra = draw(st.floats(min_value=0.0, max_value=2.0))
        out.append((px + off * math.cos(ang), py + off * math.sin(ang), off + m + extra))
    return (px, py), m, out


def ray_cast_boundary(p: tuple[float, float], discs: list[ai.Disc], n: int = RAYS) -> np.ndarray:
    """K's boundary seen from an interior point: along each ray, the first exit from any disc."""
    th = np.linspace(0.0, 2.0 * math.pi, n, endpoint=False)
    ux, uy = np.cos(th), np.sin(th)
    t = np.full(n, np.inf)
    for cx, cy, r in discs:
        wx, wy = p[0] - cx, p[1] - cy  # |w + t u| = r, t > 0
        b = wx * ux + wy * uy
        c = wx * wx + wy * wy - r * r  # < 0: p inside
        t = np.minimum(t, -b + np.sqrt(b * b - c))
    return np.stack([p[0] + t * ux, p[1] + t * uy], axis=1)


def _sampling_bound(p: tuple[float, float], m: float, pts: np.ndarray, n: int = RAYS) -> float:
    """How far a boundary point can be from the nearest ray's: |X - P|^2 dtheta / m (rays never
    graze K's boundary, which stays outside the disc of radius m about P)."""
    rmax = float(np.max(np.hypot(pts[:, 0] - p[0], pts[:, 1] - p[1])))
    return rmax * rmax * (2.0 * math.pi / n) / m + 1e-9


@settings(max_examples=25, deadline=None)
@given(discs_around_a_point())
def test_the_farthest_point_is_the_boundarys_farthest(case: tuple[tuple[float, float], float, list[ai.Disc]]) -> None:
    p, m, discs = case
    far = ai.farthest_point(discs)
    assert far is not None
    assert ai.contains_all(discs, far.point)
    assert far.binding and all(
        abs(math.hypot(far.point[0] - discs[k][0], far.point[1] - discs[k][1]) - discs[k][2]) < 1e-8
        for k in far.binding
    )
    pts = ray_cast_boundary(p, discs)
    sampled = float(np.max(np.hypot(pts[:, 0], pts[:, 1])))
    assert sampled <= far.distance + 1e-9  # nothing in K beats it
    assert sampled >= far.distance - _sampling_bound(p, m, pts)  # and it is K's


@settings(max_examples=25, deadline=None)
@given(discs_around_a_point(), finite, finite)
def test_the_nearest_point_is_the_projection_onto_the_intersection(
    case: tuple[tuple[float, float], float, list[ai.Disc]], qx: float, qy: float
) -> None:
    p, m, discs = case
    q = (qx, qy)
    near = ai.nearest_point(discs, q)
    assert near is not None and ai.contains_all(discs, near)
    got = math.hypot(near[0] - qx, near[1] - qy)
    if ai.contains_all(discs, q, 0.0):
        assert got == 0.0
        return
    pts = ray_cast_boundary(p, discs)
    sampled = float(np.min(np.hypot(pts[:, 0] - qx, pts[:, 1] - qy)))
    assert sampled >= got - 1e-9
    assert sampled <= got + _sampling_bound(p, m, pts)


disc_st = st.tuples(finite, finite, st.floats(min_value=0.05, max_value=6.0))


@settings(max_examples=30, deadline=None)
@given(st.lists(disc_st, min_size=1, max_size=4))
def test_emptiness_agrees_with_dense_boundary_samples(discs: list[ai.Disc]) -> None:
    far = ai.farthest_point(discs)
    th = np.linspace(0.0, 2.0 * math.pi, 4000, endpoint=False)
    found = False
    for cx, cy, r in discs:
        x, y = cx + r * np.cos(th), cy + r * np.sin(th)
        inside = np.ones_like(x, dtype=bool)
        for ox, oy, orad in discs:
            inside &= np.hypot(x - ox, y - oy) <= orad
        found = found or bool(inside.any())
    if found:
        assert far is not None  # a sample lies in every disc: K is not empty
    if far is not None:
        assert ai.contains_all(discs, far.point)  # the answer is its own certificate
        assert ai.nearest_point(discs, (0.0, 0.0)) is not None


@settings(max_examples=25, deadline=None)
@given(
    st.floats(min_value=4.0, max_value=9.0),
    st.floats(min_value=-math.pi, max_value=math.pi),
    st.floats(min_value=0.0, max_value=2 * math.pi),
    st.floats(min_value=0.2, max_value=1.0),
)
def test_one_disc_is_the_pair_rule(radius: float, theta: float, ang: float, dist: float) -> None:
    """An intruder in the TSR (outside the target) and one defender: geometry.classify_contact's rule."""
    p = PAPER_PARAMS
    ax, ay = radius * math.cos(theta), radius * math.sin(theta)
    a = (ax, ay)
    d = (ax + dist * math.cos(ang), ay + dist * math.sin(ang))
    disc = geo.apollonius_circle(p, a, d)
    one = ai.classify_intersection([disc], p.target_radius, p.spawn_radius, ai.unit_toward(a, (1.0, 0.0)))
    pair = geo.classify_contact(p, a, d)
    if abs(pair.clearance) < 1e-7 or abs(math.hypot(disc[0], disc[1]) + disc[2] - p.spawn_radius) < 1e-7:
        return  # a tangency: the two tolerances may round apart
    assert one.outcome == pair.outcome
    assert one.farthest is not None
    if pair.outcome == "capture":
        assert math.dist(one.farthest.point, pair.point) < 1e-12
    if pair.outcome == "breach":
        assert math.dist(ai.breach_point([disc], a, p.target_radius, "apollonius_center"), pair.point) < 1e-12
        assert math.dist(ai.breach_point([disc], a, p.target_radius, "rational"), rational_breach_point(p, a, d)) < 1e-9
    if pair.outcome == "escape":
        assert math.dist(ai.escape_point([disc], a, one.farthest.point, p.spawn_radius), pair.point) < 1e-12


@settings(max_examples=25, deadline=None)
@given(discs_around_a_point(), st.floats(min_value=0.5, max_value=12.0))
def test_breach_and_escape_points_are_in_the_intersection_on_their_circle(
    case: tuple[tuple[float, float], float, list[ai.Disc]], radius: float
) -> None:
    p, _, discs = case
    far = ai.farthest_point(discs)
    near = ai.nearest_point(discs, (0.0, 0.0))
    assert far is not None and near is not None
    if math.hypot(*near) < radius - 1e-6:  # K meets the disc of this radius: a breach there
        for rule in ("apollonius_center", "rational"):
            b = ai.breach_point(discs, p, radius, rule)
            assert ai.contains_all(discs, b) and math.hypot(*b) <= radius + 1e-9
    if far.distance > radius + 1e-6 and math.hypot(*p) <= radius:  # K leaves the circle: an escape
        e = ai.escape_point(discs, p, far.point, radius)
        assert ai.contains_all(discs, e) and abs(math.hypot(*e) - radius) < 1e-9


def test_two_straddling_defenders_trap_an_intruder_that_each_pair_lets_escape() -> None:
    """The hand-built case of tests/engine/test_teams_intersect.py, in closed form: defenders at
    (6, +-0.8), the intruder at (6.6, 0) (distance 1 from both), nu = 3/4: each disc reaches
    |c| + r > 9 (escape), the lens spans x in [6, 6 + 19.2/7] on the axis (capture there)."""
    p = PAPER_PARAMS
    a, d0, d1 = (6.6, 0.0), (6.0, 0.8), (6.0, -0.8)
    for d in (d0, d1):
        assert geo.classify_contact(p, a, d).outcome == "escape"
    joint = intersection_response([p, p], a, [d0, d1], engaged=False, non_target_escape="resume")
    assert joint.response.action == "capture_run"
    assert math.dist(joint.response.point, (6.0 + 19.2 / 7.0, 0.0)) < 1e-12
    assert joint.binding == (0, 1)
