"""``team: {contact: intersect}``: a contact decided by every defender the intruder senses.

At a contact of intruder i with defender d, the members are d and every other defender inside
i's sensing disc at that instant (those it already senses and resumed past, and any on or inside
its disc), except defenders chasing another intruder in a full-information phase: those are
committed to their capture. When d itself is chasing another intruder, or no other defender is a
member, the pair rule decides (`rules.contact_response`, the one-defender game). Otherwise the
intersection of the members' Apollonius discs decides (`rules.intersection_response`):

* breach or escape: the intruder runs to the rule's point (its record names d, the contact's
  defender); every defender that was engaging it decides again at the team epoch of this instant.
* capture: the capturer is the member whose circle is binding at the capture point (of several,
  the one engaging the intruder, else the lowest id: they arrive there together). It flies
  straight to the point, arriving with the intruder. If it was engaging another intruder, that
  plan is dropped and the intruder returns to the pool (a team epoch at this instant lets idle
  defenders take it). Every other member keeps its own plan, or its idle run; a member that was
  engaging the captured intruder decides again at the team epoch.
* resume: as for one defender, d is recorded as sensed and the intruder runs on.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from tdsim.engine.bodies import CHASE, RUN, Defender, Intruder
from tdsim.engine.rules import intersection_response
from tdsim.model.engagement import Leg

if TYPE_CHECKING:
    from tdsim.engine.game import Game


def members(game: Game, it: Intruder, d: Defender, now: float) -> list[Defender]:
    """The defenders whose discs decide ``it``'s contact with ``d`` (in id order; [d]: the pair rule)."""
    if d.mode == "chase" and d.target != it.id:
        return [d]
    xa = it.pos(now)
    out = []
    for o in game.defenders:
        if o is d:
            out.append(o)
            continue
        if o.mode == "chase":
            continue
        if o.id in it.in_contact:
            out.append(o)
            continue
        xo = o.pos(now)
        reach = it.p.sensing_radius + it.pair_tol[o.id].sensing.at(now)
        if math.hypot(xo[0] - xa[0], xo[1] - xa[1]) <= reach:
            out.append(o)
    return out


def joint_full_info(game: Game, it: Intruder, d: Defender, team: list[Defender], now: float) -> None:
    """Start of a full-information phase of ``it`` against the members ``team`` (d among them)."""
    xa = it.pos(now)
    if math.isnan(it.t_sensed):
        it.t_sensed = now
    game.log(now, "sensed", it.id, d.id, xa)
    engaged = any(o.engaging(it.id) for o in team)
    joint = intersection_response(
        [it.pair_p[o.id] for o in team],
        xa,
        [o.pos(now) for o in team],
        engaged,
        game.opt.non_target_escape,
        game.opt.breach_run,
        max(it.pair_tol[o.id].tangency.at(now) for o in team),
    )
    resp = joint.response
    nu = it.p.speed_ratio
    if resp.action == "breach_run" or resp.action == "escape_run":
        it.state = RUN
        it.run_to(now, resp.point, nu, resp.outcome, d.id)
        if engaged:
            it.t_engaged = now
        _redecide_engagers(game, it.id, None)
    elif resp.action == "capture_run":
        binding = [team[k] for k in joint.binding]
        capturer = next((o for o in binding if o.engaging(it.id)), binding[0])
        _redecide_engagers(game, it.id, capturer)
        released = capturer.mode == "engage" and capturer.target != it.id
        xc = capturer.pos(now)
        it.state = CHASE
        it.t_engaged = now
        it.run_to(now, resp.point, nu, "captured", capturer.id)
        game.log(now, "engaged", it.id, capturer.id, xc)
        capturer.plan_t = math.nan
        capturer.plan = None
        game.set_legs(
            capturer,
            [Leg(now, it.t_stop, xc[0], xc[1], resp.point[0], resp.point[1])],
            [("chase", it.id)],
            "chase",
            it.id,
        )
        if released:
            game.epochs.schedule_team_epoch()  # the dropped target is unclaimed again: idle defenders may take it
    else:
        it.in_contact.add(d.id)
    game.moved(it)
    game.reschedule(it)


def _redecide_engagers(game: Game, intruder: int, keep: Defender | None) -> None:
    """Every defender (but ``keep``) that was engaging ``intruder`` decides again at this instant."""
    for o in game.defenders:
        if o is not keep and o.engaging(intruder):
            game.epochs.request(o)
