"""Lockstep: trials that differ only in pure strategies share one game until their choices differ.

The members share every event and every engagement solve for as long as they choose the same
intruder at every epoch; where they first choose differently (`Diverged`), each group of
members that agrees is played again from the start, recursively in lockstep, so every result
is exactly what `run_trial` gives the member alone.
"""

from __future__ import annotations

import time as _time
from collections.abc import Callable, Sequence

import numpy as np

from tdsim.engine.game import Diverged, Game, run_trial
from tdsim.engine.specification import TrialResult, TrialSpec


def lockstep_compatible(a: TrialSpec, b: TrialSpec) -> bool:
    """Can the two trials share one game until their strategies choose differently?

    Yes when everything but the strategy and the labels is equal and both strategies
    declare ``pure = True`` (the choice is a function of the decision context alone).
    """
    return (
        bool(getattr(a.strategy, "pure", False) and getattr(b.strategy, "pure", False))
        and a.params == b.params
        and a.arrivals == b.arrivals
        and a.horizon == b.horizon
        and a.options == b.options
        and a.team == b.team
    )


def run_lockstep(specs: Sequence[TrialSpec], rng: Callable[[], np.random.Generator]) -> list[TrialResult]:
    """Play trials that differ only in their strategies on one shared game (same arrivals).

    ``wall_seconds`` aside (each member is charged its share of the wall time of every game it
    took part in), every result equals the member's `run_trial`. ``rng()`` must return a fresh
    generator with the trial's stream on every call. Incompatible specs
    (`lockstep_compatible`) are simply played alone.
    """
    n = len(specs)
    for i in range(1, n):
        if not lockstep_compatible(specs[0], specs[i]):
            return [run_trial(s, rng()) for s in specs]
    out: list[TrialResult | None] = [None] * n
    charged = [0.0] * n
    groups = [list(range(n))]
    while groups:
        group = groups.pop()
        if len(group) == 1:
            res = run_trial(specs[group[0]], rng())
            res.summary["wall_seconds"] += charged[group[0]]
            res.tables["trials"]["wall_seconds"] = [res.summary["wall_seconds"]]
            out[group[0]] = res
            continue
        game = Game(specs[group[0]], rng(), [specs[i].strategy for i in group])
        t0 = _time.perf_counter()
        try:
            game.play()
        except Diverged as d:
            share = (_time.perf_counter() - t0) / len(group)
            for i in group:
                charged[i] += share
            groups.extend([group[k] for k in part] for part in reversed(d.parts))
            continue
        wall = _time.perf_counter() - t0
        for k, i in enumerate(group):
            out[i] = game.result(charged[i] + wall / len(group), specs[i].labels, game.epochs.solves(k))
    return [r for r in out if r is not None]
