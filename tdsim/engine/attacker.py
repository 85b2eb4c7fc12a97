"""The intruders' decisions from outside: each spawn angle and each inevitable capture's point.

With ``Game(..., attacker=True)`` (`tdsim.engine.driver.Driver(..., attacker=True)`) the intruders'
side is played by an outside decider, as the defenders' is with ``outside=True``:

* `PendingSpawn`: the next arrival is about to appear. The driver publishes it *before* stepping
  the event that spawns it (the arrivals process's next wake-up is the head of SimPy's queue), so
  answering changes nothing but the angle: the game then steps exactly as it would have. Several
  arrivals of one instant (a batch) are asked one after the other, before that step.
* `PendingCapture`: a contact made capture inevitable. The intruder is held at its contact
  position (no timer, the defender's legs untouched) until the answer, a point of its reachable
  capture set (`tdsim.model.capture_set`), sets both runs exactly as the engine's own rule would
  have at that instant; no simulated time passes in between.

Each pending decision carries ``engine_theta`` / ``engine_point``: what the scenario's own rules
choose there (the schedule's angle, or the adversarial arrivals' choice; the capture-point rule's
point, computed at the contact). Answering with it plays the trial `run_trial` plays.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import TYPE_CHECKING

from simpy.events import Initialize

from tdsim.engine.bodies import Defender, Intruder
from tdsim.model import capture_set
from tdsim.model import geometry as geo
from tdsim.model.arrivals import Arrival
from tdsim.model.engagement import Leg
from tdsim.model.geometry import Point
from tdsim.model.params import GameParams

if TYPE_CHECKING:
    from tdsim.engine.game import Game

__all__ = ["OutsideAttacker", "PendingCapture", "PendingSpawn"]


class PendingSpawn:
    """Arrival ``index`` is about to spawn at ``time``: answer with its angle on the spawn circle."""

    __slots__ = ("_side", "arrival", "engine_theta", "index", "time")

    def __init__(self, side: OutsideAttacker, index: int, time: float, arrival: Arrival, engine_theta: float) -> None:
        self._side = side
        self.index = index
        self.time = time
        """when it spawns (the sequential process: now, the instant the last intruder ended)"""
        self.arrival = arrival
        self.engine_theta = engine_theta
        """the scenario's own angle for it"""

    def answer(self, theta: float) -> None:
        if not (isinstance(theta, (int, float)) and math.isfinite(theta)):
            raise ValueError(f"theta={theta!r}: a spawn angle must be a finite number (radians)")
        self._side.decide_spawn(self, float(theta))


class PendingCapture:
    """Intruder ``intruder``'s capture by ``defender`` is inevitable: answer with a point of its disc."""

    __slots__ = ("_side", "defender", "engine_point", "farthest", "game", "intruder", "time", "xa", "xd")

    def __init__(
        self,
        side: OutsideAttacker,
        it: Intruder,
        d: Defender,
        time: float,
        xa: Point,
        xd: Point,
        farthest: Point,
        engine_point: Point,
    ) -> None:
        self._side = side
        self.intruder = it.id
        self.defender = d.id
        self.time = time
        self.xa = xa
        self.xd = xd
        self.game: GameParams = it.pair_p[d.id]
        """the pair's game (its Apollonius disc is the reachable capture set)"""
        self.farthest = farthest
        self.engine_point = engine_point
        """the scenario's capture-point rule's choice at this contact"""

    def circle_points(self, count: int) -> list[Point]:
        """``count`` equally spaced points of the Apollonius circle, the farthest first (`capture_set`)."""
        return capture_set.circle_points(self.game, self.xa, self.xd, count)

    def disc(self) -> tuple[float, float, float]:
        """The reachable capture set: centre x, centre y, radius."""
        return geo.apollonius_circle(self.game, self.xa, self.xd)

    def answer(self, point: Point) -> None:
        self._side.decide_capture(self, point)


class OutsideAttacker:
    """A game's intruder side played from outside (module docstring)."""

    def __init__(self, game: Game) -> None:
        if game.opt.warning_time > 0:
            raise ValueError(
                f"attacker: the spawn angles are chosen at the spawn, but warning_time={game.opt.warning_time!r} "
                "announces them before; use warning_time 0 with an outside attacker"
            )
        self.game = game
        self.angles: dict[int, float] = {}
        """answered spawn angles by arrival index, until the arrival spawns"""
        self.captures: list[tuple[PendingCapture, Intruder, Defender]] = []
        """inevitable captures waiting for their point, oldest first"""

    # -- spawns ------------------------------------------------------------------------------------
    def spawn_due(self) -> PendingSpawn | None:
        """The next arrival to be asked about if the next event the game steps spawns it (else None)."""
        game = self.game
        proc = game.arrivals_process
        queue = game.env._queue
        if proc is None or not proc.is_alive or not queue:
            return None
        t_head, _, _, head = queue[0]
        if head is not proc._target:
            return None
        idx = len(game.intruders)
        schedule = game.schedule
        if isinstance(head, Initialize) and idx < len(schedule) and schedule[idx].t > t_head:
            return None  # the process starts, then sleeps until its first arrival
        while idx < len(schedule) and idx in self.angles:  # a batch: the next of this instant not yet asked
            idx += 1
            if game.triggered or idx >= len(schedule) or schedule[idx].t > t_head:
                return None
        if idx >= len(schedule):
            return None
        arr = schedule[idx]
        return PendingSpawn(self, idx, t_head, arr, self.engine_theta(idx, arr, t_head))

    def engine_theta(self, idx: int, arr: Arrival, now: float) -> float:
        """The scenario's own angle for arrival ``idx`` spawning at ``now``: its angle rule's (adversarial
        arrivals: from the defenders' states, which nothing changes before the spawn), else the schedule's."""
        game = self.game
        if game.triggered and idx > 0:
            arr = replace(arr, t=now)  # as the arrivals process sees it
        rule = game.angle_rule
        return arr.theta if rule is None else float(rule.choose_angle(game, arr, now))

    def decided(self, idx: int) -> bool:
        """Has the outside decider given arrival ``idx``'s angle?"""
        return idx in self.angles

    def decide_spawn(self, pending: PendingSpawn, theta: float) -> None:
        if pending.index in self.angles or pending.index < len(self.game.intruders):
            raise RuntimeError(f"arrival {pending.index}: its spawn angle was already given")
        self.angles[pending.index] = theta

    def spawned(self, idx: int, arr: Arrival) -> Arrival:
        """Arrival ``idx`` as it spawns: with the angle the outside decider gave."""
        theta = self.angles.pop(idx, None)
        return arr if theta is None else replace(arr, theta=theta)

    # -- captures ----------------------------------------------------------------------------------
    @property
    def pending_capture(self) -> PendingCapture | None:
        return self.captures[0][0] if self.captures else None

    def park(self, it: Intruder, d: Defender, now: float, xa: Point, xd: Point, farthest: Point) -> None:
        """Hold the intruder at its contact until its capture point is given (`Game._full_info`)."""
        game = self.game
        rule = game.capture_points
        engine_point = farthest if rule is None else rule.choose(it, d, now, xa, xd, farthest)
        it.close_segment(now)
        it.t0, it.x0, it.y0 = now, xa[0], xa[1]
        it.vx = it.vy = 0.0
        it.t_stop = math.inf
        it.end_kind = "captured"
        it.reacts_to = d.id
        game.log(now, "engaged", it.id, d.id, xd)
        d.plan_t = math.nan
        d.mode, d.target = "chase", it.id
        self.captures.append((PendingCapture(self, it, d, now, xa, xd, farthest, engine_point), it, d))

    def decide_capture(self, pending: PendingCapture, point: Point) -> None:
        if not self.captures or self.captures[0][0] is not pending:
            raise RuntimeError(f"intruder {pending.intruder}: its capture point was already given (or is not next)")
        try:
            x, y = (float(v) for v in point)
        except (TypeError, ValueError):
            raise ValueError(f"point={point!r}: a capture point is a pair (x, y) of numbers") from None
        if not capture_set.in_capture_set(pending.game, pending.xa, pending.xd, (x, y)):
            cx, cy, rc = pending.disc()
            raise ValueError(
                f"point=({x!r}, {y!r}): outside intruder {pending.intruder}'s reachable capture set at "
                f"t={pending.time!r}, the Apollonius disc of centre ({cx!r}, {cy!r}) and radius {rc!r}"
            )
        _, it, d = self.captures.pop(0)
        game = self.game
        now = pending.time
        xa, xd = pending.xa, pending.xd
        # on the circle (the farthest point among them) the intruder's own speed, as the engine's rules
        nu = capture_set.capture_run(pending.game, xa, xd, (x, y), it.p.speed_ratio, d.speed).intruder_speed
        it.run_to(now, (x, y), nu, "captured", d.id, close=False)
        game.set_legs(d, [Leg(now, it.t_stop, xd[0], xd[1], x, y)], [("chase", it.id)], "chase", it.id)
        game.moved(it)
        game.reschedule(it)
