"""The waiting point on an announced arrival's ray: the farthest-out point reachable by the spawn."""

from __future__ import annotations

import math

from hypothesis import given
from hypothesis import strategies as st

from tdsim.model.waiting import earliest_ray_point

OUTER = 9.0 - 1.0 * (1 + 1e-6)


def test_exact_cases() -> None:
    assert earliest_ray_point((0.0, 0.0), 4.0, 0.0, OUTER) == (4.0, 0.0)
    assert earliest_ray_point((0.0, 0.0), 10.0, 0.0, OUTER) == (OUTER, 0.0)  # capped inside the spawn circle
    assert earliest_ray_point((0.0, 3.0), 5.0, 0.0, OUTER) == (4.0, 0.0)  # 3-4-5
    assert earliest_ray_point((0.0, 3.0), 2.0, 0.0, OUTER) == (0.0, 0.0)  # out of reach: the nearest point
    assert earliest_ray_point((-5.0, 0.0), 2.0, 0.0, OUTER) == (0.0, 0.0)  # behind the centre: the centre
    assert earliest_ray_point((12.0, 0.0), 1.0, 0.0, OUTER) == (OUTER, 0.0)  # beyond the segment: its end
    x, y = earliest_ray_point((0.0, 0.0), 2.0, math.pi / 2, OUTER)
    assert abs(x) < 1e-15 and y == 2.0


def _segment_distance(x: tuple[float, float], angle: float, outer: float) -> tuple[float, float]:
    """Distance from x to the segment [0, outer] u(angle), and the radius of the nearest point."""
    ux, uy = math.cos(angle), math.sin(angle)
    r = min(outer, max(0.0, x[0] * ux + x[1] * uy))
    return math.hypot(x[0] - r * ux, x[1] - r * uy), r


coord = st.floats(-12, 12, allow_nan=False)


@given(coord, coord, st.floats(0, 20), st.floats(-math.pi, math.pi), st.floats(0, 10))
def test_farthest_reachable_point_of_the_segment(x: float, y: float, reach: float, angle: float, outer: float) -> None:
    wx, wy = earliest_ray_point((x, y), reach, angle, outer)
    r = math.hypot(wx, wy)
    ux, uy = math.cos(angle), math.sin(angle)
    assert r <= outer + 1e-12
    assert r < 1e-12 or abs(wx * uy - wy * ux) <= 1e-9 * max(1.0, r)  # on the ray
    assert r < 1e-12 or wx * ux + wy * uy > 0
    gap, r_near = _segment_distance((x, y), angle, outer)
    dist = math.hypot(wx - x, wy - y)
    if gap <= reach * (1 - 1e-9) - 1e-12:  # some point of the segment is reachable
        assert dist <= reach * (1 + 1e-9) + 1e-9
        farther = r + 1e-6 * max(1.0, r)
        if farther <= outer:  # a point farther out is not reachable
            assert math.hypot(farther * ux - x, farther * uy - y) > reach - 1e-9
    elif gap > reach * (1 + 1e-9) + 1e-12:
        assert abs(r - r_near) <= 1e-9 * max(1.0, r)  # none is: the nearest point
