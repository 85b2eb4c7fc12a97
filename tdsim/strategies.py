"""Defender strategies: which capturable intruder to pursue (Algorithm 2).

A strategy is a small object with one method, ``choose(ctx)``, returning the id
of the intruder to engage or None. The context offers the candidates (intruders
in their radial run inside the TSR) and a lazy, cached capturability oracle, so
a ranking strategy only pays for the engagement solves it needs.

Strategies are registered by name (``@register("name")``) so that scenario
files can pick them; a user strategy is named by dotted path
``package.module:Class`` and constructed with the scenario's ``weight`` if its
constructor takes one.

Weights: the paper's figures and section VI use w = 0 for Earliest Breach and
w = 1 for Nearest Agent, while line 6 of Algorithm 2,
``w |x_A| + (1-w) |x_A - x_D|``, would make w = 1 rank by distance to the
target (Earliest Breach). tdsim follows the figures: the score is
``(1 - w) |x_A| + w |x_A - x_D|``, so a weight means what it means in the
paper's plots.

A strategy whose choice is a function of the decision context alone (no state, no
randomness) may declare ``pure = True``: then trials that differ only in such strategies
can share one game until their choices differ (`tdsim.engine.run_lockstep`).
"""

from __future__ import annotations

import importlib
import inspect
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar, Protocol, runtime_checkable

from tdsim.engagement import Engagement
from tdsim.geometry import Point


@dataclass(frozen=True, slots=True)
class Candidate:
    """An intruder the defender may pursue, as the defender sees it at the epoch."""

    id: int
    position: Point
    radius: float
    distance: float
    """distance to the defender"""
    in_contact: bool


class DecisionContext:
    """What a strategy sees at a decision epoch."""

    def __init__(
        self,
        time: float,
        defender: Point,
        candidates: Sequence[Candidate],
        solve: Callable[[int], Engagement | None],
    ) -> None:
        self.time = time
        self.defender = defender
        self.candidates = list(candidates)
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


_REGISTRY: dict[str, Callable[..., Strategy]] = {}


def register(name: str) -> Callable[[Callable[..., Strategy]], Callable[..., Strategy]]:
    """Class/factory decorator: make a strategy available to scenarios under ``name``."""

    def deco(factory: Callable[..., Strategy]) -> Callable[..., Strategy]:
        if name in _REGISTRY:
            raise ValueError(f"strategy {name!r} is already registered")
        _REGISTRY[name] = factory
        return factory

    return deco


def registered() -> list[str]:
    return sorted(_REGISTRY)


@register("weighted_distance")
@dataclass(frozen=True, slots=True)
class WeightedDistance:
    """Pursue the capturable intruder with the lowest (1-w)|x_A| + w|x_A - x_D|.

    w = 0: Earliest Breach (closest to the target); w = 1: Nearest Agent.
    Ties go to the lower intruder id.
    """

    weight: float = 0.5
    name: str = "weighted_distance"
    pure: ClassVar[bool] = True

    def __post_init__(self) -> None:
        if not (isinstance(self.weight, (int, float)) and 0.0 <= self.weight <= 1.0):
            raise ValueError(f"weight={self.weight!r}: must be a number in [0, 1]")

    def score(self, c: Candidate) -> float:
        return (1.0 - self.weight) * c.radius + self.weight * c.distance

    def choose(self, ctx: DecisionContext) -> int | None:
        for c in sorted(ctx.candidates, key=lambda c: (self.score(c), c.id)):
            if ctx.capturable(c.id):
                return c.id
        return None


@register("nearest_agent")
def nearest_agent(weight: float | None = None) -> WeightedDistance:
    """Nearest Agent (w = 1)."""
    if weight not in (None, 1, 1.0):
        raise ValueError(f"weight={weight!r}: nearest_agent is weighted_distance with weight 1")
    return WeightedDistance(1.0, name="nearest_agent")


@register("earliest_breach")
def earliest_breach(weight: float | None = None) -> WeightedDistance:
    """Earliest Breach (w = 0)."""
    if weight not in (None, 0, 0.0):
        raise ValueError(f"weight={weight!r}: earliest_breach is weighted_distance with weight 0")
    return WeightedDistance(0.0, name="earliest_breach")


@register("earliest_engagement")
@dataclass(frozen=True, slots=True)
class EarliestEngagement:
    """Pursue the capturable intruder whose engagement starts first (solves every candidate)."""

    name: str = "earliest_engagement"
    pure: ClassVar[bool] = True

    def choose(self, ctx: DecisionContext) -> int | None:
        best: tuple[float, int] | None = None
        for c in ctx.candidates:
            e = ctx.engagement(c.id)
            if e is not None and (best is None or (e.tau, c.id) < best):
                best = (e.tau, c.id)
        return None if best is None else best[1]


def make_strategy(name: str, weight: float | None = None) -> Strategy:
    """A strategy by registered name or ``package.module:Class`` dotted path."""
    if ":" in name:
        mod_name, _, attr = name.partition(":")
        try:
            obj: Any = getattr(importlib.import_module(mod_name), attr)
        except (ImportError, AttributeError) as exc:
            raise ValueError(f"strategy={name!r}: cannot import {attr!r} from {mod_name!r} ({exc})") from exc
        factory: Callable[..., Any] = obj
    elif name in _REGISTRY:
        factory = _REGISTRY[name]
    else:
        raise ValueError(
            f"strategy={name!r}: unknown; registered: {', '.join(registered())} "
            "(or give a dotted path package.module:Class)"
        )
    if not callable(factory):
        raise ValueError(f"strategy={name!r}: names a {type(factory).__name__}, not a class or factory")
    try:
        takes_weight = "weight" in inspect.signature(factory).parameters
    except (TypeError, ValueError):
        takes_weight = False
    if weight is not None and not takes_weight:
        raise ValueError(f"strategy={name!r}: takes no weight (got weight={weight!r})")
    try:
        strat = factory(weight=weight) if (takes_weight and weight is not None) else factory()
    except TypeError as exc:
        raise ValueError(f"strategy={name!r}: cannot be constructed ({exc})") from exc
    if not callable(getattr(strat, "choose", None)):
        raise ValueError(f"strategy={name!r}: object has no choose(ctx) method")
    if not hasattr(strat, "name"):
        raise ValueError(f"strategy={name!r}: object has no name attribute")
    return strat


def strategy_weight(strat: Strategy) -> float:
    """The strategy's weight for records (NaN when it has none)."""
    w = getattr(strat, "weight", None)
    return float(w) if isinstance(w, (int, float)) else math.nan
