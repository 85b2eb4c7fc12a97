"""Arrival processes: when and where intruders appear on the spawn circle.

An arrival process turns a horizon and a `numpy.random.Generator` into a
finite, time-ordered schedule, drawn up front. Periodic arrivals (Algorithm 1)
are the paper's; Poisson and batch arrivals and non-uniform angles are the
extensions its conclusion names. Every arrival may carry its own speed ratio
and sensing radius (heterogeneous intruders); None means the game's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar, Protocol, runtime_checkable

import numpy as np


@dataclass(frozen=True, slots=True)
class Arrival:
    """One intruder's arrival: time, angle on the spawn circle, optional own capabilities."""

    t: float
    theta: float
    speed_ratio: float | None = None
    sensing_radius: float | None = None


@runtime_checkable
class AngleDistribution(Protocol):
    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray: ...


@dataclass(frozen=True, slots=True)
class UniformAngles:
    """theta ~ U(-pi, pi), independent of earlier arrivals (the paper's)."""

    name: ClassVar[str] = "uniform"

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        return rng.uniform(-math.pi, math.pi, size=n)


@dataclass(frozen=True, slots=True)
class VonMisesAngles:
    """theta ~ von Mises(mu, kappa): arrivals concentrated around a direction."""

    mu: float = 0.0
    kappa: float = 1.0
    name: ClassVar[str] = "von_mises"

    def __post_init__(self) -> None:
        if not self.kappa >= 0.0:
            raise ValueError(f"kappa={self.kappa!r}: must be >= 0")

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        return rng.vonmises(self.mu, self.kappa, size=n)


def candidate_angles(candidates: int) -> tuple[float, ...]:
    """The K equally spaced candidate angles of `AdversarialAngles`: ``theta_k = -pi + 2 pi k / K``, k = 0..K-1."""
    if isinstance(candidates, bool) or not isinstance(candidates, int) or candidates < 1:
        raise ValueError(f"candidates={candidates!r}: must be an integer >= 1")
    return tuple(-math.pi + 2.0 * math.pi * k / candidates for k in range(candidates))


@dataclass(frozen=True, slots=True)
class AdversarialAngles:
    """Worst-case angles: chosen by the game at each spawn, not drawn (`tdsim.engine.spawn_angles`).

    Each intruder spawns at the one of `candidates` equally spaced angles (`candidate_angles`) whose
    earliest capture by any defender is latest. `sample` returns NaN placeholders, which the game
    replaces at each spawn, after consuming the stream exactly as `UniformAngles` would: the trial's
    other draws (Poisson times before the angles, intruder capabilities after them) are the uniform
    trial's, so the two are paired intruder by intruder.
    """

    candidates: int = 360
    name: ClassVar[str] = "adversarial"
    chosen_at_spawn: ClassVar[bool] = True

    def __post_init__(self) -> None:
        candidate_angles(self.candidates)  # checks the count

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        rng.uniform(-math.pi, math.pi, size=n)  # the uniform trial's draws, unused
        return np.full(n, math.nan)


def angles_name(angles: AngleDistribution | None) -> str:
    """The name `trials.angles` records: 'uniform', 'von_mises', 'adversarial' (a plug-in: its ``name``
    or class name; 'unspecified' for an arrival process without an angle distribution)."""
    if angles is None:
        return "unspecified"
    return str(getattr(angles, "name", type(angles).__name__))


def angle_candidates(angles: AngleDistribution | None) -> int | None:
    """The count `trials.angle_candidates` records: the candidates of adversarial angles, else None."""
    return angles.candidates if isinstance(angles, AdversarialAngles) else None


@runtime_checkable
class ArrivalProcess(Protocol):
    """Produces the arrival schedule of one trial: all arrivals with t < horizon, sorted."""

    def schedule(self, horizon: float, rng: np.random.Generator) -> list[Arrival]: ...


def _check_positive(name: str, value: float) -> None:
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
        raise ValueError(f"{name}={value!r}: must be a finite number > 0")


@dataclass(frozen=True, slots=True)
class PeriodicArrivals:
    """Intruder n appears at t = n * period, n = 0, 1, ... (Algorithm 1)."""

    period: float
    angles: AngleDistribution = UniformAngles()

    def __post_init__(self) -> None:
        _check_positive("period", self.period)

    def schedule(self, horizon: float, rng: np.random.Generator) -> list[Arrival]:
        n = max(0, math.ceil(horizon / self.period - 1e-12))
        times = np.arange(n) * self.period
        theta = self.angles.sample(rng, n)
        return [Arrival(float(t), float(th)) for t, th in zip(times, theta, strict=True) if t < horizon]


@dataclass(frozen=True, slots=True)
class PoissonArrivals:
    """Arrivals of a Poisson process of the given rate, the first one at t = 0."""

    rate: float
    angles: AngleDistribution = UniformAngles()

    def __post_init__(self) -> None:
        _check_positive("rate", self.rate)

    def schedule(self, horizon: float, rng: np.random.Generator) -> list[Arrival]:
        times = [0.0]
        while True:
            t = times[-1] + float(rng.exponential(1.0 / self.rate))
            if t >= horizon:
                break
            times.append(t)
        theta = self.angles.sample(rng, len(times))
        return [Arrival(t, float(th)) for t, th in zip(times, theta, strict=True) if t < horizon]


@dataclass(frozen=True, slots=True)
class BatchArrivals:
    """`size` intruders at once every `period` (multiple simultaneous arrivals)."""

    period: float
    size: int = 2
    angles: AngleDistribution = UniformAngles()

    def __post_init__(self) -> None:
        _check_positive("period", self.period)
        if not (isinstance(self.size, int) and self.size >= 1):
            raise ValueError(f"size={self.size!r}: must be an integer >= 1")

    def schedule(self, horizon: float, rng: np.random.Generator) -> list[Arrival]:
        n = max(0, math.ceil(horizon / self.period - 1e-12))
        theta = self.angles.sample(rng, n * self.size)
        times = [i * self.period for i in range(n)]
        return [
            Arrival(t, float(theta[i * self.size + k]))
            for i, t in enumerate(times)
            if t < horizon
            for k in range(self.size)
        ]


SEQUENTIAL_ANGLE_LIMIT = 100_000
"""Angles a `SequentialArrivals` without a count draws up front (the game refuses to need more)."""


@dataclass(frozen=True, slots=True)
class SequentialArrivals:
    """One intruder at a time (the sequential-arrivals paper): the first at t = 0, each next one
    the instant the last intruder in play ends (captured, breached or escaped).

    The times depend on the game, so only the engine can play this process: `schedule` returns
    the arrivals with their angles, drawn up front from the trial's generator (so the k-th
    intruder's angle is the same for every strategy), the first at t = 0 and the others at
    t = nan, which the game replaces by the end time of the previous intruder. ``count``: the
    trial ends when that many intruders have ended (before the horizon); without it the game
    runs to the horizon, with at most ``limit`` intruders (the game raises if it needs more).
    """

    count: int | None = None
    angles: AngleDistribution = UniformAngles()
    limit: int = SEQUENTIAL_ANGLE_LIMIT

    triggered: ClassVar[bool] = True
    """The game schedules each arrival (at the end of the previous intruder), not the schedule."""

    def __post_init__(self) -> None:
        for name, v in (("count", self.count), ("limit", self.limit)):
            if (v is not None or name == "limit") and (isinstance(v, bool) or not isinstance(v, int) or v < 1):
                raise ValueError(f"{name}={v!r}: must be an integer >= 1")

    def schedule(self, horizon: float, rng: np.random.Generator) -> list[Arrival]:
        n = self.limit if self.count is None else self.count
        theta = self.angles.sample(rng, n)
        return [Arrival(0.0 if i == 0 else math.nan, float(th)) for i, th in enumerate(theta)]
