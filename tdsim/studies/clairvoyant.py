"""The clairvoyant yardstick: the most captures a defender that knows every arrival can make.

The search plays a *simplified* game on a small horizon H, exactly (no time steps):

* The defender starts at the centre at t = 0 with speed 1 and knows every arrival (t_j, theta_j)
  with t_j < H in advance.
* An intruder runs radially inward at speed nu from the spawn circle and breaches at
  t_j + rho_T / nu unless the defender engages it; intruders the defender does not engage
  never react to it (**no non-target contacts**: in the game a non-target contact can bend a
  run into a breach or escape run or start a capture the strategy did not ask for).
* Decisions happen at t = 0, at every arrival and at every capture (the engine's epochs). At a
  decision the defender either
  - **engages** an intruder in its radial run: the earliest sensing-safe engagement from the
    current positions (`tdsim.model.engagement.earliest_engagement`, the planner the game uses),
    flown to the end: the defender is at the capture point at t + tau + capture_duration, and
    the capture counts if that is <= H. No decision is taken while engaged (as in Algorithm 2
    with ``replan: capture``); or
  - **waits** until the next arrival, on the engine's idle run toward the centre that stops at
    the guaranteed radius (``idle``, the default) or holding still (``hold``); ``waits`` names
    which of them the search may use.
* Value: the number of captures completed by H.

The optimum over this decision tree is found by depth-first branch and bound: the bound at a
node is its captures plus the intruders still undecided that pass the necessary reach test
(`_reachable`): to capture intruder j at all, the defender must come within rho_A of it (a
contact) while it is still at radius >= r_min = r_T + nu rho_A / (1 + nu) (below that every
contact breaches, since the Apollonius disc then meets the target) and no later than H (the
capture must end by H). The intruder reaches r_min at D_j = t_j + (r_T + rho_T - r_min) / nu;
with s* = min(D_j, H), a contact at some s <= s* from position x at time t needs
|x - P_j(s)| <= s - t + rho_A, and since |x - P_j(s)| - s decreases in s (the intruder is
slower than the defender) the test at s = s* is necessary. The bound counts each intruder that
passes as one capture, so it never under-estimates (admissible); `brute_force` walks the same
tree without the test and without pruning, and the tests compare the two.

Differences from the game's physics (why this is a yardstick of the decision class, not a
proof about the game): non-target contacts are ignored (above); the online game re-plans when a
plan is sensed early, here plans are solved once from the state the sequence produces; the
first intruder is engaged by the same primitive, not the paper's closest-point-then-wait rule.
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Sequence
from dataclasses import dataclass, field

from tdsim.model.arrivals import Arrival
from tdsim.model.engagement import earliest_engagement
from tdsim.model.geometry import Point
from tdsim.model.params import GameParams

WAITS = ("idle", "hold")
"""The waiting primitives: the engine's idle run to the guaranteed radius, or hold still."""

_Child = tuple[float, Point, frozenset[int], int, int | str]


@dataclass
class SearchResult:
    """The best number of captures and a sequence that achieves it.

    ``proven``: the search finished (the value is the optimum); False when ``time_limit`` cut it
    (then ``captures`` is the best found and ``bound`` an upper bound on the optimum).
    ``plan``: the decisions of the best sequence: (decision time, intruder index or a wait name).
    """

    captures: int
    bound: int
    proven: bool
    nodes: int
    solves: int
    seconds: float
    plan: list[tuple[float, int | str]] = field(default_factory=list)


class _Instance:
    """One trial's arrivals with the engagement cache of the search."""

    def __init__(
        self, params: GameParams, arrivals: Sequence[Arrival], horizon: float, waits: tuple[str, ...] = ("idle",)
    ) -> None:
        bad = [w for w in waits if w not in WAITS]
        if bad or not waits:
            raise ValueError(f"waits={waits!r}: give one or more of {', '.join(WAITS)}")
        self.waits = waits
        if not (math.isfinite(horizon) and horizon > 0):
            raise ValueError(f"horizon={horizon!r}: must be a finite number > 0")
        self.p = params
        self.horizon = horizon
        self.t = [a.t for a in arrivals if a.t < horizon]
        self.theta = [a.theta for a in arrivals if a.t < horizon]
        self.n = len(self.t)
        nu, rt, rho_a = params.speed_ratio, params.target_radius, params.sensing_radius
        self.breach = [t + params.tsr_width / nu for t in self.t]
        self.r_min = rt + nu * rho_a / (1.0 + nu)
        self.reach_deadline = [t + (params.spawn_radius - self.r_min) / nu for t in self.t]
        self.r_stop = max(0.0, params.guaranteed_radius)
        self.solves = 0
        self.nodes = 0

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

    def children(self, t: float, x: Point, done: frozenset[int]) -> list[_Child]:
        """(time, position, decided, captures gained, decision) of every option at a decision."""
        out: list[_Child] = []
        alive = [j for j in range(self.n) if j not in done and self.t[j] <= t < self.breach[j]]
        alive.sort(key=lambda j: (self.breach[j], j))  # Earliest Breach first: good incumbents early
        for j in alive:
            if not self._reachable(j, t, x):
                continue
            self.solves += 1
            e = earliest_engagement(self.p, x, self.position(j, t))
            if e is None:
                continue
            t_c = t + e.capture_time
            if t_c <= self.horizon:
                out.append((t_c, e.capture_point, done | {j}, 1, j))
        later = [tj for tj in self.t if tj > t]
        if later:
            t_next = later[0]
            r = math.hypot(*x)
            if "hold" in self.waits or r <= self.r_stop + 1e-12:
                out.append((t_next, x, done, 0, "hold"))
            if "idle" in self.waits and r > self.r_stop + 1e-12:
                s = max(self.r_stop, r - (t_next - t)) / r
                out.append((t_next, (x[0] * s, x[1] * s), done, 0, "idle"))
        return out


def clairvoyant(
    params: GameParams,
    arrivals: Sequence[Arrival],
    horizon: float,
    *,
    waits: tuple[str, ...] = ("idle",),
    time_limit: float | None = None,
) -> SearchResult:
    """The most captures of the clairvoyant decision class (module docstring) by branch and bound.

    Nodes that repeat a state already searched (same time, position and undecided intruders still
    in play, as happens when different orders of holds meet) are searched once: ``memo`` maps a
    state to the most captures its subtree was shown to allow (exact, or a bound it did not beat).
    ``time_limit`` (seconds): stop early; the result says whether it is proven optimal.
    """
    inst = _Instance(params, arrivals, horizon, waits)
    start = _time.perf_counter()
    best_captures = 0
    best_plan: list[tuple[float, int | str]] = []
    cut = False
    memo: dict[tuple[float, Point, frozenset[int]], int] = {}

    def key(t: float, x: Point, done: frozenset[int]) -> tuple[float, Point, frozenset[int]]:
        # only the undecided intruders that can still matter: arrived or arriving, not yet breached
        return (t, x, frozenset(j for j in range(inst.n) if j not in done and inst.breach[j] > t))

    def dfs(t: float, x: Point, done: frozenset[int], got: int, plan: list[tuple[float, int | str]]) -> int:
        """Search below a node; returns an upper bound on the captures its subtree adds (exact when
        the subtree was searched to the end without a cut)."""
        nonlocal best_captures, best_plan, cut
        inst.nodes += 1
        if got > best_captures:
            best_captures, best_plan = got, list(plan)
        k = key(t, x, done)
        bound = min(inst.bound(t, x, done), memo.get(k, inst.n))
        if got + bound <= best_captures:
            return bound
        if time_limit is not None and _time.perf_counter() - start > time_limit:
            cut = True
            return bound
        most = 0
        for t2, x2, d2, gain, decision in inst.children(t, x, done):
            plan.append((t, decision))
            most = max(most, gain + dfs(t2, x2, d2, got + gain, plan))
            plan.pop()
        # 'most' is exact where no child was pruned, and otherwise at most the pruned children's
        # bounds, which never exceed what they could add: an upper bound either way
        memo[k] = min(memo.get(k, inst.n), most)
        return most

    dfs(0.0, (0.0, 0.0), frozenset(), 0, [])
    bound = best_captures if not cut else max(best_captures, inst.bound(0.0, (0.0, 0.0), frozenset()))
    return SearchResult(best_captures, bound, not cut, inst.nodes, inst.solves, _time.perf_counter() - start, best_plan)


def brute_force(
    params: GameParams, arrivals: Sequence[Arrival], horizon: float, waits: tuple[str, ...] = ("idle",)
) -> int:
    """The same optimum by walking every sequence of the decision tree (no bound; tiny instances)."""
    inst = _Instance(params, arrivals, horizon, waits)
    # without the reach test the children are the same: an intruder failing it has no engagement
    inst._reachable = lambda j, t, x: True  # type: ignore[method-assign]

    def walk(t: float, x: Point, done: frozenset[int]) -> int:
        return max((gain + walk(t2, x2, d2) for t2, x2, d2, gain, _ in inst.children(t, x, done)), default=0)

    return walk(0.0, (0.0, 0.0), frozenset())
