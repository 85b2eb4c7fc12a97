"""What a sensing contact means: the full-information phase, decided by the Apollonius circle.

At a contact the intruder sees the defender, and the pair's Apollonius circle at that instant
decides (`geometry.classify_contact`): the intruder breaches if the circle meets the target,
escapes if it crosses the TSR boundary, is captured at the circle's point farthest from the
target if the defender is really coming for it, and otherwise resumes its radial run (paper,
end of section III-B: a rational defender does not waste time on an intruder that can escape,
so an intruder that is not engaged infers it is not the target). ``non_target_escape='escape'``
makes a non-target whose circle leaves the TSR escape instead.
"""

from __future__ import annotations

from typing import Literal, NamedTuple

from tdsim.model import geometry as geo
from tdsim.model.geometry import Point
from tdsim.model.params import GameParams


class Response(NamedTuple):
    """What the intruder does after a contact: run to ``point`` ending as ``outcome``, or resume."""

    action: Literal["breach_run", "escape_run", "capture_run", "resume"]
    outcome: str
    """'breached', 'escaped' or 'captured' at the end of the run; '' for 'resume'."""
    point: Point


def contact_response(
    p: GameParams, intruder: Point, defender: Point, is_target: bool, non_target_escape: str
) -> Response:
    """The intruder's response to a contact with one pursuer (the pair's Apollonius circle)."""
    out = geo.classify_contact(p, intruder, defender)
    if out.outcome == "breach":
        return Response("breach_run", "breached", out.point)
    if out.outcome == "escape" and (is_target or non_target_escape == "escape"):
        return Response("escape_run", "escaped", out.point)
    if out.outcome == "capture" and is_target:
        return Response("capture_run", "captured", out.point)
    return Response("resume", "", out.point)
