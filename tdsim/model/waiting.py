"""Where a warned defender waits for an announced arrival (pure geometry, no engine).

An arrival announced before it spawns has a known ray: it spawns at ``R u(theta)`` (R = r_T +
rho_T) and runs inward along ``u(theta)``. A defender with nothing to capture can wait on that
ray instead of flying its idle run. From a point of the ray at radius r the intruder comes
straight at it: contact when it reaches r + rho_A, at ``t_spawn + (R - rho_A - r) / nu`` if the
defender only waits (sooner if the planner flies it outward at the spawn), and the head-on
contact is a capture whenever the intruder's Apollonius disc then stays off the target,
``r + rho_A - nu rho_A / (1 + nu) > r_T`` (the disc's nearest point to the centre lies on the
ray). The farther out the defender waits, the sooner the engagement starts after the spawn, and
the sooner the defender is free again.

`earliest_ray_point` is that choice: the point of the ray segment ``[0, outer] u(theta)``
(``outer`` just inside ``R - rho_A``, so the intruder never spawns in contact) farthest out that
the defender reaches by the spawn. If no point of the segment is reachable in time, it is the
point of the segment nearest the defender; the defender decides again when the intruder spawns.
"""

from __future__ import annotations

import math

from tdsim.model.geometry import Point


def earliest_ray_point(x: Point, reach: float, angle: float, outer: float) -> Point:
    """The farthest-out point of the segment ``[0, outer] u(angle)`` within ``reach`` of ``x``
    (``reach`` >= 0: the distance the defender flies before the spawn); if none is, the point of
    the segment nearest ``x``."""
    ux, uy = math.cos(angle), math.sin(angle)
    outer = max(0.0, outer)
    b = x[0] * ux + x[1] * uy  # the projection of x on the ray's line
    h2 = (x[0] * x[0] + x[1] * x[1]) - b * b  # squared distance of x from the line
    disc = reach * reach - max(0.0, h2)
    if disc >= 0.0:
        half = math.sqrt(disc)
        lo, hi = max(0.0, b - half), min(outer, b + half)
        if lo <= hi:
            return (hi * ux, hi * uy)
    r = min(outer, max(0.0, b))
    return (r * ux, r * uy)
