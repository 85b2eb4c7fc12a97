"""Where an intruder that cannot avoid capture can be taken: its reachable capture set (pure).

At a capture contact the pair's Apollonius disc D (centre x_C = alpha x_A - beta x_D, radius
r_C = gamma |x_A - x_D|, Eq. 3) holds the points the intruder reaches no later than the
defender, and lies inside the TSR without meeting the target (that is what makes the contact a
capture). The *reachable capture set* is the closed disc D:

* a point P outside D cannot be the capture point: the intruder's straight run to it leaves D
  through the Apollonius circle, where the defender, flying straight to that crossing, takes it
  first;
* every point P of D can: the intruder runs straight to P at the constant speed
  ``|P - x_A| / t_P`` (at most nu), where ``t_P = |P - x_D|`` is the defender's straight flight
  (speed 1 in the pair's game), and both arrive at P at t_P. On the way the defender is never on
  the intruder: along the segment x_A + s (P - x_A), s in [0, 1], the gap
  ``g(s) = |x_A + s (P - x_A) - x_D| - s t_P`` is convex, positive at s = 0, zero at s = 1 and
  decreasing there (``g'(1) <= |P - x_A| - t_P < 0`` since |P - x_A| <= nu t_P), so positive
  on [0, 1).

On the Apollonius circle both run at full speed (|P - x_A| = nu t_P); the paper's rule (the
default, ``farthest``) takes the circle's point farthest from the target,
x_p = x_C + r_C u(theta_C) (Eq. 10). Contacts, captures and breaches stay closed-form: the capture
time and both legs follow from P alone.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from tdsim.model import geometry as geo
from tdsim.model import tolerances
from tdsim.model.geometry import Point
from tdsim.model.params import GameParams

__all__ = ["CaptureRun", "capture_run", "circle_points", "in_capture_set", "outside_by"]


def circle_points(params: GameParams, x_a: Point, x_d: Point, count: int) -> list[Point]:
    """``count`` equally spaced points of the pair's Apollonius circle, the first the farthest point x_p.

    Point k sits at angle theta_C + 2 pi k / count around the centre; point 0 is exactly
    `geometry.capture_point` (the default capture point, bit for bit).
    """
    if count < 1:
        raise ValueError(f"count={count!r}: must be >= 1")
    cx, cy, rc = geo.apollonius_circle(params, x_a, x_d)
    out = [geo.capture_point(params, x_a, x_d)]
    if count == 1:
        return out
    ux, uy = out[0][0] - cx, out[0][1] - cy
    theta_c = math.atan2(uy, ux) if rc > 0.0 else 0.0
    for k in range(1, count):
        a = theta_c + 2.0 * math.pi * k / count
        out.append((cx + rc * math.cos(a), cy + rc * math.sin(a)))
    return out


def outside_by(params: GameParams, x_a: Point, x_d: Point, point: Point) -> float:
    """|P - x_C| - r_C: how far P lies outside the Apollonius circle (<= 0: in the disc)."""
    cx, cy, rc = geo.apollonius_circle(params, x_a, x_d)
    return math.hypot(point[0] - cx, point[1] - cy) - rc


def in_capture_set(params: GameParams, x_a: Point, x_d: Point, point: Point, tol: float | None = None) -> bool:
    """Is P in the reachable capture set, the closed Apollonius disc (within ``tol``, default
    `tolerances.tangency_tol` of the game)?"""
    if not (math.isfinite(point[0]) and math.isfinite(point[1])):
        return False
    return outside_by(params, x_a, x_d, point) <= (tolerances.tangency_tol(params) if tol is None else tol)


class CaptureRun(NamedTuple):
    """The closed-form capture at a point P of the reachable set: duration and the intruder's speed."""

    duration: float
    """Real time from the contact to the capture at P."""
    intruder_speed: float
    """The intruder's constant speed on its straight run to P (its own nu on the circle)."""


def capture_run(
    params: GameParams, x_a: Point, x_d: Point, point: Point, nu: float, defender_speed: float
) -> CaptureRun:
    """Both bodies' straight runs to P of the pair's disc (``params``: the pair's game).

    On the Apollonius circle (within `tolerances.tangency_tol`) both run at full speed and the capture comes after
    |P - x_A| / nu, as for the farthest point; inside the disc the defender's flight |P - x_D| / v_D
    is the longer and the intruder slows to arrive with it. ``nu``: the intruder's own speed.
    """
    run = math.hypot(point[0] - x_a[0], point[1] - x_a[1])
    if outside_by(params, x_a, x_d, point) >= -tolerances.tangency_tol(params):
        return CaptureRun(run / nu, nu)
    duration = math.hypot(point[0] - x_d[0], point[1] - x_d[1]) / defender_speed
    return CaptureRun(duration, run / duration)
