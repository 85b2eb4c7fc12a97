"""Linear target scoring: the policy family trained in the environment, as a strategy.

Each capturable shown candidate (the K closest to the target centre, `slot_features.ordered`)
gets the score ``w . f`` over `SCORED_FEATURES` (radius, distance to the defender, tau, time to
capture, time to breach, in contact), each feature divided by its upper observation bound
(``scale``; the lower bounds are 0) after the environment's clamping of rounding at a bound. The
defender pursues the best (ties: the closest slot, i.e. the lower slot index) if its score is at
least ``threshold``, and otherwise idles; with no capturable shown candidate it idles. This is,
choice for choice, what `tdsim.studies.learned.linear_policy` plays in `TargetDefenseEnv` with
the same weights: both call `best_slot` on the same features.

Earliest Breach is ``w = (-1, 0, 0, 0, 0, 0)`` with a threshold below every score, Nearest Agent
``w = (0, -1, 0, ...)``. Trained weights are package data (``learned_weights.json``, written by
``examples/train_linear_cem.py --out``): `trained_policy` reads them.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from importlib import resources
from typing import Any, ClassVar

from tdsim.engine.decisions import DecisionContext
from tdsim.model.params import GameParams
from tdsim.strategies.slot_features import SLOT_FEATURES, clamp_near, ordered, slot_bounds, slot_values

SCORED_FEATURES = ("radius", "distance", "tau", "time_to_capture", "time_to_breach", "in_contact")
SCORED_COLUMNS = tuple(SLOT_FEATURES.index(f) for f in SCORED_FEATURES)
"""Where each scored feature sits in a slot of the observation."""
EARLIEST_BREACH_WEIGHTS = (-1.0, 0.0, 0.0, 0.0, 0.0, 0.0)
NEVER_IDLE = -10.0
"""A threshold below every score of weights with |w_j| <= 1 (the features lie in [0, 1]): never idle."""
WEIGHTS_FILE = "learned_weights.json"


def feature_scale(params: GameParams) -> tuple[float, ...]:
    """The upper observation bound of each of `SCORED_FEATURES` (their lower bounds are 0)."""
    low, high = slot_bounds(params)
    if any(low[j] != 0.0 for j in SCORED_COLUMNS):
        raise ValueError("feature_scale: a scored feature has a nonzero lower bound; the scale would not be its bound")
    return tuple(high[j] for j in SCORED_COLUMNS)


def score(features: Sequence[float], weights: Sequence[float]) -> float:
    """``w . f`` summed left to right (one order, so the environment and the strategy agree to the bit)."""
    total = 0.0
    for w, f in zip(weights, features, strict=True):
        total += w * f
    return total


def best_slot(rows: Sequence[Sequence[float] | None], weights: Sequence[float], threshold: float) -> int | None:
    """The slot to pursue: the highest score among the capturable slots (``rows[k]`` None: not
    capturable), the lowest index on ties; None (idle) when none is capturable or the best
    score is below ``threshold``."""
    best: tuple[float, int] | None = None
    for k, row in enumerate(rows):
        if row is None:
            continue
        s = score(row, weights)
        if best is None or s > best[0]:
            best = (s, k)
    if best is None or not best[0] >= threshold:
        return None
    return best[1]


def normalised(values: Sequence[float], scale: Sequence[float]) -> list[float]:
    """The scored features of one slot's `SLOT_FEATURES` values, each divided by its scale."""
    return [values[j] / s for j, s in zip(SCORED_COLUMNS, scale, strict=True)]


@dataclass(frozen=True, slots=True)
class LinearScore:
    """Pursue the capturable shown candidate with the highest ``weights . features / scale``;
    idle below ``threshold`` (module docstring)."""

    weights: tuple[float, ...]
    threshold: float
    scale: tuple[float, ...]
    max_candidates: int = 10
    """how many candidates are shown (the environment's K); farther ones are never chosen"""
    name: str = "linear_score"
    pure: ClassVar[bool] = True

    def __post_init__(self) -> None:
        n = len(SCORED_FEATURES)
        for field, value in (("weights", self.weights), ("scale", self.scale)):
            if len(value) != n or not all(isinstance(v, (int, float)) and math.isfinite(v) for v in value):
                raise ValueError(f"{field}={value!r}: must be {n} finite numbers, one per {SCORED_FEATURES}")
        if not all(s > 0 for s in self.scale):
            raise ValueError(f"scale={self.scale!r}: every entry must be > 0")
        if (
            isinstance(self.threshold, bool)
            or not isinstance(self.threshold, (int, float))
            or math.isnan(self.threshold)
        ):
            raise ValueError(f"threshold={self.threshold!r}: must be a number (-inf: never idle)")
        if isinstance(self.max_candidates, bool) or not isinstance(self.max_candidates, int) or self.max_candidates < 1:
            raise ValueError(f"max_candidates={self.max_candidates!r}: must be an integer >= 1")
        object.__setattr__(self, "weights", tuple(float(w) for w in self.weights))
        object.__setattr__(self, "scale", tuple(float(s) for s in self.scale))

    def choose(self, ctx: DecisionContext) -> int | None:
        slots = ordered(ctx.candidates, self.max_candidates)
        rows: list[list[float] | None] = []
        for c in slots:
            e = ctx.engagement(c.id)
            if e is None:
                rows.append(None)
                continue
            if math.isnan(c.breach_time):
                raise ValueError(
                    f"LinearScore: candidate {c.id} at t={ctx.time!r} has no breach_time (the builder of its "
                    "Candidate must give it: time_to_breach is a scored feature)"
                )
            values = slot_values(c, e, c.breach_time - ctx.time)
            clamped = [clamp_near(values[j], 0.0, s) for j, s in zip(SCORED_COLUMNS, self.scale, strict=True)]
            rows.append([v / s for v, s in zip(clamped, self.scale, strict=True)])
        k = best_slot(rows, self.weights, self.threshold)
        return None if k is None else slots[k].id


def load_weights() -> dict[str, Any]:
    """The package's trained weights file (`WEIGHTS_FILE`), parsed."""
    text = resources.files("tdsim.strategies").joinpath(WEIGHTS_FILE).read_text()
    data: dict[str, Any] = json.loads(text)
    return data


def trained_entry(game: str, period: float, data: dict[str, Any] | None = None) -> dict[str, Any] | None:
    """The trained entry for ``game`` (a key of the file's ``games``) at ``period``, or None."""
    data = load_weights() if data is None else data
    if game not in data["games"]:
        raise ValueError(f"game={game!r}: not in {WEIGHTS_FILE} (has: {', '.join(sorted(data['games']))})")
    periods: dict[str, Any] = data["games"][game]["periods"]
    for key, entry in periods.items():
        if float(key) == float(period):
            return dict(entry)
    return None


def trained_policy(game: str, period: float, params: GameParams, data: dict[str, Any] | None = None) -> LinearScore:
    """`LinearScore` with the weights trained for ``game`` at ``period``; Earliest Breach's weights
    (``name`` ``linear_score_untrained``) where none were trained."""
    data = load_weights() if data is None else data
    entry = trained_entry(game, period, data)
    k = int(data["max_candidates"])
    if entry is None:
        return LinearScore(EARLIEST_BREACH_WEIGHTS, NEVER_IDLE, feature_scale(params), k, "linear_score_untrained")
    return LinearScore(tuple(entry["weights"]), float(entry["threshold"]), feature_scale(params), k)
