"""Team decision epochs: which free defender engages which intruder.

At a team epoch the free defenders (those that asked to decide, and every defender without a
target) are matched to capturable intruders that no other defender is engaging or chasing.
A `TeamStrategy` sees a `TeamContext` (each free defender's position, speed and candidates, and
``engagement(defender, intruder)``, the planner's cached plan for that pair in real time) and
returns ``{defender: intruder or None}``. `OptimalAssignment` is the built-in ``optimal`` rule;
``independent`` (each free defender applies the single-defender strategy, lowest id first) is
played by the game itself, because it is the trial's strategy that decides there.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import Protocol, runtime_checkable

import numpy as np
from scipy.optimize import linear_sum_assignment

from tdsim.engine.decisions import Candidate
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
    ) -> None:
        self.time = time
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
