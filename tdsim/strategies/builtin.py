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

from dataclasses import dataclass
from typing import ClassVar

from tdsim.engine.decisions import Candidate, DecisionContext
from tdsim.strategies.registry import register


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

    def rank(self, ids: list[int], radii: list[float], distances: list[float]) -> list[int]:
        """The candidates' indices by score, ties to the lower id (the engine's hook: no objects per epoch)."""
        w, u = self.weight, 1.0 - self.weight
        scores = [u * r + w * dist for r, dist in zip(radii, distances, strict=True)]
        return [k for _, _, k in sorted(zip(scores, ids, range(len(ids)), strict=True))]

    def choose(self, ctx: DecisionContext) -> int | None:
        cands = ctx.candidates
        for k in self.rank([c.id for c in cands], [c.radius for c in cands], [c.distance for c in cands]):
            if ctx.capturable(cands[k].id):
                return cands[k].id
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
