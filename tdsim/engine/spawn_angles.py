"""Spawn angles chosen at each spawn: worst-case (adversarial) arrivals, and the hook for other rules.

An angle distribution that is ``chosen_at_spawn`` (`tdsim.model.arrivals.AdversarialAngles`) leaves the
schedule's angles unset; at each spawn the game's arrivals process asks its angle rule
(``Game.angle_rule``, an `AngleRule`) for the angle, with the game as it is at that instant, before the
intruder is created. Any object with ``choose_angle(game, arrival, now) -> float`` can be set as the
rule (a learning attacker, for instance); `AdversarialAngleRule` is the scenario's
``arrivals: {angles: {distribution: adversarial, candidates: K}}``.

The adversarial rule, exactly. The candidates are the K angles ``theta_k = -pi + 2 pi k / K``
(`tdsim.model.arrivals.candidate_angles`). For each defender it takes the state from which the game
lets it engage a new intruder (`ready_state`):

* a defender that the arrival wakes (``idle``: holding, flying back to its station, on its idle radial
  run; ``replan``: its plan failed; ``engage`` under ``replan: arrival``) is ready now, where it is;
* a defender committed to its target (``chase``; ``engage`` under ``replan: capture``, Algorithm 2) is
  ready where and when its current flight ends: the planned capture point at the planned capture instant
  (the end of its last leg). It does not re-decide before, so it cannot be sent earlier; if the plan
  fails it is free earlier, which the rule does not foresee.

The earliest capture of a spawn at angle theta by a defender ready at (t_r, x_r) is
``t_r + earliest_capture_delay(pair, x_r, x_A(t_r)) / v_D``: the game's own sensing-safe solver
(`tdsim.model.engagement.earliest_capture_delay`: the earliest engagement's tau plus its capture
duration, in the pair's game, `tdsim.model.defender_speed`), with the intruder where its radial run has
brought it at t_r (no capture when it has breached by then). The value of theta is the earliest
capture over the defenders (inf: nobody can capture it); the rule takes the candidate of largest value,
ties (within `tolerances.time_tol`) to the smallest angle (smallest k). The angle depends on the defenders' states
only: the other intruders in play and the defenders' future decisions are not foreseen (so the
intruders of one batch, spawning at one instant, all take the same angle). The planner option is not
read: the value is always the sensing-safe earliest capture (under ``planner: eq8`` too).

The choice draws no random number: the distribution consumes the trial's stream as uniform angles would
(`AdversarialAngles.sample`), so arrival times and intruder capabilities match the uniform trial's.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Protocol, runtime_checkable

from tdsim.engine.bodies import Defender
from tdsim.model import engagement as eng
from tdsim.model import tolerances
from tdsim.model.arrivals import AdversarialAngles, AngleDistribution, Arrival, ArrivalProcess, candidate_angles
from tdsim.model.detour import DEFAULT_PLANNER, PlannerConfig
from tdsim.model.geometry import Point
from tdsim.model.params import GameParams

if TYPE_CHECKING:
    from tdsim.engine.game import Game

__all__ = ["AdversarialAngleRule", "AngleRule", "angle_rule_for", "angles_of", "ready_state", "spawn_values"]

CACHE_LIMIT = 200_000
"""Solves an `AdversarialAngleRule` remembers (a defender holding at its station meets the same solves)."""


@runtime_checkable
class AngleRule(Protocol):
    """Chooses the angle of each spawn, from the game at that instant (the intruder not yet created)."""

    def choose_angle(self, game: Game, arrival: Arrival, now: float) -> float: ...


def angles_of(arrivals: ArrivalProcess) -> AngleDistribution | None:
    """The angle distribution of an arrival process (through `HeterogeneousArrivals`); None if it has none."""
    source = getattr(arrivals, "base", arrivals)
    return getattr(source, "angles", None)


def angle_rule_for(arrivals: ArrivalProcess, config: PlannerConfig = DEFAULT_PLANNER) -> AngleRule | None:
    """The rule a process's angles need at each spawn: `AdversarialAngleRule` for `AdversarialAngles`, else None.

    ``config``: the game's planner configuration (its detour polygon), which the solves use."""
    angles = angles_of(arrivals)
    if isinstance(angles, AdversarialAngles):
        return AdversarialAngleRule(angles.candidates, config)
    return None


def ready_state(game: Game, d: Defender, now: float) -> tuple[float, Point]:
    """(when, where) defender ``d`` can first engage a new intruder (the module's rule)."""
    if d.mode == "idle" or d.mode == "replan" or (d.mode == "engage" and game.opt.replan == "arrival"):
        return now, d.pos(now)
    last = d.legs[-1]
    return max(now, last.t1), (last.x1, last.y1)


class AdversarialAngleRule:
    """The candidate angle whose earliest capture by any defender is latest (the module's rule)."""

    def __init__(self, candidates: int, config: PlannerConfig = DEFAULT_PLANNER) -> None:
        if isinstance(candidates, bool) or not isinstance(candidates, int) or candidates < 1:
            raise ValueError(f"candidates={candidates!r}: must be an integer >= 1")
        self.candidates = candidates
        self.config = config
        """The planner's detour polygon (the game's ``planner_config``): the solves are the game's own."""
        self.thetas = candidate_angles(candidates)
        self._units = [(math.cos(t), math.sin(t)) for t in self.thetas]
        self._cache: dict[tuple[float, float, float, int, int], float] = {}
        self.solves = 0
        """Solver calls made (cache hits excluded): the cost of the rule."""

    def choose_angle(self, game: Game, arrival: Arrival, now: float) -> float:
        return self.thetas[self.choose_index(game, arrival, now)]

    def choose_index(self, game: Game, arrival: Arrival, now: float) -> int:
        """The index k of the chosen candidate angle."""
        p = game.pair_games.params_for(arrival)
        pairs = game.pair_games.pairs(p)
        ready = [(*ready_state(game, d, now), d.speed, pairs[d.id]) for d in game.defenders]
        return self.best_index(p, ready, now)

    def values(self, game: Game, arrival: Arrival, now: float) -> list[float]:
        """Every candidate's earliest capture time (inf: nobody captures it); the choice needs only some."""
        p = game.pair_games.params_for(arrival)
        pairs = game.pair_games.pairs(p)
        ready = [(*ready_state(game, d, now), d.speed, pairs[d.id]) for d in game.defenders]
        return [min(self.capture_time(p, r, k, now) for r in ready) for k in range(self.candidates)]

    def capture_time(self, p: GameParams, ready: tuple[float, Point, float, GameParams], k: int, now: float) -> float:
        """Earliest capture time of candidate k, spawning at ``now``, by one defender ``ready`` as
        (t_r, x_r, speed, pair) (`ready_state`, its speed and its pair game); inf: it cannot capture it."""
        t_r, x_r, speed, pair = ready
        wait = t_r - now
        rs = p.spawn_radius
        r_a = rs - p.speed_ratio * wait  # the intruder's radial run until the defender is ready
        if r_a <= p.target_radius or wait >= p.tsr_width / p.speed_ratio:
            return math.inf
        key = (x_r[0], x_r[1], r_a, k, id(pair))
        delay = self._cache.get(key)
        if delay is None:
            c, s = self._units[k]
            delay = eng.earliest_capture_delay(pair, x_r, (r_a * c, r_a * s), config=self.config)
            self.solves += 1
            if len(self._cache) >= CACHE_LIMIT:
                self._cache.clear()
            self._cache[key] = delay
        return t_r + delay / speed

    def best_index(self, p: GameParams, ready: list[tuple[float, Point, float, GameParams]], now: float) -> int:
        """The rule's choice for defenders ``ready`` (as in `capture_time`): argmax_k min_d
        capture_time(d, k), ties within `tolerances.time_tol` to the smallest k, with pruning.

        Phase 1 finds the largest value V: a candidate is dropped as soon as one defender captures it no
        later than the best value so far (defenders nearest in angle first, the likeliest to). Phase 2
        takes the smallest k whose value is at least V less that tolerance, finishing only the candidates that
        phase 1 dropped above that line. Both phases compute exact values where they decide, so the
        choice is the definition's, whatever the order of evaluation.
        """
        n = self.candidates
        rs = p.spawn_radius
        upper = [math.inf] * n  # the running minimum over the defenders evaluated so far
        done = [0] * n  # how many defenders (in candidate k's order) are evaluated
        # a cheap estimate of each defender's capture of each candidate: ready time + straight flight to the
        # spawn point; it only orders the work (the likeliest to capture early first), never decides
        guess = [
            [t_r + math.hypot(x_r[0] - rs * c, x_r[1] - rs * s) / speed for t_r, x_r, speed, _ in ready]
            for c, s in self._units
        ]
        orders: list[list[int] | None] = [None] * n

        def order(k: int) -> list[int]:
            o = orders[k]
            if o is None:
                g = guess[k]
                o = orders[k] = sorted(range(len(ready)), key=g.__getitem__)
            return o

        def refine(k: int, stop_at: float) -> None:
            """Evaluate defenders for k until its running minimum is <= stop_at or all are done."""
            o = order(k)
            while done[k] < len(o) and upper[k] > stop_at:
                v = self.capture_time(p, ready[o[done[k]]], k, now)
                done[k] += 1
                if v < upper[k]:
                    upper[k] = v

        seed = max(range(n), key=lambda k: min(guess[k]))  # the candidate farthest from every ready defender
        refine(seed, -math.inf)
        best = upper[seed]
        for k in range(n):
            if k != seed:
                refine(k, best)
                if done[k] == len(ready) and upper[k] > best:
                    best = upper[k]
        line = best - (tolerances.time_tol(p, best) if math.isfinite(best) else 0.0)
        for k in range(n):
            if upper[k] < line:
                continue
            refine(k, math.nextafter(line, -math.inf))  # stop once below the line
            if upper[k] >= line:
                return k
        raise AssertionError("no candidate reaches the largest value")  # pragma: no cover


def spawn_values(game: Game, arrival: Arrival, now: float, candidates: int) -> list[float]:
    """Every candidate angle's earliest capture time at this instant (`AdversarialAngleRule.values`)."""
    return AdversarialAngleRule(candidates).values(game, arrival, now)
