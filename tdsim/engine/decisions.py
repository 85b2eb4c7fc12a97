"""Decision epochs as the game shows them to a decider: candidates and a lazy engagement oracle.

A decider (a built-in strategy, a plug-in, or an outside agent) sees a `DecisionContext`:
the intruders in their radial run inside the TSR (`Candidate`) and ``engagement(id)``, the
planner's cached engagement (None: not capturable), so a ranking strategy pays only for the
solves it asks for. A `Strategy` is any object with a ``name`` and ``choose(ctx) -> id | None``.

A strategy that ranks the candidates and takes the first capturable one in that order may also
offer ``rank(ids, radii, distances)`` (`Ranking`): the engine then decides on those plain lists
without building a context at each epoch. ``rank`` must order exactly as ``choose`` chooses.

With a warning time w > 0 (``EngineOptions.warning_time``) the context also lists the arrivals
announced and not yet spawned (``announced``, `Announcement`): each arrival is announced w time
units before it spawns (at time 0 if it spawns before w).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import NamedTuple, Protocol, runtime_checkable

from tdsim.model.engagement import Engagement
from tdsim.model.geometry import Point


@dataclass(frozen=True, slots=True)
class Candidate:
    """An intruder the defender may pursue, as the defender sees it at the epoch."""

    id: int
    position: Point
    radius: float
    distance: float
    """distance to the defender"""
    in_contact: bool
    breach_time: float = math.nan
    """when its radial run would breach the target (NaN where the builder does not know it)"""


class Announcement(NamedTuple):
    """An arrival announced before it spawns (a long-range sensor's report)."""

    time: float
    """when it spawns"""
    angle: float
    """where: its angle on the spawn circle"""
    speed_ratio: float
    """its speed ratio nu (the game's, unless intruders differ)"""


class DecisionContext:
    """What a strategy sees at a decision epoch.

    ``announced``: the arrivals announced and not yet spawned at ``time``, sorted by spawn time
    (empty without a warning time)."""

    def __init__(
        self,
        time: float,
        defender: Point,
        candidates: Sequence[Candidate],
        solve: Callable[[int], Engagement | None],
        *,
        announced: Sequence[Announcement] = (),
    ) -> None:
        self.time = time
        self.defender = defender
        self.candidates = list(candidates)
        self.announced: tuple[Announcement, ...] = tuple(announced)
        self._solve = solve
        self._cache: dict[int, Engagement | None] = {}

    def engagement(self, intruder_id: int) -> Engagement | None:
        """The planner's engagement for this intruder (None: not capturable). Cached."""
        if intruder_id not in self._cache:
            self._cache[intruder_id] = self._solve(intruder_id)
        return self._cache[intruder_id]

    def capturable(self, intruder_id: int) -> bool:
        return self.engagement(intruder_id) is not None

    @property
    def solves(self) -> int:
        return len(self._cache)


@runtime_checkable
class Strategy(Protocol):
    @property
    def name(self) -> str: ...

    def choose(self, ctx: DecisionContext) -> int | None: ...


class Ranking(Protocol):
    """``rank(ids, radii, distances)``: the candidates' indices in the order a ranking strategy tries them.

    The lists hold each candidate's id, its distance to the centre and its distance to the
    defender, in the engine's candidate order; the engine takes the first capturable candidate
    in the returned order (none: no choice)."""

    def __call__(self, ids: list[int], radii: list[float], distances: list[float]) -> Sequence[int]: ...


class PendingDecision:
    """A decision epoch waiting for an outside decider (`tdsim.engine.driver`).

    ``context`` is what a strategy would see (candidates, cached engagements); answer with
    an intruder id among the capturable candidates, or None (the default idle run).
    """

    __slots__ = ("_apply", "answered", "context", "defender", "time")

    def __init__(
        self, defender: int, context: DecisionContext, apply: Callable[[int | None], None], answered: object
    ) -> None:
        self.defender = defender
        self.time = context.time
        self.context = context
        self._apply = apply
        self.answered = answered
        """The SimPy event the defender's process waits on; it fires once the answer is applied."""

    @property
    def candidates(self) -> list[Candidate]:
        return self.context.candidates

    def capturable(self) -> list[int]:
        """Ids of the candidates the planner can capture (solves each one, cached)."""
        return [c.id for c in self.context.candidates if self.context.capturable(c.id)]

    def answer(self, choice: int | None) -> None:
        if choice is not None:
            ids = {c.id for c in self.context.candidates}
            if choice not in ids:
                raise ValueError(f"choice={choice!r}: not a candidate at t={self.time!r} (candidates: {sorted(ids)})")
            if not self.context.capturable(choice):
                raise ValueError(f"choice={choice!r}: intruder {choice} is not capturable at t={self.time!r}")
        self._apply(choice)
