"""Team strategies: who engages whom at a team decision epoch, by name or dotted path.

Built-in rules: ``independent`` (each free defender applies the single-defender strategy, lowest
id first) and ``optimal`` (`tdsim.engine.assignment.OptimalAssignment`). A plug-in is any class
named ``package.module:Class`` whose instances have a ``name`` and
``assign(ctx: TeamContext) -> {defender id: intruder id or None}``; ``ctx.free``,
``ctx.candidates[defender]`` and ``ctx.engagement(defender, intruder)`` are what it sees. The game
refuses an answer that gives one intruder to two defenders or a pair that is not capturable.
"""

from __future__ import annotations

import importlib
from typing import Any

from tdsim.engine.assignment import OptimalAssignment, TeamContext, TeamStrategy

__all__ = ["OptimalAssignment", "TeamContext", "TeamStrategy", "make_team_strategy"]


def make_team_strategy(name: str) -> str | TeamStrategy:
    """'independent' and 'optimal' as they are (the engine plays them); a dotted path constructed."""
    if name in ("independent", "optimal"):
        return name
    if ":" not in name:
        raise ValueError(f"team.assignment={name!r}: must be independent, optimal or package.module:Class")
    mod_name, _, attr = name.partition(":")
    try:
        factory: Any = getattr(importlib.import_module(mod_name), attr)
    except (ImportError, AttributeError) as exc:
        raise ValueError(f"team.assignment={name!r}: cannot import {attr!r} from {mod_name!r} ({exc})") from exc
    try:
        obj = factory()
    except TypeError as exc:
        raise ValueError(f"team.assignment={name!r}: cannot be constructed ({exc})") from exc
    if not callable(getattr(obj, "assign", None)) or not hasattr(obj, "name"):
        raise ValueError(f"team.assignment={name!r}: a team strategy needs a name and an assign(ctx) method")
    strategy: TeamStrategy = obj
    return strategy
