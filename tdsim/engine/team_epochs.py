"""Team epochs: the decisions of several defenders that fall at one instant, made together.

Every defender that asked to decide, and every one without a target, is free. Under
``assignment: independent`` each free defender applies the trial's strategy, lowest id first, to
the intruders no other defender is engaging (the claims of this epoch included); otherwise the
team rule (`tdsim.engine.assignment`: optimal, or a plug-in) assigns the free defenders at once.
The functions act on the game (`tdsim.engine.game.Game`), whose process schedules the epoch.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from tdsim.engine.assignment import TeamContext, check_assignment
from tdsim.engine.bodies import RADIAL, Defender, Intruder
from tdsim.model.engagement import Engagement
from tdsim.model.geometry import Point

if TYPE_CHECKING:
    from tdsim.engine.game import Game


def decide_team(game: Game, requests: set[int]) -> None:
    """One team epoch: every defender that asked, and every one without a target, is free."""
    now = game.env.now
    free = [d for d in game.defenders if d.id in requests or d.mode in ("idle", "replan")]
    if not free:
        return
    if game.team_rule is None:
        # independent: each free defender applies the trial's strategy, lowest id first,
        # to the intruders no other defender is engaging (claims of this epoch included)
        for d in free:
            xd = d.pos(now)
            cands = game._candidates(d, now)
            if first_rule_team(game, d, xd, cands):
                continue
            if not cands:
                apply_decision(game, d, xd, None, None, d.id in requests)
                continue
            by_id = {it.id: it for it in cands}
            cid, ctx = game._choose(now, d, xd, game._views(xd, cands), by_id)
            if cid is None:
                apply_decision(game, d, xd, None, None, d.id in requests)
                continue
            plan = ctx.engagement(cid)
            if plan is None:
                raise RuntimeError(f"strategy chose intruder {cid}, which is not capturable")
            apply_decision(game, d, xd, by_id[cid], plan, True)
        return
    free_ids = {d.id for d in free}
    claimed = {o.target for o in game.defenders if o.id not in free_ids and o.mode in ("engage", "chase")}
    pool = [it for it in game.alive.values() if it.state == RADIAL and it.t_breach > now and it.id not in claimed]
    positions = {d.id: d.pos(now) for d in free}
    if len(free) == 1 and first_rule_team(game, free[0], positions[free[0].id], pool):
        return
    by_id = {it.id: it for it in pool}
    views = {d.id: game._views(positions[d.id], pool) for d in free}
    tctx = TeamContext(
        now,
        positions,
        {d.id: d.speed for d in free},
        views,
        lambda k, i: game._solve(by_id[i], game.defenders[k], positions[k]),
    )
    answer = check_assignment(tctx, game.team_rule.assign(tctx))
    game.n_solves += tctx.solves
    for d in free:
        cid = answer[d.id]
        if cid is None:
            apply_decision(game, d, positions[d.id], None, None, d.id in requests)
        else:
            apply_decision(game, d, positions[d.id], by_id[cid], tctx.engagement(d.id, cid), True)


def first_rule_team(game: Game, d: Defender, xd: Point, cands: list[Intruder]) -> bool:
    if not (game.first_rule_pending and cands):
        return False
    d.version += 1
    game.n_epochs += 1
    d.deciding = True
    try:
        done = game._first_rule(d, xd, cands)
    finally:
        d.deciding = False
    if done:
        game._rearm(d)
    else:
        d.version -= 1
        game.n_epochs -= 1
    return done


def apply_decision(
    game: Game, d: Defender, xd: Point, it: Intruder | None, plan: Engagement | None, asked: bool
) -> None:
    """Commit a team epoch's decision for ``d`` (a defender that stays idle unasked keeps its run)."""
    if it is None and not asked and d.mode == "idle":
        return
    d.version += 1
    game.n_epochs += 1
    d.deciding = True  # the defender acts now, as if its own process were running
    try:
        game._commit(d, xd, it, plan)
    finally:
        d.deciding = False
    game._rearm(d)
