"""What a sensing contact means: the full-information phase, decided by the Apollonius circle.

At a contact the intruder sees the defender, and the pair's Apollonius circle at that instant
decides (`geometry.classify_contact`): the intruder breaches if the circle meets the target,
escapes if it crosses the TSR boundary, is captured at the circle's point farthest from the
target if the defender is really coming for it, and otherwise resumes its radial run (paper,
end of section III-B: a rational defender does not waste time on an intruder that can escape,
so an intruder that is not engaged infers it is not the target). ``non_target_escape='escape'``
makes a non-target whose circle leaves the TSR escape instead.

Where the intruder runs to breach (``breach_run``):

* ``'rational'`` (the default): the fastest breach it is guaranteed, the point of the target inside the disc
  nearest to the intruder (`rational_breach_point`). The segment to any point of the disc stays in
  the (convex) disc, so every such run is safe, and the earliest is the nearest point.
* ``'apollonius_center'`` (the earlier default): to r_T u(theta_C), the target point
  deepest inside the disc, on the ray through the disc's centre; it can breach later than the
  intruder's unopposed radial run would have.

``contact: intersect`` (`intersection_response`): while the intruder senses two or more
defenders, their Apollonius discs' intersection K decides (`tdsim.model.apollonius_intersection`):

* breach if K meets the target, whoever the defenders are after. ``breach_run='rational'``: to
  the point of K and the target nearest to the intruder; ``'apollonius_center'``: to the deepest
  point of K among the discs' own breach points r_T u(theta_C_k), else to the rational point.
* escape if K leaves the TSR, when one of them is engaging the intruder (or with
  ``non_target_escape='escape'``), to the deepest of the discs' own escape points in K, else to
  where the run toward K's farthest point crosses the TSR boundary; otherwise it resumes.
* capture otherwise, at K's point farthest from the target, by a defender whose circle is binding
  there, whether or not any of them was engaging it: the trap is a sure capture. This is what lets
  two defenders capture an intruder that neither could alone.

With one sensed defender the pair rule above decides, so ``intersect`` differs from ``pair`` only
at contacts where the intruder senses several defenders at once.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Literal, NamedTuple

from tdsim.model import apollonius_intersection as ai
from tdsim.model import geometry as geo
from tdsim.model import tolerances
from tdsim.model.geometry import Point
from tdsim.model.params import GameParams


class Response(NamedTuple):
    """What the intruder does after a contact: run to ``point`` ending as ``outcome``, or resume."""

    action: Literal["breach_run", "escape_run", "capture_run", "resume"]
    outcome: str
    """'breached', 'escaped' or 'captured' at the end of the run; '' for 'resume'."""
    point: Point


BREACH_RUNS = ("apollonius_center", "rational")


def rational_breach_point(p: GameParams, intruder: Point, defender: Point) -> Point:
    """The point of the target inside the pair's Apollonius disc nearest to the intruder.

    Contract: call it for a breach contact (the disc meets the target). The intruder is outside
    the target, so the nearest point lies on the target circle, where the distance to the intruder
    grows with the angle from the intruder's ray: it is the radial point r_T u(theta_A) when that
    is in the disc, else the intersection of the target circle and the Apollonius circle on the
    intruder's side (the arc of the target circle in the disc ends there).
    """
    cx, cy, rc = geo.apollonius_circle(p, intruder, defender)
    rt = p.target_radius
    ra = math.hypot(*intruder)
    radial = (rt * intruder[0] / ra, rt * intruder[1] / ra)
    d = math.hypot(cx, cy)
    if d == 0.0 or math.hypot(radial[0] - cx, radial[1] - cy) <= rc:
        return radial
    # |X| = r_T and |X - c| = r_C: at distance a along u(theta_C), half-chord h across it
    a = (rt * rt - rc * rc + d * d) / (2.0 * d)
    h = math.sqrt(max(rt * rt - a * a, 0.0))
    ux, uy = cx / d, cy / d
    p1 = (a * ux - h * uy, a * uy + h * ux)
    p2 = (a * ux + h * uy, a * uy - h * ux)
    d1 = math.hypot(p1[0] - intruder[0], p1[1] - intruder[1])
    d2 = math.hypot(p2[0] - intruder[0], p2[1] - intruder[1])
    return p1 if d1 <= d2 else p2


CAPTURE_TIMES = ("exact", "printed")


def capture_duration_formula(p: GameParams, intruder: Point, defender: Point, sign: float) -> float:
    """alpha rho sqrt(1 + nu^2 + sign 2 nu cos(theta_e - theta_C)), rho = |x_D - x_A|.

    sign = -1 is the exact duration of the chase to x_p (= |x_p - x_D|, `geometry.capture_duration`);
    sign = +1 is the section-IV remark as printed (docs/papers/errata.md), the hypothesis of
    ``capture_time='printed'``: shorter than the chase for cos(theta_e - theta_C) < 0, so a chase
    timed by it flies faster than the defender's speed, longer (slower) otherwise.
    """
    cx, cy, _ = geo.apollonius_circle(p, intruder, defender)
    ex, ey = defender[0] - intruder[0], defender[1] - intruder[1]
    rho = math.hypot(ex, ey)
    # the centre at the origin: every direction is as far, the capture point takes the intruder's
    theta_c = math.atan2(cy, cx) if math.hypot(cx, cy) > 0.0 else math.atan2(intruder[1], intruder[0])
    nu = p.speed_ratio
    arg = 1.0 + nu * nu + sign * 2.0 * nu * math.cos(math.atan2(ey, ex) - theta_c)
    return p.alpha * rho * math.sqrt(max(arg, 0.0))


def contact_response(
    p: GameParams,
    intruder: Point,
    defender: Point,
    is_target: bool,
    non_target_escape: str,
    breach_run: str = "rational",
    tol: float | None = None,
) -> Response:
    """The intruder's response to a contact with one pursuer (the pair's Apollonius circle); ``tol``:
    the tangency tolerance (`tolerances.tangency_tol` of the bodies' clock time)."""
    out = geo.classify_contact(p, intruder, defender, tol)
    if out.outcome == "breach":
        if breach_run == "rational":
            return Response("breach_run", "breached", rational_breach_point(p, intruder, defender))
        return Response("breach_run", "breached", out.point)
    if out.outcome == "escape" and (is_target or non_target_escape == "escape"):
        return Response("escape_run", "escaped", out.point)
    if out.outcome == "capture" and is_target:
        return Response("capture_run", "captured", out.point)
    return Response("resume", "", out.point)


class JointResponse(NamedTuple):
    """The intersection rule's response, and (for a capture) who can capture at the point."""

    response: Response
    binding: tuple[int, ...]
    """Indices (into the defenders given) whose circles pass through the capture point; () unless
    the response is a capture run."""


def intersection_response(
    pairs: Sequence[GameParams],
    intruder: Point,
    defenders: Sequence[Point],
    engaged: bool,
    non_target_escape: str,
    breach_run: str = "rational",
    tol: float | None = None,
) -> JointResponse:
    """The intruder's response to several sensed defenders: the intersection of the pairs'
    Apollonius discs decides (module docstring). ``pairs[k]`` is the game of the intruder against
    ``defenders[k]`` (its own speed ratio); ``engaged``: one of them is engaging the intruder; ``tol``:
    the tangency tolerance (`tolerances.tangency_tol`)."""
    discs = [geo.apollonius_circle(pp, intruder, xd) for pp, xd in zip(pairs, defenders, strict=True)]
    p = pairs[0]
    fallback = ai.unit_toward(intruder, (1.0, 0.0))
    if tol is None:
        tol = tolerances.tangency_tol(p)
    out = ai.classify_intersection(discs, p.target_radius, p.spawn_radius, fallback, tol)
    far = out.farthest
    if far is None:
        raise RuntimeError(
            f"intersection_response: the Apollonius discs of the intruder at {intruder!r} and the defenders "
            f"at {list(defenders)!r} have no common point (a defender on the intruder?)"
        )
    if out.outcome == "breach":
        return JointResponse(
            Response("breach_run", "breached", ai.breach_point(discs, intruder, p.target_radius, breach_run)), ()
        )
    if out.outcome == "escape":
        if engaged or non_target_escape == "escape":
            point = ai.escape_point(discs, intruder, far.point, p.spawn_radius)
            return JointResponse(Response("escape_run", "escaped", point), ())
        return JointResponse(Response("resume", "", far.point), ())
    return JointResponse(Response("capture_run", "captured", far.point), far.binding)
