"""Team epochs: the decisions of several defenders that fall at one instant, made together.

Every defender that asked to decide, and every one without a target, is free. Under
``assignment: independent`` each free defender applies the trial's strategy, lowest id first, to
the intruders no other defender is engaging (the claims of this epoch included); otherwise the
team rule (`tdsim.engine.assignment`: optimal, or a plug-in) assigns the free defenders at once.
The functions act on the game (`tdsim.engine.game.Game`), whose process schedules the epoch.

With an outside decider (``Game(..., outside=True)``, `tdsim.engine.driver.Driver`) the epoch is
published as one `PendingTeamDecision`: every free defender's candidates at once, answered with
``{defender: intruder or None}``. `PendingTeamDecision.engine_answer` is what the engine's own
rule would answer; with it the tables equal `run_trial`'s to the last bit (tests/engine/test_driver_teams.py).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import simpy
from simpy.events import URGENT

from tdsim.engine.assignment import TeamContext, TeamStrategy, check_assignment
from tdsim.engine.bodies import RADIAL, Defender, Intruder
from tdsim.engine.decisions import Candidate, DecisionContext, Strategy
from tdsim.model.engagement import Engagement
from tdsim.model.geometry import Point

if TYPE_CHECKING:
    from tdsim.engine.game import Game


def free_defenders(game: Game, requests: set[int]) -> list[Defender]:
    """Every defender that asked, and every one without a target, lowest id first."""
    return [d for d in game.defenders if d.id in requests or d.mode in ("idle", "replan")]


def unclaimed_pool(game: Game, free: list[Defender]) -> list[Intruder]:
    """The intruders in their radial run that no defender outside ``free`` engages or chases."""
    now = game.env.now
    free_ids = {d.id for d in free}
    claimed = {o.target for o in game.defenders if o.id not in free_ids and o.mode in ("engage", "chase")}
    return [it for it in game.alive.values() if it.state == RADIAL and it.t_breach > now and it.id not in claimed]


def team_context(
    game: Game, free: list[Defender], positions: dict[int, Point], pool: list[Intruder]
) -> tuple[TeamContext, dict[int, Intruder]]:
    by_id = {it.id: it for it in pool}
    views = {d.id: game._views(positions[d.id], pool) for d in free}
    tctx = TeamContext(
        game.env.now,
        positions,
        {d.id: d.speed for d in free},
        views,
        lambda k, i: game._solve(by_id[i], game.defenders[k], positions[k]),
    )
    return tctx, by_id


def apply_assignment(
    game: Game,
    free: list[Defender],
    requests: set[int],
    positions: dict[int, Point],
    answer: Mapping[int, int | None],
    tctx: TeamContext,
    by_id: dict[int, Intruder],
) -> None:
    """Commit a checked answer, lowest id first."""
    for d in free:
        cid = answer.get(d.id)
        if cid is None:
            apply_decision(game, d, positions[d.id], None, None, d.id in requests)
        else:
            apply_decision(game, d, positions[d.id], by_id[cid], tctx.engagement(d.id, cid), True)


def decide_team(game: Game, requests: set[int]) -> None:
    """One team epoch: every defender that asked, and every one without a target, is free."""
    now = game.env.now
    free = free_defenders(game, requests)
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
    pool = unclaimed_pool(game, free)
    positions = {d.id: d.pos(now) for d in free}
    if len(free) == 1 and first_rule_team(game, free[0], positions[free[0].id], pool):
        return
    tctx, by_id = team_context(game, free, positions, pool)
    answer = check_assignment(tctx, game.team_rule.assign(tctx))
    game.n_solves += tctx.solves
    apply_assignment(game, free, requests, positions, answer, tctx, by_id)


def publish_team(game: Game, requests: set[int]) -> PendingTeamDecision | None:
    """The outside variant of `decide_team`: the epoch as one pending decision (None: decided here).

    Decided here without asking, as the engine's rules would: the paper's first-intruder rule
    (a team of one), and an epoch with no unclaimed intruder (every free defender's idle run).
    """
    now = game.env.now
    free = free_defenders(game, requests)
    if not free:
        return None
    pool = unclaimed_pool(game, free)
    positions = {d.id: d.pos(now) for d in free}
    if len(free) == 1 and first_rule_team(game, free[0], positions[free[0].id], pool):
        return None
    tctx, by_id = team_context(game, free, positions, pool)
    if not pool:
        apply_assignment(game, free, requests, positions, {}, tctx, by_id)
        return None
    held = {d.id: d.target if d.mode in ("engage", "chase") else None for d in free}
    return PendingTeamDecision(game, free, requests, positions, tctx, by_id, held)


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


class PendingTeamDecision:
    """A team epoch waiting for an outside decider: every free defender decides at once.

    ``free``: the free defenders' ids, lowest first; ``candidates(d)``: the intruders in their
    radial run that no other (busy) defender engages, as defender ``d`` sees them (the same
    intruders for every free defender; the free defenders' own targets are released);
    ``context``: the `TeamContext` a team strategy sees (``engagement(d, i)``, cached).
    Answer with ``{defender: intruder or None}`` (a free defender left out: None, its idle run).
    A defender never engages an intruder another defender engages: an intruder given to two
    defenders, one a busy defender engages, a non-candidate or a pair that is not capturable is
    refused (ValueError) before anything is applied.
    """

    __slots__ = ("_by_id", "_game", "_positions", "_requests", "_rule", "answered", "context", "free", "held", "time")

    def __init__(
        self,
        game: Game,
        free: list[Defender],
        requests: set[int],
        positions: dict[int, Point],
        context: TeamContext,
        by_id: dict[int, Intruder],
        held: dict[int, int | None],
    ) -> None:
        self._game = game
        self._requests = requests
        self._positions = positions
        self._by_id = by_id
        self._rule: TeamStrategy | None = game.team_rule
        self.time = float(game.env.now)
        self.free = [d.id for d in free]
        self.context = context
        self.held = held
        """Per free defender: the target it was engaging or chasing when the epoch began (else None)."""
        self.answered = simpy.Event(game.env)
        """The event the epoch's process waits on; it fires once the answer is applied."""

    def candidates(self, defender: int) -> list[Candidate]:
        return self.context.candidates[defender]

    def engagement(self, defender: int, intruder: int) -> Engagement | None:
        return self.context.engagement(defender, intruder)

    def capturable(self, defender: int) -> list[int]:
        """Ids of the candidates ``defender`` can capture (solves each pair, cached)."""
        return [c.id for c in self.candidates(defender) if self.engagement(defender, c.id) is not None]

    def decision_context(self, defender: int, exclude: set[int] | frozenset[int] = frozenset()) -> DecisionContext:
        """The single-defender view of ``defender`` (for a `Strategy`), without the ``exclude`` ids."""
        cands = [c for c in self.candidates(defender) if c.id not in exclude]
        return DecisionContext(
            self.time, self._positions[defender], cands, lambda i: self.context.engagement(defender, i)
        )

    def engine_answer(self, strategy: Strategy) -> dict[int, int | None]:
        """What the engine's own team epoch answers: the team rule, or ``strategy`` under independent.

        Independent: lowest id first, each free defender applies ``strategy`` to the candidates not
        taken earlier in this epoch nor held by a free defender that has not decided yet (whose
        claim still stands when the engine decides in turn).
        """
        if self._rule is not None:
            return dict(self._rule.assign(self.context))
        out: dict[int, int | None] = {}
        taken: set[int] = set()
        for k, d in enumerate(self.free):
            later = {self.held[o] for o in self.free[k + 1 :]}
            ctx = self.decision_context(d, taken | {i for i in later if i is not None})
            cid = strategy.choose(ctx) if ctx.candidates else None
            if cid is not None:
                if self.engagement(d, cid) is None:
                    raise RuntimeError(f"strategy chose intruder {cid}, which is not capturable")
                taken.add(cid)
            out[d] = cid
        return out

    def answer(self, choices: Mapping[int, int | None]) -> None:
        """Apply every free defender's choice at once (checked first; see the class docstring)."""
        game = self._game
        if game.pending is not self:
            raise RuntimeError(f"the team decision at t={self.time!r} was already answered")
        busy = {o.target: o.id for o in game.defenders if o.id not in self.free and o.mode in ("engage", "chase")}
        for d, i in choices.items():
            if i is not None and d in self.free and i in busy:
                raise ValueError(
                    f"answer: defender {d} chose intruder {i}, which defender {busy[i]} engages at t={self.time!r}: "
                    "a defender never engages an intruder another defender engages"
                )
        answer = check_assignment(self.context, _plain(choices))
        game.pending = None
        free = [game.defenders[d] for d in self.free]
        apply_assignment(game, free, self._requests, self._positions, answer, self.context, self._by_id)
        game.n_solves += self.context.solves
        ev = self.answered
        ev._ok = True
        ev._value = None
        game.env.schedule(ev, URGENT)  # the epoch's process resumes before anything else


def _plain(choices: Mapping[Any, Any]) -> dict[int, int | None]:
    """The answer with plain ints (numpy integers from a policy are accepted)."""
    out: dict[int, int | None] = {}
    for d, i in choices.items():
        out[_integer(d, "defender")] = None if i is None else _integer(i, f"choice of defender {d}")
    return out


def _integer(value: Any, what: str) -> int:
    try:
        k = int(value)
    except (TypeError, ValueError):
        raise ValueError(f"answer: {what}={value!r}: must be an integer") from None
    if k != value or isinstance(value, bool):
        raise ValueError(f"answer: {what}={value!r}: must be an integer")
    return k
