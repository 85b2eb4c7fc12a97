"""The environments' argument checks: every bad argument is a ValueError or TypeError naming it.

Integers may be Python or NumPy integers (what a Gymnasium space samples); booleans are not
integers here (``trial=True`` is a mistake, not trial 1). Seeds are in [0, 2^63), as in a
scenario's ``run.seed``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

MAX_CANDIDATES = 1024
"""Largest ``max_candidates``: each slot is a row of the observation (10^6 slots once asked for
observations of ten million floats)."""

MAX_SEED = 2**63
"""Seeds (and trial numbers) are in [0, 2^63): `tdsim run` stores them in int64 columns."""


def integer(value: Any, name: str, low: int, high: int) -> int:
    """``value`` as a Python int: TypeError unless it is an integer (Python or NumPy, not a boolean),
    ValueError unless ``low <= value < high``."""
    top = "< 2^63" if high == MAX_SEED else f"<= {high - 1}"
    rule = f"must be an integer with {low} <= {name} {top}"
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name}={value!r}: {rule} (got {type(value).__name__})")
    v = int(value)
    if not low <= v < high:
        raise ValueError(f"{name}={value!r}: {rule}")
    return v


def seed_of(seed: Any) -> int | None:
    """A reset's seed: None, or an integer in [0, 2^63)."""
    return None if seed is None else integer(seed, "seed", 0, MAX_SEED)


def options_of(options: Any) -> dict[str, Any]:
    """A reset's options: None or a mapping."""
    if options is None:
        return {}
    if not hasattr(options, "keys"):
        raise TypeError(f"options={options!r}: must be a mapping such as {{'trial': 3}}, or None")
    return dict(options)


def trial_of(trial: Any) -> int:
    """``options["trial"]``: an integer in [0, 2^63)."""
    return integer(trial, "options['trial']", 0, MAX_SEED)


def max_candidates_of(k: Any) -> int:
    return integer(k, "max_candidates", 1, MAX_CANDIDATES + 1)


def action_index(action: Any, name: str, top: int) -> int | None:
    """An action as an int in [0, top], or None when it is not one (a NumPy 0-d array counts;
    booleans, non-integral and non-finite numbers do not)."""
    if isinstance(action, np.ndarray) and action.shape == ():
        action = action.item()
    if isinstance(action, (bool, np.bool_)):
        return None
    if isinstance(action, (float, np.floating)):
        if not math.isfinite(action) or not float(action).is_integer():
            return None
    elif not isinstance(action, (int, np.integer)):
        return None
    k = int(action)
    return k if 0 <= k <= top else None
