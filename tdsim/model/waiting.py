"""Where a warned defender waits for an announced arrival (pure geometry, no engine).

An arrival announced before it spawns has a known ray: it spawns at ``R u(theta)`` (R = r_T +
rho_T) and runs inward along ``u(theta)`` at speed nu. A defender with nothing to capture can
wait on that ray instead of flying its idle run. After the spawn the engagement is the
planner's (the earliest sensing-safe engagement from wherever the defender is); the farther out
on the ray the defender waits, the nearer it is to where the intruder is just after its spawn,
and the sooner that engagement can start and the capture end. (Waiting is not a head-on trap:
with the defender inward of it the intruder's capture point, the Apollonius point farthest from
the target, lies outward, a chase of rho_A / (1 - nu) or an escape; the planner engages from
the side.)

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
