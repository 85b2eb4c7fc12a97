"""User strategies loaded by dotted path (``tests.support.strategy_plugin:Class``) in the test-suite."""

from __future__ import annotations

from tdsim.strategies import DecisionContext, WeightedDistance


class LowestId:
    """Pursue the capturable candidate with the lowest id (no weight)."""

    name = "lowest_id"

    def choose(self, ctx: DecisionContext) -> int | None:
        for c in sorted(ctx.candidates, key=lambda c: c.id):
            if ctx.capturable(c.id):
                return c.id
        return None


class Weighted:
    """A user strategy that takes the scenario's weight."""

    def __init__(self, weight: float = 0.25) -> None:
        self.weight = weight
        self.name = "plugin_weighted"
        self._inner = WeightedDistance(weight)

    def choose(self, ctx: DecisionContext) -> int | None:
        return self._inner.choose(ctx)


def lowest_id_factory() -> LowestId:
    return LowestId()


class NoChoose:
    name = "no_choose"


class NoName:
    def choose(self, ctx: DecisionContext) -> int | None:
        return None


NOT_A_STRATEGY = 42


CALLS: list[str] = []
"""Names of the functions below that were called (a refused plug-in must not be)."""


def unannotated_factory():  # type: ignore[no-untyped-def]
    """A factory without a return annotation: refused before it is called."""
    CALLS.append("unannotated_factory")
    return LowestId()
