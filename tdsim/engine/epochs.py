"""Decision epochs: who decides when, what a decider sees, and how a decision is applied.

`Epochs` owns everything about decisions that is not physics: the requests of the instant's
team epoch, the decision an outside decider has yet to answer (``pending``), the paper's
first-intruder rule, the counters (epochs, solves per lockstep member) and `Epochs.apply`, the
one way a decision becomes the defender's flight (`tdsim.engine.game.Game.commit`).

One defender deciding alone with the trial's strategy (``TeamSpec().single``) decides inside its
own process at the epoch (`start`). Otherwise every epoch of an instant is a team epoch: the
defenders that asked (`request`) and every one without a target are free, and decide together
once every other event of the instant has run. Under ``assignment: independent`` each free
defender applies the trial's strategy, lowest id first, to the intruders no other defender is
engaging (the claims of this epoch included); otherwise the team rule
(`tdsim.engine.assignment`: optimal, or a plug-in) assigns the free defenders at once.

With an outside decider (``Game(..., outside=True)``, `tdsim.engine.driver.Driver`) the epoch is
published instead: a `PendingDecision` for one defender, one `PendingTeamDecision` for a team
epoch. The built-in weighted-distance strategies decide on plain lists (their ``rank`` hook,
`tdsim.engine.decisions.Ranking`) without building a `DecisionContext`; every other strategy
sees the context.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING, Any, cast

import simpy
from simpy.events import URGENT

from tdsim.engine.assignment import OptimalAssignment, PendingTeamDecision, TeamContext, TeamStrategy, check_assignment
from tdsim.engine.bodies import RADIAL, Defender, Intruder
from tdsim.engine.decisions import Candidate, DecisionContext, PendingDecision, Ranking, Strategy
from tdsim.model import engagement as eng
from tdsim.model.defender_speed import at_defender_speed
from tdsim.model.engagement import Engagement
from tdsim.model.geometry import Point

if TYPE_CHECKING:
    from tdsim.engine.game import Game

Screen = Callable[[int, DecisionContext], bool]
"""``screen(defender, context)``: is this outside decision worth publishing (`Epochs.screen`)?"""

SAME_INSTANT_DEFERRALS = 64
"""How often a team epoch lets the other events of its instant run first."""


class Diverged(Exception):
    """Lockstep members chose differently at an epoch: ``parts`` partitions their indices by choice."""

    def __init__(self, parts: list[list[int]], time: float):
        super().__init__(parts, time)  # SimPy re-raises a process's exception as type(e)(*e.args)
        self.parts = parts
        self.time = time

    def __str__(self) -> str:
        return f"lockstep members diverged at t={self.time!r} into {self.parts}"


def _ranking(strategy: Strategy) -> Ranking | None:
    """The strategy's ``rank`` hook, if the class that defines its ``choose`` defines ``rank`` too (a
    subclass that overrides ``choose`` alone is asked through a context)."""
    rank = getattr(strategy, "rank", None)
    if rank is None:
        return None
    mro = type(strategy).__mro__
    owner = {name: next((c for c in mro if name in vars(c)), None) for name in ("choose", "rank")}
    return cast(Ranking, rank) if owner["choose"] is owner["rank"] else None


class Epochs:
    """The decisions of one game. ``members``: the strategies played in lockstep (one, usually);
    ``outside``: decisions are published for an outside decider instead of asking the strategy."""

    def __init__(self, game: Game, members: list[Strategy], outside: bool) -> None:
        self.game = game
        self.members = members
        self.member_solves = [0] * len(members)
        """Per lockstep member: the engagement solves its strategy asked for."""
        self.n_solves = 0
        """Solves outside the strategies (the first-intruder rule, team rules)."""
        self.n_epochs = 0
        self.outside = outside
        self.pending: PendingDecision | PendingTeamDecision | None = None
        """The published decision an outside decider has not answered yet."""
        self.screen: Screen | None = None
        """Outside decisions of one defender: published only where ``screen(defender, context)`` is True;
        elsewhere the idle run, applied at once as ``answer(None)`` would (`tdsim.engine.driver.Driver`)."""
        team = game.team
        self.team_epochs = not team.single
        """Decisions go through team epochs (several defenders, or a team rule other than the strategy)."""
        self.team_rule: TeamStrategy | None = None
        if team.assignment != "independent":
            a = team.assignment
            self.team_rule = OptimalAssignment() if a == "optimal" else cast(TeamStrategy, a)
        self.requests: set[int] = set()
        self._free_now: tuple[float, frozenset[int]] = (math.nan, frozenset())
        """(instant, ids) of the last team epoch's free defenders (`deciding`)."""
        self.team_epoch_scheduled = False
        # the paper's first-intruder rule is a rule of the one-defender game; a larger team sends the
        # first intruder through the assignment like every other
        self.first_rule_pending = game.opt.first_intruder == "paper" and len(game.defenders) == 1
        ranks = [_ranking(m) for m in members]
        self.ranks: list[Ranking] | None = None if None in ranks else cast(list[Ranking], ranks)
        """The members' ranking hooks when every member has one (decided on lists, no context)."""

    def deciding(self, now: float) -> frozenset[int]:
        """The defenders free in the team epoch being decided at ``now`` (empty outside one)."""
        t, ids = self._free_now
        return ids if t == now else frozenset()

    def solves(self, member: int = 0) -> int:
        """The solves charged to ``member``'s trial: its strategy's and the engine's own."""
        return self.n_solves + self.member_solves[member]

    # -- one way of applying a decision --------------------------------------------------------
    def apply(self, d: Defender, xd: Point, it: Intruder | None, plan: Engagement | None, rearm: bool) -> None:
        """Fly ``plan`` toward ``it`` (None: the idle run) as if ``d``'s own process were running;
        ``rearm``: then let the waiting process see the new plan."""
        d.deciding = True  # wake-ups of d are its own doing: not sent
        try:
            self.game.commit(d, xd, it, plan)
        finally:
            d.deciding = False
        if rearm:
            self.game.rearm(d)

    # -- one defender ---------------------------------------------------------------------------
    def start(self, d: Defender) -> PendingDecision | None:
        """``d``'s process starts an epoch: decide at once, or return the decision an outside decider answers."""
        if self.team_epochs:
            self.request(d)
            return None
        game = self.game
        now = game.env._now
        d.version += 1
        self.n_epochs += 1
        xd = d.pos(now)
        cands = self.candidates(d, now)
        if self.first_rule(d, xd, cands):
            return None
        if not cands:
            game.commit(d, xd, None, None)
            return None
        if not self.outside:
            cid, plan = self.choose(now, d, xd, cands)
            self._commit_choice(d, xd, cands, cid, plan)
            return None
        by_id = {it.id: it for it in cands}
        ctx = DecisionContext(
            now, xd, self.views(xd, cands), lambda i: game.solve(by_id[i], d, xd), announced=game.announced()
        )
        if self.screen is not None and not self.screen(d.id, ctx):
            self._commit_choice(d, xd, cands, None, None, outside=True)  # as answer(None), without the round trip
            self.member_solves[0] += ctx.solves
            return None
        answered = simpy.Event(game.env)

        def apply(cid: int | None) -> None:
            self.pending = None
            self._commit_choice(d, xd, cands, cid, None if cid is None else ctx.engagement(cid), outside=True)
            self.member_solves[0] += ctx.solves
            answered._ok = True
            answered._value = None
            game.env.schedule(answered, URGENT)  # the process resumes before anything else

        self.pending = PendingDecision(d.id, ctx, apply, answered)
        return self.pending

    def candidates(self, d: Defender, now: float) -> list[Intruder]:
        """Intruders in their radial run, not yet breached, that no other defender is after."""
        game = self.game
        cands = [it for it in game.alive.values() if it.state == RADIAL and it.t_breach > now]
        if len(game.defenders) > 1:
            taken = {o.target for o in game.defenders if o is not d and o.mode in ("engage", "chase")}
            cands = [it for it in cands if it.id not in taken]
        return cands

    def views(self, xd: Point, cands: list[Intruder]) -> list[Candidate]:
        """The candidates as a decider sees them from ``xd``."""
        now = self.game.env.now
        views = []
        for it in cands:
            x, y = it.pos(now)
            dist = math.hypot(x - xd[0], y - xd[1])
            views.append(Candidate(it.id, (x, y), math.hypot(x, y), dist, dist <= it.p.sensing_radius, it.t_breach))
        return views

    def choose(self, now: float, d: Defender, xd: Point, cands: list[Intruder]) -> tuple[int | None, Engagement | None]:
        """Every member's choice over one shared solve cache; each member counts its own solves.

        Returns the choice and its plan (None with no choice)."""
        game = self.game
        shared: dict[int, Engagement | None] = {}
        by_id = {it.id: it for it in cands}

        def solve(i: int) -> Engagement | None:
            if i not in shared:
                shared[i] = game.solve(by_id[i], d, xd)
            return shared[i]

        if self.ranks is not None:
            choices, asked = self._ranked(now, xd, cands, solve)
            ctxs: list[DecisionContext] = []
        else:
            views = self.views(xd, cands)
            announced = game.announced()
            ctxs = [DecisionContext(now, xd, views, solve, announced=announced) for _ in self.members]
            choices = [strat.choose(ctx) for strat, ctx in zip(self.members, ctxs, strict=True)]
        if any(c != choices[0] for c in choices):
            parts: dict[int | None, list[int]] = {}
            for k, c in enumerate(choices):
                parts.setdefault(c, []).append(k)
            raise Diverged(list(parts.values()), now)
        cid = choices[0]
        plan = None if cid is None else solve(cid)  # the plan (cached, unless the strategy chose without asking)
        for k, ctx in enumerate(ctxs):
            if cid is not None:
                ctx.engagement(cid)
            self.member_solves[k] += ctx.solves
        if not ctxs:
            for k, mine in enumerate(asked):
                self.member_solves[k] += len(mine)  # the choice is among them
        return cid, plan

    def _ranked(
        self, now: float, xd: Point, cands: list[Intruder], solve: Any
    ) -> tuple[list[int | None], list[set[int]]]:
        """The ranking members' choices: each takes its first capturable candidate in its order."""
        xs, ys = xd
        hypot = math.hypot
        ids, radii, dists = [], [], []
        for it in cands:
            x, y = it.pos(now)
            ids.append(it.id)
            radii.append(hypot(x, y))
            dists.append(hypot(x - xs, y - ys))
        choices: list[int | None] = []
        asked: list[set[int]] = []
        for rank in cast(list[Ranking], self.ranks):
            mine: set[int] = set()
            choice = None
            for k in rank(ids, radii, dists):
                i = ids[k]
                mine.add(i)
                if solve(i) is not None:
                    choice = i
                    break
            choices.append(choice)
            asked.append(mine)
        return choices, asked

    def _commit_choice(
        self,
        d: Defender,
        xd: Point,
        cands: list[Intruder],
        cid: int | None,
        plan: Engagement | None,
        outside: bool = False,
    ) -> None:
        if cid is None:
            it = None
        else:
            if plan is None:
                raise RuntimeError(f"strategy chose intruder {cid}, which is not capturable")
            it = next(c for c in cands if c.id == cid)
        if outside:
            self.apply(d, xd, it, plan, rearm=False)
        else:
            self.game.commit(d, xd, it, plan)

    def first_rule(self, d: Defender, xd: Point, cands: list[Intruder]) -> bool:
        """The paper's first-intruder rule (a team of one): engage the first intruder, if it can."""
        if not (self.first_rule_pending and cands):
            return False
        self.first_rule_pending = False
        first = min(cands, key=lambda it: it.id)
        plan = eng.first_intruder_engagement(first.pair_p[d.id], xd, first.pos(self.game.env.now))
        if plan is None:
            return False
        self.n_solves += 1
        self.game.commit(d, xd, first, at_defender_speed(plan, d.speed))
        return True

    # -- team epochs ----------------------------------------------------------------------------
    def request(self, d: Defender) -> None:
        """``d`` asks to decide: it joins the team epoch of this instant (scheduled once)."""
        self.requests.add(d.id)
        self.schedule_team_epoch()

    def schedule_team_epoch(self) -> None:
        """A team epoch at this instant (once), even if nobody asked: defenders without a target decide."""
        if not self.team_epoch_scheduled:
            self.team_epoch_scheduled = True
            self.game.env.process(self._team_epoch())

    def _team_epoch(self) -> Any:
        env = self.game.env
        # decisions that fall at the same instant are made together: wait until every other
        # event of this instant has run (each deferral queues behind the events scheduled so far)
        yield env.timeout(0.0)
        for _ in range(SAME_INSTANT_DEFERRALS):
            if env.peek() > env.now:
                break
            yield env.timeout(0.0)
        self.team_epoch_scheduled = False
        requests, self.requests = self.requests, set()
        if not self.outside:
            self._decide_team(requests)
            return
        pending = self._publish_team(requests)
        if pending is not None:
            self.pending = pending
            yield pending.answered

    def _free_defenders(self, requests: set[int]) -> list[Defender]:
        """Every defender that asked, and every one without a target, lowest id first (kept for `deciding`)."""
        free = [d for d in self.game.defenders if d.id in requests or d.mode in ("idle", "replan")]
        self._free_now = (self.game.env.now, frozenset(d.id for d in free))
        return free

    def _unclaimed_pool(self, free: list[Defender]) -> list[Intruder]:
        """The intruders in their radial run that no defender outside ``free`` engages or chases."""
        game = self.game
        now = game.env.now
        free_ids = {d.id for d in free}
        claimed = {o.target for o in game.defenders if o.id not in free_ids and o.mode in ("engage", "chase")}
        return [it for it in game.alive.values() if it.state == RADIAL and it.t_breach > now and it.id not in claimed]

    def _team_context(
        self, free: list[Defender], positions: dict[int, Point], pool: list[Intruder]
    ) -> tuple[TeamContext, dict[int, Intruder]]:
        game = self.game
        by_id = {it.id: it for it in pool}
        views = {d.id: self.views(positions[d.id], pool) for d in free}
        tctx = TeamContext(
            game.env.now,
            positions,
            {d.id: d.speed for d in free},
            views,
            lambda k, i: game.solve(by_id[i], game.defenders[k], positions[k]),
            announced=game.announced(),
        )
        return tctx, by_id

    def _apply_assignment(
        self,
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
                self._apply_team(d, positions[d.id], None, None, d.id in requests)
            else:
                self._apply_team(d, positions[d.id], by_id[cid], tctx.engagement(d.id, cid), True)

    def _decide_team(self, requests: set[int]) -> None:
        """One team epoch: every defender that asked, and every one without a target, is free."""
        game = self.game
        now = game.env.now
        free = self._free_defenders(requests)
        if not free:
            return
        if self.team_rule is None:
            # independent: each free defender applies the trial's strategy, lowest id first,
            # to the intruders no other defender is engaging (claims of this epoch included)
            for d in free:
                xd = d.pos(now)
                cands = self.candidates(d, now)
                if self._first_rule_team(d, xd, cands):
                    continue
                if not cands:
                    self._apply_team(d, xd, None, None, d.id in requests)
                    continue
                cid, plan = self.choose(now, d, xd, cands)
                if cid is None:
                    self._apply_team(d, xd, None, None, d.id in requests)
                    continue
                if plan is None:
                    raise RuntimeError(f"strategy chose intruder {cid}, which is not capturable")
                self._apply_team(d, xd, next(c for c in cands if c.id == cid), plan, True)
            return
        pool = self._unclaimed_pool(free)
        positions = {d.id: d.pos(now) for d in free}
        if len(free) == 1 and self._first_rule_team(free[0], positions[free[0].id], pool):
            return
        tctx, by_id = self._team_context(free, positions, pool)
        answer = check_assignment(tctx, self.team_rule.assign(tctx))
        self.n_solves += tctx.solves
        self._apply_assignment(free, requests, positions, answer, tctx, by_id)

    def _publish_team(self, requests: set[int]) -> PendingTeamDecision | None:
        """The outside variant of `_decide_team`: the epoch as one pending decision (None: decided here).

        Decided here without asking, as the engine's rules would: the paper's first-intruder rule
        (a team of one), and an epoch with no unclaimed intruder (every free defender's idle run).
        """
        game = self.game
        now = game.env.now
        free = self._free_defenders(requests)
        if not free:
            return None
        pool = self._unclaimed_pool(free)
        positions = {d.id: d.pos(now) for d in free}
        if len(free) == 1 and self._first_rule_team(free[0], positions[free[0].id], pool):
            return None
        tctx, by_id = self._team_context(free, positions, pool)
        if not pool:
            self._apply_assignment(free, requests, positions, {}, tctx, by_id)
            return None
        held = {d.id: d.target if d.mode in ("engage", "chase") else None for d in free}
        answered = simpy.Event(game.env)
        free_ids = [d.id for d in free]

        def busy() -> dict[int, int]:
            return {o.target: o.id for o in game.defenders if o.id not in free_ids and o.mode in ("engage", "chase")}

        def apply(answer: dict[int, int | None]) -> None:
            self.pending = None
            self._apply_assignment(free, requests, positions, answer, tctx, by_id)
            self.n_solves += tctx.solves
            answered._ok = True
            answered._value = None
            game.env.schedule(answered, URGENT)  # the epoch's process resumes before anything else

        return PendingTeamDecision(float(now), free_ids, tctx, held, self.team_rule, answered, busy, apply)

    def _first_rule_team(self, d: Defender, xd: Point, cands: list[Intruder]) -> bool:
        if not (self.first_rule_pending and cands):
            return False
        d.version += 1
        self.n_epochs += 1
        d.deciding = True
        try:
            done = self.first_rule(d, xd, cands)
        finally:
            d.deciding = False
        if done:
            self.game.rearm(d)
        else:
            d.version -= 1
            self.n_epochs -= 1
        return done

    def _apply_team(self, d: Defender, xd: Point, it: Intruder | None, plan: Engagement | None, asked: bool) -> None:
        """Commit a team epoch's decision for ``d`` (a defender that stays idle unasked keeps its run)."""
        if it is None and not asked and d.mode == "idle":
            self.game.stays_idle(d)
            return
        d.version += 1
        self.n_epochs += 1
        self.apply(d, xd, it, plan, rearm=True)
