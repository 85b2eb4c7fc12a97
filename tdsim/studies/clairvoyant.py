"""The clairvoyant yardstick: the most captures a defender that knows every arrival can make.

The search plays one defender against every arrival (t_j, theta_j) with t_j < H, known in
advance, exactly (closed forms and the game's solver, no time steps). The defender starts at the
centre at t = 0 with speed 1; an intruder runs radially inward at speed nu from the spawn circle
and breaches at t_j + rho_T / nu unless the defender captures it. Value: the number of captures
completed by H. Two decision classes (``motion``):

**``motion="api"``: the best of the strategy API.** Decisions happen at t = 0, at every arrival
and at every capture (the engine's epochs). At a decision the defender either

- **engages** an intruder in its radial run: the earliest sensing-safe engagement from the
  current positions (`tdsim.model.engagement.earliest_engagement`, the planner the game uses;
  from inside the intruder's disc, the contact's own capture), flown to the end: the defender is
  at the capture point at t + tau + capture_duration, and the capture counts if that is <= H. No
  decision is taken while engaged (as in Algorithm 2 with ``replan: capture``); or
- **engages the first intruder by the paper's rule** (``first_intruder``; at the first arrival
  only, intruder 0): fly to its closest reachable engagement point and wait there
  (`tdsim.model.engagement.first_intruder_engagement`, as the engine's default first-intruder
  rule); the contact, planned or earlier where the wait is sensed first, is decided by the game's
  rule for a target: a capture ends the move at the capture point, a breach or escape run ends it
  at the contact (the defender decides again there); or
- **waits** until the next arrival: holds still (``"hold"`` in ``waits``), or flies the engine's
  idle run, radially toward the centre at speed 1, stopping at a radius of ``idle_radii`` and
  holding there (holding where it already is when inside that radius; ``"idle"`` in ``waits``).

``idle_radii``: default the guaranteed radius (the engine's ``idle_stop: guaranteed``) for api;
for free, the guaranteed radius and every multiple of rho_A from 0 to the capture circle's radius
(the engine's ``idle_stop: center`` and ``idle_stop: radius`` at those radii, the study's sweep).
``first_intruder``: default False for api, True for free.

**``motion="free"``: flying ahead of arrivals.** Every decision of the api class, plus, at each
decision at time t, **wait-ahead** moves: for an intruder k not yet decided (and not in contact
with the defender) that passes the reach test below and is either in its radial run or among the
next ``ahead`` arrivals after t (default 1; None: every later arrival), and each waiting point
w_k(r) = r u(theta_k) of its ray, fly straight to w_k(r) at speed 1 and hold there, engaging k.
The move lasts until the next decision: the next arrival (the defender is then wherever its
flight has taken it, and decides again: going on toward the same point is one of its options), or
a contact with k if k is in its radial run and senses the defender first. Such a contact is
played by the game's rule for a target's contact (`tdsim.model.geometry.classify_contact`): a
capture ends the move at the capture point at the contact time + the chase's duration (counted if
<= H). Not in the class: a move whose contact with k would be a breach or escape or only grazes
k's disc (approach speed below 1e-6, which the game might not count as a contact), and a move
during which k breaches (or the horizon comes) before any contact or later arrival (it gains
nothing and leaves no decision). At k's own arrival the defender may also engage it from where it
waits with the game's planner (an api decision). The radii r are ``waiting_points``: n (an int,
default 3) radii evenly spaced from max(0, guaranteed radius) to spawn_radius - rho_A (beyond it
the intruder would sense the defender as it spawns), both ends included, or an explicit sequence
of radii in [0, spawn_radius - rho_A]; for an intruder already in its run only the points more
than rho_A ahead of it are used. Refining nests the class when the grids nest (n - 1 dividing
m - 1) or ``ahead`` grows: the optimum then never drops. With the same ``waits``, ``idle_radii``,
``first_intruder`` and ``contacts``, ``free`` contains every plan of ``api`` (its children are
api's plus the wait-ahead moves), so free >= api; the defaults nest too. The search adds the
chain bound (`capture_chain_bound`) from the node's state as a second admissible bound.

**Non-target contacts** (``contacts``): in the game a defender coming within rho_A of an
intruder it is not after starts a full-information phase against the wrong defender.
``"play"`` (the default) plays it exactly as the game does (`tdsim.studies.clairvoyant_contacts`,
with the engine's kernels, rule and tolerances): at each entry into the disc (deeper than the
engine's graze tolerance) the game's rule for a non-target decides; a breach run ends that
intruder's play (it can no longer be captured), otherwise it resumes its radial run and stays in
contact while the defender is inside its disc, and a later entry is a new contact. The search's
state carries the intruders decided (captured or put on a breach run) and those in contact, so
every plan it returns is a play of the game: the api class's plans, played by the engine through
a strategy that makes the same decisions, capture what the search says (tested). ``"ignore"``
(the historical simplified game) does not look at them, so its plans need not be valid in the
game; ``"reject"`` drops every move whose flown legs, wait or chase come within rho_A of any
other intruder in its radial run (grazing included): a subset of ``"play"``'s plans.

What the classes contain: every play of a single defender in the engine with the default game
rules (``replan: capture``, the sensing-safe planner, ``non_target_escape: resume``, ``breach_run:
rational``, the paper's first-intruder rule or none) whose strategy chooses among the capturable
intruders at its epochs and whose idle run stops at one of ``idle_radii`` (Earliest Breach, the
declining threshold, rollout, the linear scorer at the study's radii) is a plan of the api class
with ``first_intruder=True``, so of the free class with its defaults: an exact optimum of either
is never below such a policy on the same arrivals (up to ties decided by rounding at 1e-9).

**The search** is depth-first branch and bound: the bound at a node is its captures plus the
intruders still undecided that pass the necessary reach test (`_reachable`): to capture
intruder j at all, the defender must come within rho_A of it (a contact) while it is still at
radius >= r_min = r_T + nu rho_A / (1 + nu) (below that every contact breaches, since the
Apollonius disc then meets the target) and no later than H (the capture must end by H). The
intruder reaches r_min at D_j = t_j + (r_T + rho_T - r_min) / nu; with s* = min(D_j, H), a
contact at some s <= s* from position x at time t needs |x - P_j(s)| <= s - t + rho_A, and
since |x - P_j(s)| - s decreases in s (the intruder is slower than the defender) the test at
s = s* is necessary, whatever the motion. The bound counts each intruder that passes as one
capture, so it never under-estimates (admissible); the search is exact within its class.
`brute_force` walks the same tree without pruning, and the tests compare the two.

What the yardstick is not: a proof about every motion of the game. Plans are solved once from
the state the sequence produces (the online game re-plans when a plan is sensed early); waiting
points off the rays, idle stops off ``idle_radii`` and waits that end between epochs are outside
the class.
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import NamedTuple

from tdsim.model import geometry as geo
from tdsim.model import tolerances
from tdsim.model.arrivals import Arrival
from tdsim.model.capture_rate_bound import capture_chain_bound
from tdsim.model.engagement import Leg, earliest_engagement, first_intruder_engagement
from tdsim.model.geometry import Point
from tdsim.model.params import GameParams
from tdsim.studies.clairvoyant_contacts import RadialRun, first_entry, play_flight

WAITS = ("idle", "hold")
"""The waiting primitives: the engine's idle run to the guaranteed radius, or hold still."""

MOTIONS = ("api", "free")
"""The decision classes of the module docstring."""

CONTACTS = ("play", "ignore", "reject")
"""What the search does with a move that meets another intruder's sensing disc."""


class WaitAt(NamedTuple):
    """A wait-ahead decision: fly to ``point`` on intruder ``intruder``'s ray and hold there."""

    intruder: int
    point: Point


class FirstIntruder(NamedTuple):
    """The paper's first-intruder rule: fly to the closest engagement point of ``intruder``, then wait."""

    intruder: int


class IdleTo(NamedTuple):
    """An idle run toward the centre that stops at radius ``stop`` (other than the guaranteed radius)."""

    stop: float


Decision = int | str | WaitAt | IdleTo | FirstIntruder


class Capture(NamedTuple):
    """One capture of a plan: the intruder, its contact time and its capture time."""

    intruder: int
    contact: float
    time: float


class _Child(NamedTuple):
    t: float
    x: Point
    done: frozenset[int]
    inside: frozenset[int]
    gain: int
    decision: Decision
    legs: tuple[Leg, ...]
    capture: Capture | None


@dataclass
class SearchResult:
    """The best number of captures and a sequence that achieves it.

    ``proven``: the search finished (the value is the optimum); False when ``time_limit`` cut it
    (then ``captures`` is the best found and ``bound`` an upper bound on the optimum).
    ``plan``: the decisions of the best sequence: (decision time, intruder index, a wait name or
    a `WaitAt`). ``path``: the defender's flown legs in absolute time, from t = 0 to its last
    decision's end; ``captured``: the plan's captures, in order.
    """

    captures: int
    bound: int
    proven: bool
    nodes: int
    solves: int
    seconds: float
    plan: list[tuple[float, Decision]] = field(default_factory=list)
    path: list[Leg] = field(default_factory=list)
    captured: list[Capture] = field(default_factory=list)


def _path_to(x: Point, w: Point, t: float, t_end: float) -> tuple[Leg, ...]:
    """Fly straight from x (at t) to w at speed 1, then hold there, until t_end."""
    dist = math.hypot(w[0] - x[0], w[1] - x[1])
    if dist <= 0.0:
        return (Leg(t, t_end, x[0], x[1], x[0], x[1], 0.0, 0.0),)
    vx, vy = (w[0] - x[0]) / dist, (w[1] - x[1]) / dist
    if t + dist >= t_end:
        s = t_end - t
        return (Leg(t, t_end, x[0], x[1], x[0] + vx * s, x[1] + vy * s, vx, vy),)
    return (Leg(t, t + dist, x[0], x[1], w[0], w[1], vx, vy), Leg(t + dist, t_end, w[0], w[1], w[0], w[1], 0.0, 0.0))


def _cut(legs: tuple[Leg, ...], t_end: float) -> tuple[Leg, ...]:
    """The legs up to t_end (the leg running at t_end ends there)."""
    out: list[Leg] = []
    for leg in legs:
        if leg.t0 >= t_end and out:
            break
        if leg.t1 <= t_end:
            out.append(leg)
        else:
            p = leg.position(t_end)
            out.append(Leg(leg.t0, t_end, leg.x0, leg.y0, p[0], p[1], leg.vx, leg.vy))
            break
    return tuple(out)


class _Instance:
    """One trial's arrivals, the decision class and the counters of the search."""

    def __init__(
        self,
        params: GameParams,
        arrivals: Sequence[Arrival],
        horizon: float,
        waits: tuple[str, ...] = ("idle",),
        motion: str = "api",
        contacts: str | None = None,
        waiting_points: int | Sequence[float] | None = None,
        ahead: int | None = 1,
        idle_radii: Sequence[float] | None = None,
        first_intruder: bool | None = None,
    ) -> None:
        bad = [w for w in waits if w not in WAITS]
        if bad or not waits:
            raise ValueError(f"waits={waits!r}: give one or more of {', '.join(WAITS)}")
        self.waits = waits
        if not (math.isfinite(horizon) and horizon > 0):
            raise ValueError(f"horizon={horizon!r}: must be a finite number > 0")
        if motion not in MOTIONS:
            raise ValueError(f"motion={motion!r}: give one of {', '.join(MOTIONS)}")
        if contacts is None:
            contacts = "play"
        if contacts not in CONTACTS:
            raise ValueError(f"contacts={contacts!r}: give one of {', '.join(CONTACTS)}")
        self.motion, self.contacts, self.reject = motion, contacts, contacts == "reject"
        self.p = params
        self.horizon = horizon
        self.t = [a.t for a in arrivals if a.t < horizon]
        self.theta = [a.theta for a in arrivals if a.t < horizon]
        self.n = len(self.t)
        self.unit = [(math.cos(th), math.sin(th)) for th in self.theta]
        nu, rt, rho_a = params.speed_ratio, params.target_radius, params.sensing_radius
        self.breach = [t + params.tsr_width / nu for t in self.t]
        self.r_min = rt + nu * rho_a / (1.0 + nu)
        self.reach_deadline = [t + (params.spawn_radius - self.r_min) / nu for t in self.t]
        self.r_stop = max(0.0, params.guaranteed_radius)
        self.runs = [RadialRun(t, u, b) for t, u, b in zip(self.t, self.unit, self.breach, strict=True)]
        self.radii = self._radii(waiting_points)
        self.idle_radii = self._idle_radii(idle_radii)
        if first_intruder is not None and not isinstance(first_intruder, bool):
            raise ValueError(f"first_intruder={first_intruder!r}: give True, False or None (the motion's default)")
        self.first_intruder = motion == "free" if first_intruder is None else first_intruder
        if ahead is not None and (isinstance(ahead, bool) or not isinstance(ahead, int) or ahead < 0):
            raise ValueError(f"ahead={ahead!r}: give a count >= 0 of future arrivals, or None for all")
        self.ahead = ahead
        self.test_engagements = True
        """Skip engagements of intruders failing the reach test (a pure speed-up: they have none)."""
        self.solves = 0
        self.nodes = 0

    def _radii(self, waiting_points: int | Sequence[float] | None) -> list[float]:
        top = self.p.spawn_radius - self.p.sensing_radius
        if self.motion == "api":
            if waiting_points is not None:
                raise ValueError(f"waiting_points={waiting_points!r}: only motion='free' has waiting points")
            return []
        if waiting_points is None:
            waiting_points = 3
        if isinstance(waiting_points, bool):
            raise ValueError(f"waiting_points={waiting_points!r}: give a count >= 1 or a sequence of radii")
        if isinstance(waiting_points, int):
            if waiting_points < 1:
                raise ValueError(f"waiting_points={waiting_points!r}: the count must be >= 1")
            lo = min(self.r_stop, top)
            if waiting_points == 1:
                return [lo]
            return [lo + (top - lo) * i / (waiting_points - 1) for i in range(waiting_points)]
        hint = "give a count >= 1 (an integer) or a sequence of radii"
        return sorted(set(_radii("waiting_points", waiting_points, top, "spawn_radius - sensing_radius", hint)))

    def _idle_radii(self, idle_radii: Sequence[float] | None) -> list[float]:
        """The stop radii of the idle run, the guaranteed radius first when it is one of them."""
        top = self.p.capture_radius
        if idle_radii is None:
            if self.motion == "api":
                return [self.r_stop]
            grid = [k * self.p.sensing_radius for k in range(int(top / self.p.sensing_radius + 1e-9) + 1)]
            return [self.r_stop, *(r for r in grid if r != self.r_stop)]
        radii = _radii("idle_radii", idle_radii, top, "capture_radius", "give a sequence of radii")
        rest = sorted(set(radii) - {self.r_stop})
        return [self.r_stop, *rest] if self.r_stop in radii else rest

    def position(self, j: int, t: float) -> Point:
        r = self.p.spawn_radius - self.p.speed_ratio * (t - self.t[j])
        return (r * math.cos(self.theta[j]), r * math.sin(self.theta[j]))

    def _reachable(self, j: int, t: float, x: Point) -> bool:
        """The necessary reach test of the module docstring (1e-9 of slack against rounding)."""
        s = min(self.reach_deadline[j], self.horizon)
        if s < t:
            return False
        px, py = self.position(j, s)
        return math.hypot(x[0] - px, x[1] - py) <= s - t + self.p.sensing_radius + 1e-9

    def bound(self, t: float, x: Point, done: frozenset[int]) -> int:
        return sum(1 for j in range(self.n) if j not in done and self.breach[j] > t and self._reachable(j, t, x))

    def chain_bound(self, t: float, x: Point, done: frozenset[int]) -> int:
        """The chain upper bound (`capture_chain_bound`) of the undecided intruders still in play,
        from the defender at x at time t: the times shifted by -t (an intruder already in its run
        has a negative arrival time), valid for any motion at speed <= 1."""
        rest = [Arrival(self.t[j] - t, self.theta[j]) for j in range(self.n) if j not in done and self.breach[j] > t]
        if not rest:
            return 0
        return capture_chain_bound(self.p, rest, self.horizon - t, start=x).captures

    def first_contact(self, legs: Sequence[Leg], j: int) -> float | None:
        """The first time the legs come within rho_A of intruder j in its radial run, or None."""
        nu, a = self.p.speed_ratio, self.p.sensing_radius
        ux, uy = self.unit[j]
        for leg in legs:
            lo, hi = max(leg.t0, self.t[j]), min(leg.t1, self.breach[j])
            if hi < lo:
                continue
            d = leg.position(lo)
            ia = self.position(j, lo)
            v = leg.velocity
            s = geo.first_contact_time((d[0] - ia[0], d[1] - ia[1]), (v[0] + nu * ux, v[1] + nu * uy), a, hi - lo)
            if s is not None:
                return lo + s
        return None

    def _enters(self, legs: Sequence[Leg], k: int, hit: float) -> bool:
        """Does the defender cross into intruder k's disc at ``hit`` (approach speed >= 1e-6), rather
        than graze it? The engine counts only contacts deeper than its length tolerance."""
        leg = next((g for g in legs if g.t0 <= hit < g.t1), legs[-1])
        d, p = leg.position(hit), self.position(k, hit)
        v, u, nu = leg.velocity, self.unit[k], self.p.speed_ratio
        rel, rel_v = (d[0] - p[0], d[1] - p[1]), (v[0] + nu * u[0], v[1] + nu * u[1])
        return (rel[0] * rel_v[0] + rel[1] * rel_v[1]) / max(math.hypot(*rel), 1e-300) <= -1e-6

    def meets_other(self, legs: Sequence[Leg], target: int | None, done: frozenset[int]) -> bool:
        """Do the legs meet the sensing disc of an intruder other than ``target`` (reject mode)?"""
        if not self.reject or not legs:
            return False
        t0, t1 = legs[0].t0, legs[-1].t1
        for j in range(self.n):
            if j == target or j in done or self.t[j] > t1 or self.breach[j] <= t0:
                continue
            if self.first_contact(legs, j) is not None:
                return True
        return False

    def flown(
        self, legs: Sequence[Leg], target: int | None, done: frozenset[int], inside: frozenset[int]
    ) -> tuple[frozenset[int], frozenset[int]] | None:
        """What a move's legs do to the intruders other than ``target`` (module docstring, ``contacts``):
        (the decided intruders after it, those in contact at its end), or None when the move is not in the class."""
        if self.contacts == "ignore":
            return done, frozenset()
        if self.contacts == "reject":
            return None if self.meets_other(legs, target, done) else (done, frozenset())
        runs = {j: self.runs[j] for j in range(self.n) if j != target and j not in done}
        out = play_flight(self.p, legs, runs, inside)
        if out is None:
            return None
        return done | out.lost, out.inside

    def children(self, t: float, x: Point, done: frozenset[int], inside: frozenset[int]) -> list[_Child]:
        """Every option at a decision: (time, position, decided, captures gained, decision, legs, capture)."""
        out: list[_Child] = []
        alive = [j for j in range(self.n) if j not in done and self.t[j] <= t < self.breach[j]]
        alive.sort(key=lambda j: (self.breach[j], j))  # Earliest Breach first: good incumbents early
        if self.first_intruder and self.n and t == self.t[0] and 0 not in done:
            out += self._first_rule(t, x, done, inside)
        for j in alive:
            if self.test_engagements and not self._reachable(j, t, x):
                continue
            self.solves += 1
            e = earliest_engagement(self.p, x, self.position(j, t))
            if e is None:
                continue
            t_c = t + e.capture_time
            if t_c <= self.horizon:
                t_e = t + e.tau
                legs = tuple(leg.shifted(t) for leg in e.legs)
                chase = Leg(t_e, t_c, e.point[0], e.point[1], e.capture_point[0], e.capture_point[1])
                legs = (*legs, chase)
                after = self.flown(legs, j, done, inside)
                if after is None:
                    continue
                out.append(_Child(t_c, e.capture_point, after[0] | {j}, after[1], 1, j, legs, Capture(j, t_e, t_c)))
        later = [tj for tj in self.t if tj > t]
        t_next = later[0] if later else math.inf
        if self.motion == "free":
            out += self._wait_ahead(t, x, done, inside, t_next)
        if later:
            out += self._idle(t, x, done, inside, t_next)
        return out

    def _first_rule(self, t: float, x: Point, done: frozenset[int], inside: frozenset[int]) -> list[_Child]:
        """The engine's first-intruder rule at the first arrival (module docstring): its plan flown as the
        engine flies it, the contact (planned, or earlier where the plan is sensed early) decided by the
        game's rule for a target."""
        self.solves += 1
        e = first_intruder_engagement(self.p, x, self.position(0, t))
        if e is None:
            return []
        legs = tuple(leg.shifted(t) for leg in e.legs)
        if e.method == "contact":
            hit, xd = t, x
        else:
            t_plan = t + e.tau
            early = first_entry(self.p, legs, self.runs[0], t, t_plan)
            if early < t_plan - tolerances.time_tol(self.p, t_plan):
                hit = early
                legs = _cut(legs, hit)
                xd = legs[-1].position(hit)
            else:
                hit, xd = t_plan, e.point
        res = geo.classify_contact(self.p, self.position(0, hit), xd, tolerances.tangency_tol(self.p, hit))
        t_c = hit + res.duration
        if res.outcome == "capture":
            if t_c > self.horizon:
                return []
            legs = (*legs, Leg(hit, t_c, xd[0], xd[1], res.point[0], res.point[1]))
        after = self.flown(legs, 0, done, inside)
        if after is None:
            return []
        if res.outcome != "capture":  # a breach or escape run: the defender decides again at the contact
            return [_Child(hit, xd, after[0] | {0}, after[1], 0, FirstIntruder(0), legs, None)]
        return [_Child(t_c, res.point, after[0] | {0}, after[1], 1, FirstIntruder(0), legs, Capture(0, hit, t_c))]

    def _idle(self, t: float, x: Point, done: frozenset[int], inside: frozenset[int], t_next: float) -> list[_Child]:
        """The waits until the next arrival: hold still, or the idle run toward the centre stopping at each
        of ``idle_radii`` (holding where it is already inside the stop); one child per distinct flight."""
        r = math.hypot(*x)
        moves: list[tuple[Decision, Point]] = []
        if "hold" in self.waits:
            moves.append(("hold", x))
        if "idle" in self.waits:
            for stop in self.idle_radii:
                if r <= stop + 1e-12:
                    moves.append(("hold", x))
                else:
                    s = max(stop, r - (t_next - t)) / r
                    moves.append(("idle" if stop == self.r_stop else IdleTo(stop), (x[0] * s, x[1] * s)))
        out: list[_Child] = []
        seen: set[Point] = set()
        for decision, end in moves:
            if end in seen:
                continue  # the same flight as an earlier stop's (neither stop reached by the next arrival)
            seen.add(end)
            if decision == "hold":
                legs: tuple[Leg, ...] = (Leg(t, t_next, x[0], x[1], x[0], x[1], 0.0, 0.0),)
            else:
                legs = _path_to(x, (x[0] * self._stop_of(decision) / r, x[1] * self._stop_of(decision) / r), t, t_next)
            after = self.flown(legs, None, done, inside)
            if after is not None:
                out.append(_Child(t_next, end, after[0], after[1], 0, decision, legs, None))
        return out

    def _stop_of(self, decision: Decision) -> float:
        return decision.stop if isinstance(decision, IdleTo) else self.r_stop

    def _wait_ahead(
        self, t: float, x: Point, done: frozenset[int], inside: frozenset[int], t_next: float
    ) -> list[_Child]:
        """The wait-ahead moves of the module docstring, one per (intruder, waiting point)."""
        out: list[_Child] = []
        seen: set[tuple[float, Point, frozenset[int], frozenset[int]]] = set()
        rho_a = self.p.sensing_radius
        future = [k for k in range(self.n) if self.t[k] > t and k not in done]
        allowed = set(future if self.ahead is None else future[: self.ahead])
        for k in range(self.n):
            if k in done or k in inside or self.breach[k] <= t or not self._reachable(k, t, x):
                continue  # (from inside k's disc, engaging k is an api decision: the contact's capture)
            arrived = self.t[k] <= t
            if not arrived and k not in allowed:
                continue
            r_k = math.hypot(*self.position(k, t)) if arrived else math.inf
            for r in self.radii:
                if r >= r_k - rho_a:
                    continue  # not ahead of the intruder
                w = (r * self.unit[k][0], r * self.unit[k][1])
                # a later arrival bounds the move of an intruder still to come (t_next <= t_k)
                end = min(t_next, self.breach[k]) if arrived else t_next
                legs = _path_to(x, w, t, end)
                hit = self.first_contact(legs, k) if arrived else None
                if hit is None:
                    if end != t_next:
                        continue  # the intruder breaches before any decision: no gain
                    after = self.flown(legs, k, done, inside)
                    if after is None:
                        continue
                    child = _Child(t_next, legs[-1].position(t_next), *after, 0, WaitAt(k, w), legs, None)
                else:
                    if not self._enters(legs, k, hit):
                        continue  # a grazing touch: the game would not count it as a contact
                    legs = _cut(legs, hit)
                    xd, xa = legs[-1].position(hit), self.position(k, hit)
                    res = geo.classify_contact(self.p, xa, xd)
                    t_c = hit + res.duration
                    if res.outcome != "capture" or t_c > self.horizon:
                        continue
                    legs = (*legs, Leg(hit, t_c, xd[0], xd[1], res.point[0], res.point[1]))
                    after = self.flown(legs, k, done, inside)
                    if after is None:
                        continue
                    child = _Child(
                        t_c, res.point, after[0] | {k}, after[1], 1, WaitAt(k, w), legs, Capture(k, hit, t_c)
                    )
                state = (child.t, child.x, child.done, child.inside)
                if state in seen:
                    continue
                seen.add(state)
                out.append(child)
        return out


def _radii(name: str, values: object, top: float, span: str, hint: str) -> list[float]:
    """``values`` as radii in [0, ``top``] (a sequence of numbers, one at least), else a ValueError naming
    ``name``, the value and the rule (``span`` names ``top``, ``hint`` says what to give)."""
    if isinstance(values, str) or not isinstance(values, Sequence):
        raise ValueError(f"{name}={values!r}: {hint}")
    if any(isinstance(r, bool) or not isinstance(r, (int, float)) for r in values):
        raise ValueError(f"{name}={list(values)!r}: every radius must be a number")
    radii = [float(r) for r in values]
    if not radii or any(not (math.isfinite(r) and 0.0 <= r <= top) for r in radii):
        raise ValueError(f"{name}={list(values)!r}: radii must be in [0, {span}] = [0, {top:g}] (one at least)")
    return radii


def clairvoyant(
    params: GameParams,
    arrivals: Sequence[Arrival],
    horizon: float,
    *,
    motion: str = "api",
    waits: tuple[str, ...] = ("idle",),
    contacts: str | None = None,
    waiting_points: int | Sequence[float] | None = None,
    ahead: int | None = 1,
    idle_radii: Sequence[float] | None = None,
    first_intruder: bool | None = None,
    time_limit: float | None = None,
) -> SearchResult:
    """The most captures of a clairvoyant decision class (module docstring) by branch and bound.

    ``motion``: "api" (the default: the best of the strategy API) or "free" (adds the wait-ahead
    moves at ``waiting_points``, default 3, for the intruders in their run and the next ``ahead``
    arrivals, default 1). ``contacts``: "play" (the default: the game's rule), "ignore" or
    "reject" non-target contacts. ``idle_radii`` (the idle run's stops) and ``first_intruder``
    (the paper's first-intruder rule offered at the first arrival): defaults of the module
    docstring, per motion. Nodes that repeat a state already searched (same time, position,
    undecided intruders still in play and those in contact, as happens when different orders of
    holds meet) are searched once: ``memo`` maps a state to the most captures its subtree was
    shown to allow (exact, or a bound it did not beat).
    ``time_limit`` (seconds): stop early; the result says whether it is proven optimal.
    """
    inst = _Instance(
        params, arrivals, horizon, waits, motion, contacts, waiting_points, ahead, idle_radii, first_intruder
    )
    start = _time.perf_counter()
    best_captures = 0
    best_steps: list[tuple[float, _Child]] = []
    cut = False
    memo: dict[tuple[float, Point, frozenset[int], frozenset[int]], int] = {}

    def key(
        t: float, x: Point, done: frozenset[int], inside: frozenset[int]
    ) -> tuple[float, Point, frozenset[int], frozenset[int]]:
        # only the undecided intruders that can still matter: arrived or arriving, not yet breached
        play = frozenset(j for j in range(inst.n) if j not in done and inst.breach[j] > t)
        return (t, x, play, inside & play)

    def dfs(
        t: float, x: Point, done: frozenset[int], inside: frozenset[int], got: int, steps: list[tuple[float, _Child]]
    ) -> int:
        """Search below a node; returns an upper bound on the captures its subtree adds (exact when
        the subtree was searched to the end without a cut)."""
        nonlocal best_captures, best_steps, cut
        inst.nodes += 1
        if got > best_captures:
            best_captures, best_steps = got, list(steps)
        k = key(t, x, done, inside)
        bound = min(inst.bound(t, x, done), memo.get(k, inst.n))
        if got + bound <= best_captures:
            return bound
        if inst.motion == "free":
            bound = min(bound, inst.chain_bound(t, x, done))
            if got + bound <= best_captures:
                memo[k] = min(memo.get(k, inst.n), bound)
                return bound
        if time_limit is not None and _time.perf_counter() - start > time_limit:
            cut = True
            return bound
        most = 0
        for child in inst.children(t, x, done, inside):
            steps.append((t, child))
            most = max(most, child.gain + dfs(child.t, child.x, child.done, child.inside, got + child.gain, steps))
            steps.pop()
        # 'most' is exact where no child was pruned, and otherwise at most the pruned children's
        # bounds, which never exceed what they could add: an upper bound either way
        memo[k] = min(memo.get(k, inst.n), most)
        return most

    dfs(0.0, (0.0, 0.0), frozenset(), frozenset(), 0, [])
    root = inst.bound(0.0, (0.0, 0.0), frozenset())
    if inst.motion == "free":
        root = min(root, inst.chain_bound(0.0, (0.0, 0.0), frozenset()))
    bound = best_captures if not cut else max(best_captures, root)
    return SearchResult(
        best_captures,
        bound,
        not cut,
        inst.nodes,
        inst.solves,
        _time.perf_counter() - start,
        [(t, c.decision) for t, c in best_steps],
        [leg for _, c in best_steps for leg in c.legs],
        [c.capture for _, c in best_steps if c.capture is not None],
    )


def brute_force(
    params: GameParams,
    arrivals: Sequence[Arrival],
    horizon: float,
    waits: tuple[str, ...] = ("idle",),
    *,
    motion: str = "api",
    contacts: str | None = None,
    waiting_points: int | Sequence[float] | None = None,
    ahead: int | None = 1,
    idle_radii: Sequence[float] | None = None,
    first_intruder: bool | None = None,
) -> int:
    """The same optimum by walking every sequence of the decision tree (no bound; tiny instances).

    The reach test stays only where it is part of the class (which intruders a wait-ahead move
    may wait for); engagements are offered without it.
    """
    inst = _Instance(
        params, arrivals, horizon, waits, motion, contacts, waiting_points, ahead, idle_radii, first_intruder
    )
    inst.test_engagements = False

    def walk(t: float, x: Point, done: frozenset[int], inside: frozenset[int]) -> int:
        return max((c.gain + walk(c.t, c.x, c.done, c.inside) for c in inst.children(t, x, done, inside)), default=0)

    return walk(0.0, (0.0, 0.0), frozenset(), frozenset())
