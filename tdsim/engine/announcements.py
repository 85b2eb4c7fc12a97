"""Warning time: arrivals announced before they spawn, and the epochs an announcement starts.

With ``EngineOptions.warning_time`` w > 0 every arrival of the schedule (drawn up front) is
announced at ``max(0, t - w)``, t its spawn time, with its angle and its speed ratio
(`tdsim.engine.decisions.Announcement`). ``DecisionContext.announced`` lists, at an epoch, the
arrivals announced and not yet spawned, sorted by spawn time; those announced at time 0 are
known at the defenders' first epoch.

An announcement is a decision epoch for every defender that is idle (no target) and has not
decided since it was released: the announcement process releases it, lets every other event of
the instant run (an epoch among them sees it), then wakes the idle defenders whose version has
not moved since the release. An epoch of the same instant that ran before the release does not
list it: with periodic arrivals and w a multiple of T, the arrival epoch at t_i runs first and
does not see the arrival announced at t_i; an idle defender then decides again at that instant
with it. Defenders engaging or chasing a target are not woken (they decide again when their
target's fate is known). With w = 0 nothing of this module runs: the game is the paper's.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from tdsim.engine.bodies import Defender
from tdsim.engine.decisions import Announcement
from tdsim.model.arrivals import Arrival
from tdsim.model.geometry import Point
from tdsim.model.waiting import earliest_ray_point

if TYPE_CHECKING:
    from tdsim.engine.game import Game

WAIT_CLEARANCE = 1e-6
"""A waiting point stays this much (relative) more than rho_A inside the spawn circle, so the
intruder never spawns in contact with a waiting defender."""

SAME_INSTANT_DEFERRALS = 64
"""How often an announcement lets the other events of its instant run before it wakes anyone."""


class Announcements:
    """The announcements of one trial: their times, contents and how many are out at the clock."""

    __slots__ = ("items", "released", "spawn_radius", "times", "waiting")

    def __init__(
        self, schedule: Sequence[Arrival], warning_time: float, speed_ratio: float, spawn_radius: float
    ) -> None:
        self.spawn_radius = spawn_radius
        self.waiting: dict[int, int] = {}
        """Per defender flying to (or holding at) a waiting point: the arrival it waits for."""
        self.times = [max(0.0, a.t - warning_time) for a in schedule]
        """When each arrival is announced (nondecreasing: the schedule is sorted by time)."""
        self.items = [
            Announcement(a.t, a.theta, speed_ratio if a.speed_ratio is None else a.speed_ratio) for a in schedule
        ]
        self.released = sum(1 for t in self.times if t <= 0.0)
        """How many arrivals are announced so far (counted, not compared with the clock: a timer's
        instant may differ from the announcement time in the last bit)."""

    def announced(self, spawned: int) -> tuple[Announcement, ...]:
        """The arrivals announced and not yet spawned, ``spawned`` of the schedule having spawned."""
        return tuple(self.items[spawned : self.released])

    def spawn_point(self, k: int) -> tuple[float, float]:
        """Where arrival ``k`` spawns (on the spawn circle, which every intruder shares)."""
        theta = self.items[k].angle
        return (self.spawn_radius * math.cos(theta), self.spawn_radius * math.sin(theta))

    def process(self, game: Game) -> Any:
        """SimPy process: release each announcement at its time and wake the idle defenders."""
        env = game.env
        times = self.times
        n = len(times)
        for k in range(self.released):  # known from the start: the first epochs saw them
            game.log(env.now, "announced", k, -1, self.spawn_point(k))
        while self.released < n:
            t = times[self.released]
            if t > env.now:
                yield env.timeout(t - env.now)
            first = self.released
            while self.released < n and times[self.released] == t:
                self.released += 1
            versions = [d.version for d in game.defenders]
            for k in range(first, self.released):
                game.log(env.now, "announced", k, -1, self.spawn_point(k))
            # the other events of the instant first: an epoch among them sees the announcement
            yield env.timeout(0.0)
            for _ in range(SAME_INSTANT_DEFERRALS):
                if env.peek() > env.now:
                    break
                yield env.timeout(0.0)
            if self.released <= len(game.intruders):
                continue  # every arrival announced here has spawned already
            for d, version in zip(game.defenders, versions, strict=True):
                if d.mode == "idle" and d.version == version:
                    game.wake(d, ("announcement", d.version))

    def waiting_flight(self, game: Game, d: Defender, x: Point) -> tuple[Point, int] | None:
        """Where ``d`` (at ``x``, with nothing to capture) waits, and for which arrival; None: no
        announced arrival is left to it (it flies its idle run).

        ``d`` waits for the earliest announced arrival no other defender waits for (a team's
        defenders decide lowest id first), at the point of that arrival's ray farthest out that
        it reaches by the spawn, at most ``R - rho_A (1 + WAIT_CLEARANCE)`` from the centre
        (`tdsim.model.waiting.earliest_ray_point`): from there the planner's engagement can
        start soonest after the spawn."""
        self.waiting.pop(d.id, None)
        spawned = len(game.intruders)
        taken = set(self.waiting.values())
        for k in range(spawned, self.released):
            if k in taken:
                continue
            a = self.items[k]
            reach = max(0.0, a.time - game.env.now) * d.speed
            outer = self.spawn_radius - game.sensing_radius_of(k) * (1.0 + WAIT_CLEARANCE)
            point = earliest_ray_point(x, reach, a.angle, outer)
            self.waiting[d.id] = k
            return point, k
        return None
