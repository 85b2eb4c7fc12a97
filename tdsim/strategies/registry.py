"""Strategies by name: the registry scenario files pick from, and dotted-path plug-ins.

A user strategy is named by dotted path ``package.module:Class`` and constructed with the
scenario's ``weight`` if its constructor takes one. Importing the module runs its code, like
any Python import; after the import nothing is called unless the target is a class with a
``choose`` method, or a plain function whose return annotation is such a class
(`check_plugin`): ``sys:exit`` or ``code:interact`` are refused without being called.
"""

from __future__ import annotations

import hashlib
import importlib
import inspect
import math
import typing
from collections.abc import Callable
from pathlib import Path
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


def _import_target(name: str) -> Any:
    mod_name, _, attr = name.partition(":")
    try:
        return getattr(importlib.import_module(mod_name), attr)
    except (ImportError, AttributeError) as exc:
        raise ValueError(f"strategy={name!r}: cannot import {attr!r} from {mod_name!r} ({exc})") from exc
    except Exception as exc:  # the plug-in's module failed while it was imported
        raise ValueError(f"strategy={name!r}: importing {mod_name!r} failed ({type(exc).__name__}: {exc})") from exc


def _is_strategy_class(cls: Any) -> bool:
    return inspect.isclass(cls) and callable(getattr(cls, "choose", None))


def check_plugin(name: str, obj: Any) -> None:
    """Raise ValueError unless ``obj`` is a strategy class or a factory function annotated to
    return one; nothing of ``obj`` is called."""
    if inspect.isclass(obj):
        if not _is_strategy_class(obj):
            raise ValueError(
                f"strategy={name!r}: object has no choose(ctx) method (class {obj.__name__}; nothing was called)"
            )
        return
    if inspect.isfunction(obj):
        try:
            returns = typing.get_type_hints(obj).get("return")
        except Exception:  # unresolvable annotations: treat as missing
            returns = None
        if not _is_strategy_class(returns):
            raise ValueError(
                f"strategy={name!r}: a factory function must be annotated to return a strategy class "
                f"(a class with a choose(ctx) method), got return annotation {returns!r}; nothing was called"
            )
        return
    raise ValueError(
        f"strategy={name!r}: names a {type(obj).__name__}, not a class or factory function; nothing was called"
    )


def plugin_fingerprint(name: str) -> str:
    """sha256 of the source file of the module a dotted-path strategy lives in (imports it)."""
    mod_name = name.partition(":")[0]
    module = importlib.import_module(mod_name)
    src = getattr(module, "__file__", None)
    if not src or not Path(src).is_file():
        return "no-source"
    return hashlib.sha256(Path(src).read_bytes()).hexdigest()


def _factory(name: str) -> Callable[..., Any]:
    if ":" in name:
        obj = _import_target(name)
        check_plugin(name, obj)
        factory: Callable[..., Any] = obj
    elif name in _REGISTRY:
        factory = _REGISTRY[name]
    else:
        raise ValueError(
            f"strategy={name!r}: unknown; registered: {', '.join(registered())} "
            "(or give a dotted path package.module:Class)"
        )
    return factory


def factory_takes(name: str, argument: str) -> bool:
    """Whether the strategy's constructor (registered name or dotted path) takes ``argument``."""
    try:
        return argument in inspect.signature(_factory(name)).parameters
    except (TypeError, ValueError):
        return False


def make_strategy(name: str, weight: float | None = None, **options: float) -> Strategy:
    """A strategy by registered name or ``package.module:Class`` dotted path.

    ``options``: further constructor arguments (e.g. ``decline_threshold``); each must be a
    parameter of the constructor.
    """
    factory = _factory(name)
    if not callable(factory):
        raise ValueError(f"strategy={name!r}: names a {type(factory).__name__}, not a class or factory")
    try:
        takes_weight = "weight" in inspect.signature(factory).parameters
    except (TypeError, ValueError):
        takes_weight = False
    if weight is not None and not takes_weight:
        raise ValueError(f"strategy={name!r}: takes no weight (got weight={weight!r})")
    for key, value in options.items():
        if not factory_takes(name, key):
            raise ValueError(f"strategy={name!r}: takes no {key} (got {key}={value!r})")
    kwargs: dict[str, Any] = dict(options)
    if takes_weight and weight is not None:
        kwargs["weight"] = weight
    try:
        strat = factory(**kwargs)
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
