"""Heterogeneous intruders: each arrival draws its own speed ratio and sensing radius (pure).

A capability is a number, a finite choice (values with probabilities) or a uniform interval.
`HeterogeneousArrivals` wraps an arrival process: it draws the base schedule first, then every
arrival's speed ratio, then every sensing radius, all from the trial's own stream, so the arrival
times and angles of a scenario do not change when capabilities are added (paired comparisons
stay paired). A fixed number draws nothing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from tdsim.model.arrivals import Arrival, ArrivalProcess


@dataclass(frozen=True, slots=True)
class Fixed:
    value: float

    def draw(self, rng: np.random.Generator, n: int) -> list[float]:
        return [float(self.value)] * n

    def extremes(self) -> tuple[float, ...]:
        return (float(self.value),)


@dataclass(frozen=True, slots=True)
class Choice:
    """One of ``values`` with probabilities ``p`` (summing to 1)."""

    values: tuple[float, ...]
    p: tuple[float, ...]

    def __post_init__(self) -> None:
        if not self.values or len(self.values) != len(self.p):
            raise ValueError(f"p: {len(self.p)} probabilities for {len(self.values)} values: give one per value")
        if any(not (math.isfinite(q) and q >= 0) for q in self.p):
            raise ValueError(f"p={list(self.p)!r}: probabilities must be finite and >= 0")
        if abs(sum(self.p) - 1.0) > 1e-9:
            raise ValueError(f"p={list(self.p)!r}: probabilities must sum to 1 (they sum to {sum(self.p)!r})")

    def draw(self, rng: np.random.Generator, n: int) -> list[float]:
        idx = rng.choice(len(self.values), size=n, p=np.asarray(self.p) / sum(self.p))
        return [float(self.values[k]) for k in idx]

    def extremes(self) -> tuple[float, ...]:
        return tuple(float(v) for v, q in zip(self.values, self.p, strict=True) if q > 0)


@dataclass(frozen=True, slots=True)
class Uniform:
    low: float
    high: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.low) and math.isfinite(self.high) and self.low <= self.high):
            raise ValueError(f"low={self.low!r}, high={self.high!r}: must be finite with low <= high")

    def draw(self, rng: np.random.Generator, n: int) -> list[float]:
        return [float(v) for v in rng.uniform(self.low, self.high, size=n)]

    def extremes(self) -> tuple[float, ...]:
        return (float(self.low), float(self.high))


Capability = Fixed | Choice | Uniform


@dataclass(frozen=True, slots=True)
class HeterogeneousArrivals:
    """``base``'s arrivals, each with its own speed ratio and sensing radius (None: the game's)."""

    base: ArrivalProcess
    speed_ratio: Capability | None = None
    sensing_radius: Capability | None = None

    def schedule(self, horizon: float, rng: np.random.Generator) -> list[Arrival]:
        arrs = self.base.schedule(horizon, rng)
        n = len(arrs)
        nus = self.speed_ratio.draw(rng, n) if self.speed_ratio is not None else [None] * n
        radii = self.sensing_radius.draw(rng, n) if self.sensing_radius is not None else [None] * n
        return [replace(a, speed_ratio=v, sensing_radius=r) for a, v, r in zip(arrs, nus, radii, strict=True)]

    def types(self, speed_ratio: float, sensing_radius: float) -> list[tuple[float, float]]:
        """The (speed_ratio, sensing_radius) corners Assumption (2) must hold at (it is monotone in both)."""
        nus = self.speed_ratio.extremes() if self.speed_ratio is not None else (speed_ratio,)
        radii = self.sensing_radius.extremes() if self.sensing_radius is not None else (sensing_radius,)
        return [(v, r) for v in nus for r in radii]
