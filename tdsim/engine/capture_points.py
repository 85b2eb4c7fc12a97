"""Where an intruder that cannot avoid capture is taken: the ``intruders.capture_point`` rules.

At a capture contact (the pair's Apollonius disc inside the TSR, clear of the target, the
defender coming for it) the intruder picks a point of its reachable capture set, the closed
Apollonius disc (`tdsim.model.capture_set`), and both bodies run straight to it:

* ``farthest``: the circle's point farthest from the target (Eq. 10), the paper's rule and
  the default. The engine then takes its own code path, untouched by the other rules.
* ``lure``: the intruders coordinate and know their own next spawn (time and angle; under adversarial
  arrivals they foresee the rule's choice, `_adversarial_values`). Among the
  candidates, ``capture_candidates`` equally spaced points of the Apollonius circle starting at
  the farthest one (`capture_set.circle_points`), the intruder takes the one that makes the
  defenders' earliest capture of the next arrival latest (`next_arrival_capture`); ties, and
  every candidate no later than the farthest point's, keep the farthest point, so ``lure`` never
  makes that earliest capture earlier than ``farthest`` does. Only the circle is searched: a
  point Q inside the disc leaves the defender, at an earlier time, on its way to the circle point
  beyond Q on the ray from the defender, from where it can do all it could do there. The
  earliest capture is the planner's certified answer, with jumps where the plan's kind changes,
  so no closed form or root finding gives the exact maximiser: the candidate set is finite and
  refinable (raise ``capture_candidates``).
* ``package.module:Class``: a plug-in, constructed without arguments, whose ``choose(ctx)``
  receives a `CaptureContext` (what an intruder can know) and returns a point; the engine checks
  that it lies in the reachable capture set and raises ValueError otherwise.

Under ``contact: intersect`` a contact with several sensed defenders keeps the intersection's
own capture point (its farthest point); the rule decides the pair contacts.
"""

from __future__ import annotations

import importlib
import inspect
import math
import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol, cast, runtime_checkable

from tdsim.engine.bodies import Defender, Intruder
from tdsim.model import capture_set, tolerances
from tdsim.model import engagement as eng
from tdsim.model import geometry as geo
from tdsim.model.arrivals import Arrival
from tdsim.model.defender_speed import at_defender_speed
from tdsim.model.geometry import Point
from tdsim.model.params import GameParams

if TYPE_CHECKING:
    from tdsim.engine.game import Game

__all__ = [
    "CAPTURE_POINTS",
    "DEFAULT_CAPTURE_CANDIDATES",
    "CaptureContext",
    "CapturePointRule",
    "CapturePoints",
    "check_capture_point",
    "lure_index",
    "lure_values",
    "next_arrival_capture",
]

CAPTURE_POINTS = ("farthest", "lure")
"""The built-in rules; any other value is a plug-in's dotted path ``package.module:Class``."""

DEFAULT_CAPTURE_CANDIDATES = 64
"""Points of the Apollonius circle ``lure`` compares (the farthest point among them)."""

DOTTED_PATH = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*:[A-Za-z_][A-Za-z0-9_]*$")


@dataclass(frozen=True)
class CaptureContext:
    """What an intruder knows when its capture is inevitable (a plug-in's ``choose`` argument)."""

    time: float
    intruder: int
    intruder_xy: Point
    intruder_speed: float
    """its own speed (the defenders' reference speed is 1)"""
    sensing_radius: float
    defender: int
    defender_xy: Point
    defender_speed: float
    game: GameParams
    """the pair's game (its speed ratio is intruder_speed / defender_speed)"""
    centre: Point
    radius: float
    """the reachable capture set: the closed disc of this centre and radius"""
    farthest: Point
    """the default capture point, the disc's point farthest from the target (the paper's rule)"""
    schedule: tuple[Arrival, ...]
    """the intruders' arrivals still to come, in order (their own schedule)"""
    sequential: bool
    """True: the next arrival appears when the last intruder in play ends (its ``t`` is not used)"""

    def circle_points(self, count: int) -> list[Point]:
        """``count`` equally spaced points of the Apollonius circle, the farthest point first."""
        return capture_set.circle_points(self.game, self.intruder_xy, self.defender_xy, count)

    def contains(self, point: Point) -> bool:
        """Is ``point`` in the reachable capture set?"""
        return capture_set.in_capture_set(self.game, self.intruder_xy, self.defender_xy, point)


@runtime_checkable
class CapturePointRule(Protocol):
    """A plug-in capture-point rule: ``choose(ctx)`` returns a point of ``ctx``'s disc."""

    def choose(self, ctx: CaptureContext) -> Point: ...


def check_capture_point(value: str) -> str:
    """``value`` if it names a rule ('farthest', 'lure' or a dotted path), else ValueError (nothing imported)."""
    if value in CAPTURE_POINTS or (isinstance(value, str) and DOTTED_PATH.match(value)):
        return value
    raise ValueError(
        f"capture_point={value!r}: must be one of {', '.join(CAPTURE_POINTS)} or a dotted path package.module:Class"
    )


def load_plugin(name: str) -> CapturePointRule:
    """The plug-in ``package.module:Class``, constructed without arguments (a class with ``choose``)."""
    mod_name, _, attr = name.partition(":")
    try:
        target = getattr(importlib.import_module(mod_name), attr)
    except (ImportError, AttributeError) as exc:
        raise ValueError(f"capture_point={name!r}: cannot import {attr!r} from {mod_name!r} ({exc})") from exc
    except Exception as exc:  # the plug-in's module failed while it was imported
        raise ValueError(
            f"capture_point={name!r}: importing {mod_name!r} failed ({type(exc).__name__}: {exc})"
        ) from exc
    if not inspect.isclass(target) or not callable(getattr(target, "choose", None)):
        raise ValueError(
            f"capture_point={name!r}: names {type(target).__name__} {attr!r}, not a class with a choose(ctx) "
            "method (nothing was called)"
        )
    try:
        rule: CapturePointRule = cast(CapturePointRule, target())
        return rule
    except TypeError as exc:
        raise ValueError(f"capture_point={name!r}: cannot be constructed without arguments ({exc})") from exc


class CapturePoints:
    """A game's capture-point rule (not built for ``farthest``, which keeps the engine's own path)."""

    def __init__(self, game: Game, name: str, candidates: int) -> None:
        self.game = game
        self.name = name
        self.candidates = candidates
        self.plugin: CapturePointRule | None = None if name in CAPTURE_POINTS else load_plugin(name)

    def circle(self, it: Intruder, d: Defender, xa: Point, xd: Point) -> list[Point]:
        """The candidate points of ``lure`` (and the attacker's capture bins)."""
        return capture_set.circle_points(it.pair_p[d.id], xa, xd, self.candidates)

    def choose(self, it: Intruder, d: Defender, now: float, xa: Point, xd: Point, farthest: Point) -> Point:
        """The rule's capture point of ``it`` chased by ``d`` from this contact (checked for plug-ins)."""
        if self.plugin is None:
            if self.name == "farthest":
                return farthest
            points = self.circle(it, d, xa, xd)
            return points[lure_index(self.game, it, d, now, xa, xd, points)]
        ctx = self.context(it, d, now, xa, xd, farthest)
        try:
            point = self.plugin.choose(ctx)
        except Exception as exc:
            raise ValueError(
                f"capture_point={self.name!r}: choose() failed at t={now!r} for intruder {it.id} "
                f"({type(exc).__name__}: {exc})"
            ) from exc
        return self.checked(point, ctx)

    def checked(self, point: Any, ctx: CaptureContext) -> Point:
        """``point`` as floats if it lies in ``ctx``'s reachable capture set, else ValueError naming the plug-in."""
        try:
            x, y = (float(v) for v in point)
        except (TypeError, ValueError):
            raise ValueError(
                f"capture_point={self.name!r}: choose() returned {point!r} at t={ctx.time!r} for intruder "
                f"{ctx.intruder}: a point is a pair (x, y) of numbers"
            ) from None
        if not capture_set.in_capture_set(ctx.game, ctx.intruder_xy, ctx.defender_xy, (x, y)):
            excess = capture_set.outside_by(ctx.game, ctx.intruder_xy, ctx.defender_xy, (x, y))
            raise ValueError(
                f"capture_point={self.name!r}: the point ({x!r}, {y!r}) chosen at t={ctx.time!r} for intruder "
                f"{ctx.intruder} is outside its reachable capture set, the Apollonius disc of centre "
                f"({ctx.centre[0]!r}, {ctx.centre[1]!r}) and radius {ctx.radius!r} (by {excess:.3g})"
            )
        return (x, y)

    def context(self, it: Intruder, d: Defender, now: float, xa: Point, xd: Point, farthest: Point) -> CaptureContext:
        game = self.game
        pp = it.pair_p[d.id]
        cx, cy, rc = geo.apollonius_circle(pp, xa, xd)
        return CaptureContext(
            now,
            it.id,
            xa,
            it.p.speed_ratio,
            it.p.sensing_radius,
            d.id,
            xd,
            d.speed,
            pp,
            (cx, cy),
            rc,
            farthest,
            tuple(game.schedule[len(game.intruders) :]),
            game.triggered,
        )


# --------------------------------------------------------------------------------------
# lure: the defenders' earliest capture of the next arrival
# --------------------------------------------------------------------------------------


def lure_index(game: Game, it: Intruder, d: Defender, now: float, xa: Point, xd: Point, points: Sequence[Point]) -> int:
    """The candidate (index into ``points``, point 0 the farthest) whose capture makes the defenders'
    earliest capture of the next arrival latest; the first of equals, so 0 unless one is strictly later."""
    values = lure_values(game, it, d, now, xa, xd, points)
    best_k = 0
    for k, value in enumerate(values):
        if value > values[best_k]:
            best_k = k
    return best_k


def lure_values(
    game: Game, it: Intruder, d: Defender, now: float, xa: Point, xd: Point, points: Sequence[Point]
) -> list[float]:
    """Per candidate capture point: the defenders' earliest capture of the next arrival (inf: none can;
    all inf when there is no next arrival)."""
    idx = len(game.intruders)
    if idx >= len(game.schedule):
        return [math.inf] * len(points)  # no next arrival: nothing to lure for
    nxt = game.schedule[idx]
    nu = it.p.speed_ratio
    if game.angle_rule is not None:
        return _adversarial_values(game, it, d, now, xa, xd, points, nxt)
    others = [e for e in game.defenders if e is not d]
    # with a schedule the other defenders do not depend on the point: their best, from their legs
    fixed = (
        math.inf
        if game.triggered
        else min((next_arrival_capture(game, nxt, e, nxt.t) for e in others), default=math.inf)
    )
    values = []
    for point in points:
        t_capture = now + capture_set.capture_run(it.pair_p[d.id], xa, xd, point, nu, d.speed).duration
        # sequential arrivals: the next one appears when the last in play ends, at this capture at the earliest
        t_spawn = t_capture if game.triggered else nxt.t
        value = next_arrival_capture(game, nxt, d, t_spawn, point, t_capture)
        if game.triggered:
            value = min([value, *(next_arrival_capture(game, nxt, e, t_spawn) for e in others)])
        values.append(min(value, fixed))
    return values


def _adversarial_values(
    game: Game, it: Intruder, d: Defender, now: float, xa: Point, xd: Point, points: Sequence[Point], nxt: Arrival
) -> list[float]:
    """`lure_values` when the next angle is chosen at its spawn by the adversarial rule: the intruders
    foresee that choice, the rule's own value (its candidate whose earliest capture is latest) with the
    chasing defender ready where the point and its idle run put it, the others from their current states."""
    from tdsim.engine.spawn_angles import AdversarialAngleRule, ready_state  # imports the game's modules

    rule = game.angle_rule
    if not isinstance(rule, AdversarialAngleRule):
        raise ValueError(
            f"capture_point='lure': the next arrival's angle is chosen at its spawn by {type(rule).__name__}, "
            "which the intruders cannot foresee; lure needs scheduled or adversarial angles"
        )
    p = game.pair_games.params_for(nxt)
    pairs = game.pair_games.pairs(p)
    values = []
    for point in points:
        t_capture = now + capture_set.capture_run(it.pair_p[d.id], xa, xd, point, it.p.speed_ratio, d.speed).duration
        t_spawn = t_capture if game.triggered else nxt.t
        t_ready = max(t_spawn, t_capture)
        ready = [(t_ready, idle_position(game, d, point, t_capture, t_ready), d.speed, pairs[d.id])]
        ready += [(*ready_state(game, e, t_spawn), e.speed, pairs[e.id]) for e in game.defenders if e is not d]
        k = rule.best_index(p, ready, t_spawn)
        values.append(min(rule.capture_time(p, r, k, t_spawn) for r in ready))
    return values


def next_arrival_capture(
    game: Game, nxt: Arrival, d: Defender, t_spawn: float, freed_at: Point | None = None, t_free: float = -math.inf
) -> float:
    """When ``d`` can capture the next arrival, spawning at ``t_spawn``, at the earliest (inf: it cannot),
    by the game's planner.

    ``freed_at``: where ``d`` ends its capture, at ``t_free``; it then follows the game's idle rule
    (`idle_position`) until the arrival. None: ``d`` flies its current legs, holding at their end.
    The defender plans from the later of its free time and the spawn, the intruder having run
    radially since it spawned.
    """
    t_plan = max(t_spawn, t_free)
    xd = d.pos(t_plan) if freed_at is None else idle_position(game, d, freed_at, t_free, t_plan)
    p = game.pair_games.params_for(nxt)
    r = p.spawn_radius - p.speed_ratio * (t_plan - t_spawn)
    if r <= p.target_radius:
        return math.inf  # it breaches before the defender is free
    xa = (r * math.cos(nxt.theta), r * math.sin(nxt.theta))
    plan = plan_of(game, game.pair_games.pairs(p)[d.id], d.speed, xd, xa)
    return math.inf if plan is None else t_plan + plan.tau + plan.capture_duration


def idle_position(game: Game, d: Defender, start: Point, t_start: float, t: float) -> Point:
    """Where ``d``'s idle run from ``start`` at ``t_start`` puts it at ``t`` (`Game._go_idle`'s rule)."""
    if game.idle == "station":
        end = d.station
    else:
        r = math.hypot(*start)
        r_stop = game.r_stop[d.id]
        if r <= r_stop + tolerances.tiny_length(game.p):
            return start
        s = r_stop / r
        end = (start[0] * s, start[1] * s)
    dist = math.hypot(end[0] - start[0], end[1] - start[1])
    if dist <= tolerances.tiny_length(game.p):
        return start
    f = min(1.0, (t - t_start) * d.speed / dist)
    return (start[0] + f * (end[0] - start[0]), start[1] + f * (end[1] - start[1]))


def plan_of(game: Game, pp: GameParams, speed: float, xd: Point, xa: Point) -> eng.Engagement | None:
    """The game's own plan for a defender at ``xd`` against an intruder at ``xa`` (`Game.solve`'s)."""
    from tdsim.engine.game import INTERVAL_SAMPLES  # the game imports this module

    opt = game.opt
    if opt.capturable_set == "interval" and not geo.is_capturable(pp, xd, xa, INTERVAL_SAMPLES):
        return None
    if opt.planner == "safe":
        plan = eng.earliest_engagement(pp, xd, xa, config=opt.planner_config)
    else:
        plan = eng.eq8_engagement(pp, xd, xa)
    return None if plan is None else at_defender_speed(plan, speed)
