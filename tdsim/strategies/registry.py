"""Strategies by name: the registry scenario files pick from, and dotted-path plug-ins.

A user strategy is named by dotted path ``package.module:Class`` and constructed with the
scenario's ``weight`` if its constructor takes one.
"""

from __future__ import annotations

import importlib
import inspect
import math
from collections.abc import Callable
from typing import Any

from tdsim.engine.decisions import Strategy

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
