"""The game of each (defender, intruder type) pair, cached for a trial.

Heterogeneous intruders keep the game's target and TSR and bring their own speed ratio and sensing
radius; each (defender, intruder) pair then plays the game at the defender's speed
(`tdsim.model.defender_speed.pair_params`). `PairGames` builds those games and their tolerances once
per intruder type and defender, so an arrival costs a dictionary lookup.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

from tdsim.model.arrivals import Arrival
from tdsim.model.defender_speed import pair_params
from tdsim.model.params import GameParams
from tdsim.model.tolerances import PairTolerances

__all__ = ["PairGames"]


class PairGames:
    """Per intruder type, the pair's game and tolerances of each defender (``speeds``, in defender order)."""

    def __init__(self, game: GameParams, speeds: Sequence[float]) -> None:
        self.game = game
        self.speeds = tuple(speeds)
        self._pair_cache: dict[tuple[float, float, float], GameParams] = {}
        self._pairs_cache: dict[tuple[float, float], list[GameParams]] = {}
        self.types: dict[tuple[float, float], tuple[list[GameParams], list[PairTolerances]]] = {}
        """Cached (pair games, pair tolerances) per (speed ratio, sensing radius); read only."""
        self._types_met: set[tuple[float, float]] = set()

    def params_for(self, arrival: Arrival) -> GameParams:
        """The game of an intruder of this arrival (its own speed ratio and sensing radius, if any)."""
        if arrival.speed_ratio is None and arrival.sensing_radius is None:
            return self.game
        p = self.game
        return replace(
            p,
            speed_ratio=p.speed_ratio if arrival.speed_ratio is None else arrival.speed_ratio,
            sensing_radius=p.sensing_radius if arrival.sensing_radius is None else arrival.sensing_radius,
            # Assumption (2) is a property of each (defender, intruder) pair (checked in `pair`)
            check_assumption=False,
        )

    def pairs(self, p: GameParams) -> list[GameParams]:
        """Per defender, the pair's game of an intruder of game ``p`` (one list per intruder type: read only)."""
        key = (p.speed_ratio, p.sensing_radius)
        pairs = self._pairs_cache.get(key)
        if pairs is None:
            pairs = self._pairs_cache[key] = [self.pair(p, speed) for speed in self.speeds]
        return pairs

    def of_type(self, p: GameParams) -> tuple[list[GameParams], list[PairTolerances]]:
        """Per defender, the pair's game and tolerances of an intruder of game ``p`` (read only).

        The tolerances' searches pay off only for a type met again: the game's own type and a type met
        before are cached with them; a type met once (a continuous capability) computes them per call."""
        key = (p.speed_ratio, p.sensing_radius)
        entry = self.types.get(key)
        if entry is not None:
            return entry
        pairs = self.pairs(p)
        search = p is self.game or key in self._types_met
        entry = (pairs, [PairTolerances(p, pairs[k], speed, search) for k, speed in enumerate(self.speeds)])
        if search:
            self.types[key] = entry
        else:
            self._types_met.add(key)
        return entry

    def pair(self, p: GameParams, speed: float) -> GameParams:
        """The game of an intruder of game ``p`` against a defender of ``speed``."""
        key = (p.speed_ratio, p.sensing_radius, speed)
        pp = self._pair_cache.get(key)
        if pp is None:
            pp = self._pair_cache[key] = pair_params(p, speed, check=self.game.check_assumption)
        return pp
