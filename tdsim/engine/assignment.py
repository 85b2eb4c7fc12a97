"""Team decision epochs: which free defender engages which intruder.

At a team epoch the free defenders (those that asked to decide, and every defender without a
target) are matched to capturable intruders that no other defender is engaging or chasing.
A `TeamStrategy` sees a `TeamContext` (each free defender's position, speed and candidates, and
``engagement(defender, intruder)``, the planner's cached plan for that pair in real time) and
returns ``{defender: intruder or None}``. `OptimalAssignment` is the built-in ``optimal`` rule;
``independent`` (each free defender applies the single-defender strategy, lowest id first) is
played by the game itself, because it is the trial's strategy that decides there.
`PendingTeamDecision` is a team epoch published for an outside decider.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any, Protocol, runtime_checkable

import numpy as np
from scipy.optimize import linear_sum_assignment

from tdsim.engine.decisions import Announcement, Candidate, DecisionContext, Strategy
from tdsim.model.engagement import Engagement
from tdsim.model.geometry import Point


class TeamContext:
    """What a team strategy sees at a team decision epoch."""

    def __init__(
        self,
        time: float,
        positions: Mapping[int, Point],
        speeds: Mapping[int, float],
        candidates: Mapping[int, Sequence[Candidate]],
        solve: Callable[[int, int], Engagement | None],
        *,
        announced: Sequence[Announcement] = (),
    ) -> None:
        self.time = time
        self.announced: tuple[Announcement, ...] = tuple(announced)
        """The arrivals announced and not yet spawned, by spawn time (`DecisionContext.announced`)."""
        self.free = sorted(positions)
        """The free defenders' ids, lowest first."""
        self.positions = dict(positions)
        self.speeds = dict(speeds)
        self.candidates = {k: list(v) for k, v in candidates.items()}
        """Per free defender: the unclaimed intruders in their radial run inside the TSR."""
        self._solve = solve
        self._cache: dict[tuple[int, int], Engagement | None] = {}

    def engagement(self, defender: int, intruder: int) -> Engagement | None:
        """The planner's engagement of this pair, in real time (None: not capturable). Cached."""
        key = (defender, intruder)
        if key not in self._cache:
            self._cache[key] = self._solve(defender, intruder)
        return self._cache[key]

    @property
    def solves(self) -> int:
        return len(self._cache)


@runtime_checkable
class TeamStrategy(Protocol):
    @property
    def name(self) -> str: ...

    def assign(self, ctx: TeamContext) -> Mapping[int, int | None]: ...


def check_assignment(ctx: TeamContext, answer: Mapping[int, int | None]) -> dict[int, int | None]:
    """The answer as {free defender: intruder or None}; refuses what the game cannot play."""
    out: dict[int, int | None] = dict.fromkeys(ctx.free)
    taken: dict[int, int] = {}
    for d, i in answer.items():
        if d not in out:
            raise ValueError(f"assignment: defender {d!r} is not free at t={ctx.time!r} (free: {ctx.free})")
        if i is None:
            continue
        if i not in {c.id for c in ctx.candidates[d]}:
            raise ValueError(f"assignment: intruder {i!r} is not a candidate of defender {d} at t={ctx.time!r}")
        if i in taken:
            raise ValueError(f"assignment: intruder {i} given to defenders {taken[i]} and {d}: one defender each")
        if ctx.engagement(d, i) is None:
            raise ValueError(f"assignment: intruder {i} is not capturable by defender {d} at t={ctx.time!r}")
        taken[i] = d
        out[d] = i
    return out


class OptimalAssignment:
    """Engage as many intruders as possible; among those matchings, the smallest total capture time.

    A linear assignment over free defenders x (candidates + one dummy column per defender):
    a capturable pair costs its capture time (plan delay + chase), a pair that is not capturable
    and every dummy cost ``big``, larger than the sum of all capture times in the matrix, so a
    matching with one more engaged intruder always costs less. Finite costs only.
    """

    name = "optimal"
    pure = True

    def assign(self, ctx: TeamContext) -> dict[int, int | None]:
        free = ctx.free
        cols = sorted({c.id for d in free for c in ctx.candidates[d]})
        if not cols:
            return dict.fromkeys(free)
        col_of = {i: k for k, i in enumerate(cols)}
        times = np.full((len(free), len(cols)), math.nan)
        for r, d in enumerate(free):
            for c in ctx.candidates[d]:
                plan = ctx.engagement(d, c.id)
                if plan is not None:
                    times[r, col_of[c.id]] = plan.capture_time
        finite = times[np.isfinite(times)]
        if finite.size == 0:
            return dict.fromkeys(free)
        big = 2.0 * (1.0 + float(np.sum(finite)))
        cost = np.full((len(free), len(cols) + len(free)), big)
        cost[:, : len(cols)] = np.where(np.isfinite(times), times, big)
        rows, picked = linear_sum_assignment(cost)
        out: dict[int, int | None] = dict.fromkeys(free)
        for r, k in zip(rows.tolist(), picked.tolist(), strict=True):
            if k < len(cols) and math.isfinite(times[r, k]):
                out[free[r]] = cols[k]
        return out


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

    __slots__ = ("_apply", "_busy", "_open", "_rule", "answered", "context", "free", "held", "time")

    def __init__(
        self,
        time: float,
        free: list[int],
        context: TeamContext,
        held: dict[int, int | None],
        rule: TeamStrategy | None,
        answered: object,
        busy: Callable[[], dict[int, int]],
        apply: Callable[[dict[int, int | None]], None],
    ) -> None:
        self.time = time
        self.free = free
        self.context = context
        self.held = held
        """Per free defender: the target it was engaging or chasing when the epoch began (else None)."""
        self._rule = rule
        self.answered = answered
        """The SimPy event the epoch's process waits on; it fires once the answer is applied."""
        self._busy = busy
        self._apply = apply
        self._open = True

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
            self.time,
            self.context.positions[defender],
            cands,
            lambda i: self.engagement(defender, i),
            announced=self.context.announced,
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
        if not self._open:
            raise RuntimeError(f"the team decision at t={self.time!r} was already answered")
        busy = self._busy()
        for d, i in choices.items():
            if i is not None and d in self.free and i in busy:
                raise ValueError(
                    f"answer: defender {d} chose intruder {i}, which defender {busy[i]} engages at t={self.time!r}: "
                    "a defender never engages an intruder another defender engages"
                )
        answer = check_assignment(self.context, _plain(choices))
        self._open = False
        self._apply(answer)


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
