"""Declining: Earliest Breach that refuses captures ending too late.

A capture that ends late keeps the defender far out in the TSR while later arrivals pass; a
defender may do better to let such an intruder breach and wait for the next one. `Declining`
ranks the candidates as Earliest Breach does (closest to the target first, ties to the lower id)
and engages the first capturable one whose capture ends within ``decline_threshold`` time units
of the decision (``Engagement.capture_time = tau + capture_duration``); if none does, it engages
nobody (the idle run). With an infinite threshold it is Earliest Breach, choice for choice.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

from tdsim.engine.decisions import DecisionContext
from tdsim.strategies.registry import register


@register("declining")
@dataclass(frozen=True, slots=True)
class Declining:
    """Earliest Breach restricted to captures that end within ``decline_threshold`` of now."""

    decline_threshold: float = math.inf
    name: str = "declining"
    pure: ClassVar[bool] = True

    def __post_init__(self) -> None:
        t = self.decline_threshold
        if isinstance(t, bool) or not isinstance(t, (int, float)) or math.isnan(t) or t <= 0:
            raise ValueError(f"decline_threshold={t!r}: must be a number > 0 (inf: never decline)")

    def choose(self, ctx: DecisionContext) -> int | None:
        for c in sorted(ctx.candidates, key=lambda c: (c.radius, c.id)):
            e = ctx.engagement(c.id)
            if e is not None and e.capture_time <= self.decline_threshold:
                return c.id
        return None
