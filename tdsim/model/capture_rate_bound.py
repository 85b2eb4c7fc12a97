"""A policy-independent upper bound on the captures of one trial, the upper yardstick.

Pure: no SimPy, no random numbers, no I/O. `capture_chain_bound(params, arrivals, horizon)` is
an integer U with: **no defender, online or clairvoyant, captures more than U of these arrivals
by ``horizon``** in tdsim's single-defender game (any strategy, idle rule, planner or
re-planning rule; exact capture times, homogeneous intruders). U / (number of arrivals)
bounds that trial's capture fraction, so the mean of U / N over trials bounds the expected
capture fraction of every policy (an estimate with an interval, like every simulated value).

The derivation
--------------
Notation: R = r_T + rho_T (spawn circle), intruder k arrives at t_k at angle theta_k and, until
something happens to it, runs radially: P_k(s) = (R - nu (s - t_k)) u(theta_k).

1. *A capture starts at a contact on the radial run.* In the engine an intruder is captured
   only at the end of a chase, and a chase starts only when the defender that has it as target
   is within rho_A of it (a contact, or the decision to pick an intruder whose sensing disc the
   defender is already in) while it is still on its radial run (a non-target contact either
   lets it resume that run or sends it on a breach or escape run, which ends without capture).
   Call that time s_k and d_k = |x_D(s_k) - P_k(s_k)| <= rho_A.
2. *The capture condition bounds d_k by the intruder's radius r = |P_k(s_k)|.* The Apollonius
   circle has centre C = x_A + beta (x_A - x_D) and radius gamma d, so r - beta d <= |C| <=
   r + beta d. A capture needs |C| - gamma d >= r_T (else breach) and |C| + gamma d <= R (else
   escape), hence d <= (1 + nu)/nu (r - r_T) and d <= (1 + nu)/nu (R - r) (gamma - beta =
   nu / (1 + nu)). So d_k <= e(s_k), with x = s_k - t_k,
   e = (1 + nu) x for x <= rho_A/(1+nu), e = rho_A up to x = D = rho_T/nu - rho_A/(1+nu)
   (the intruder at r_min = r_T + nu rho_A/(1+nu)), and e = (1 + nu)(rho_T/nu - x) after,
   down to 0 at the breach time rho_T/nu.
3. *After a capture the defender is where the intruder was at the contact, in a speed-1 cone.*
   The chase is straight: the intruder runs at speed nu to the capture point x_p, reached at
   c_k = s_k + L, so |x_p - P_k(s_k)| = nu L; the defender reaches x_p at c_k and is committed
   until then. For s >= c_k, |x_D(s) - P_k(s_k)| <= nu L + (s - c_k) <= s - s_k.
4. *Chains.* Order the captured intruders by capture; the next one, k', starts its chase at
   s_{k'} >= c_k >= s_k, and steps 2-3 give the necessary condition
   |P_k(s_k) - P_{k'}(s_{k'})| <= (s_{k'} - s_k) + e_{k'}(s_{k'}). The first capture satisfies
   the same with (s_k, P_k(s_k)) replaced by the start (0, origin).
5. *Earliest is best.* For a fixed next intruder, the left side changes at rate <= nu < 1 in
   s_k, so an earlier s_k never removes an option; only the earliest feasible contact of each
   chain matters. For a fixed previous (s_k, P_k(s_k)), f(s) = |P_k(s_k) - P_{k'}(s)| - (s - s_k)
   - e_{k'}(s) has slope <= nu - 1 < 0 for s - t_{k'} < D and >= 0 after (the slack then
   shrinks at rate 1 + nu), so the feasible contact times form one interval and the earliest is
   the root of f on its decreasing part (`earliest_contact`, closed form per piece).

So the captured intruders form a *chain*: a sequence of distinct intruders with contact times
from the recursion of 4-5, each contact before ``horizon``. Step 3's cone holds at every later
time, whatever the defender does in between (its speed is at most 1), so the condition of step 4
holds between any two captured intruders in contact order, not only consecutive ones: every
subset of a defender's captures is a chain too (`windowed_chain_bound` rests on that). U is the length of the longest
chain, found exactly by a label-setting search over (last intruder, earliest contact time, the
chain's intruders still in their windows); a label is dropped when another at the same intruder
is at least as long, no later and has used no more of the open intruders. All of 1-5 is
necessary, nothing is assumed about how the defender decides, so U >= captures for every
policy; every test is slackened by ``EPS`` (1e-7) in favour of feasibility so rounding never
makes U too small.

What it leaves out (why it is loose): chases take no time (the real chase lasts rho_A/(1+nu) to
rho_A/(1-nu) after a fresh contact), the defender may be anywhere within e of the intruder at
contact, and one defender is a point in a speed-1 cone, nothing more. The one chase length that
holds for every contact, L >= d/(1+nu) (x_p is on the Apollonius circle, x_A is beta d from its
centre), makes the defender late by (1 - nu) L and was tried: it lowered the bound by 0.01 at
T = 1 (3 trials x 100) and made the search slower, so it is not used. A useful tightening needs
the least chase over the approach directions that still capture, as a function of the radius. When it is 1: the chain
through every arrival in time order is feasible once consecutive arrivals can always be linked;
with the paper's parameters that happens from about T = 8 on (opposite angles in turn need
(2R - rho_A - T)/(2 nu) <= D), so the bound is informative for small T only.

Teams: m defenders' captures split into m chains, so m U (capped at N) bounds a team
(`team_bound`) of defenders of speed at most 1 under the pair contact rule (the intersection
rule captures where no single pair's circle allows it, outside step 2); chains of a team start
anywhere (``start=None``). Steps 1 and 2 hold for
teams as they are (candidates are intruders on their radial run, and the engine gives an
intruder in a chase no further contacts); step 3 needs each defender to stay on its chase to
the capture, which a team rule that re-decides a defender during its chase would break (it
would add d to that defender's cone). That is not checked for every team rule here: the team
bound is checked trial by trial against the study's team runs (`bound_check`) and a test.
"""

from __future__ import annotations

import bisect
import functools
import heapq
import math
from collections.abc import Sequence
from dataclasses import dataclass

from tdsim.model.arrivals import Arrival
from tdsim.model.bounds import first_engagement_time
from tdsim.model.geometry import Point
from tdsim.model.params import GameParams

EPS = 1e-7
"""Distance slack of every reach test, in favour of feasibility (the bound stays an upper bound)."""


@dataclass(frozen=True, slots=True)
class ContactWindow:
    """The time pieces of the slack e(x), x = time since arrival (derivation step 2)."""

    escape_end: float  # rho_A / (1 + nu): before it the slack is (1 + nu) x
    deadline: float  # D = rho_T/nu - rho_A/(1+nu): the slack is rho_A up to it
    breach: float  # rho_T / nu: the slack is (1 + nu)(rho_T/nu - x) up to it


@functools.lru_cache(maxsize=64)
def contact_window(p: GameParams) -> ContactWindow:
    """The `ContactWindow` of a game (cached: every contact test asks)."""
    return ContactWindow(p.sensing_radius / (1.0 + p.speed_ratio), first_engagement_time(p), p.breach_time)


def contact_slack(p: GameParams, x: float) -> float:
    """e(x): the largest defender-intruder distance from which a chase can end in capture, for an
    intruder x time units after its arrival (derivation step 2; <= 0 outside (0, rho_T/nu))."""
    w = contact_window(p)
    if x <= w.escape_end:
        return (1.0 + p.speed_ratio) * x
    if x <= w.deadline:
        return p.sensing_radius
    return (1.0 + p.speed_ratio) * (w.breach - x)


def _position(p: GameParams, t_k: float, u: Point, s: float) -> Point:
    r = p.spawn_radius - p.speed_ratio * (s - t_k)
    return (r * u[0], r * u[1])


def _gap(p: GameParams, tau: float, q: Point, t_k: float, u: Point, s: float) -> float:
    """f(s) - EPS of derivation step 5: <= 0 iff a contact with intruder k at s is reachable."""
    r = p.spawn_radius - p.speed_ratio * (s - t_k)  # _position inlined: the label search calls this most
    return math.hypot(q[0] - r * u[0], q[1] - r * u[1]) - (s - tau) - contact_slack(p, s - t_k) - EPS


def earliest_contact(p: GameParams, tau: float, q: Point, t_k: float, theta_k: float) -> float | None:
    """The earliest time s >= max(t_k, tau) at which a defender at q at time tau (moving at speed
    <= 1) can start a capturing chase of intruder k (arrival t_k, angle theta_k); None if never.

    f decreases strictly on [t_k, t_k + D] and does not decrease after (step 5), so: the lower end
    if it is feasible; else nothing if f(t_k + D) > 0; else the root in between, from the
    quadratic of its piece (|q - P(s)|^2 = w(s)^2 with w linear in s), checked and, if rounding
    puts it outside the piece or off the root, bisected.
    """
    w = contact_window(p)
    u = (math.cos(theta_k), math.sin(theta_k))
    lo = max(t_k, tau)
    if lo - t_k >= w.breach:
        return None
    f_lo = _gap(p, tau, q, t_k, u, lo)
    if f_lo <= 0.0:
        return lo
    if lo - t_k >= w.deadline:
        return None  # f does not decrease any more
    hi = t_k + w.deadline
    if _gap(p, tau, q, t_k, u, hi) > 0.0:
        return None
    # the root is in (lo, hi]; try the escape piece, then the rho_A piece, in closed form
    nu = p.speed_ratio
    for a, b, piece_lo, piece_hi in (
        # slack e = a + b s on the piece
        (-(1.0 + nu) * t_k, 1.0 + nu, t_k, t_k + w.escape_end),
        (p.sensing_radius, 0.0, t_k + w.escape_end, hi),
    ):
        a0, b0 = max(lo, piece_lo), min(hi, piece_hi)
        if a0 > b0 or _gap(p, tau, q, t_k, u, b0) > 0.0:
            continue
        s = _quadratic_root(p, tau, q, t_k, u, a + EPS, b, a0, b0)
        return s if s is not None else _bisect(p, tau, q, t_k, u, a0, b0)
    return _bisect(p, tau, q, t_k, u, lo, hi)  # pragma: no cover - the pieces cover (lo, hi]


def _quadratic_root(
    p: GameParams, tau: float, q: Point, t_k: float, u: Point, a: float, b: float, s_lo: float, s_hi: float
) -> float | None:
    """The root in [s_lo, s_hi] of |q - P(s)| = (s - tau) + a + b s, if rounding allows it."""
    nu, big_r = p.speed_ratio, p.spawn_radius
    # P(s) = (A - nu s) u with A = R + nu t_k; w(s) = (1 + b) s + (a - tau)
    big_a = big_r + nu * t_k
    qu = q[0] * u[0] + q[1] * u[1]
    qq = q[0] * q[0] + q[1] * q[1]
    g, h = 1.0 + b, a - tau
    # qq - 2 (A - nu s) qu + (A - nu s)^2 = (g s + h)^2
    c2 = nu * nu - g * g
    c1 = 2.0 * nu * qu - 2.0 * big_a * nu - 2.0 * g * h
    c0 = qq - 2.0 * big_a * qu + big_a * big_a - h * h
    roots: list[float] = []
    if abs(c2) < 1e-14:
        if c1 != 0.0:
            roots.append(-c0 / c1)
    else:
        disc = c1 * c1 - 4.0 * c2 * c0
        if disc < 0.0:
            return None
        sq = math.sqrt(disc)
        # the numerically stable pair
        k = -0.5 * (c1 + math.copysign(sq, c1))
        roots += [k / c2] + ([c0 / k] if k != 0.0 else [])
    tol = 1e-9 * max(1.0, abs(s_hi))
    for s in sorted(roots):
        if s_lo - tol <= s <= s_hi + tol:
            s = min(max(s, s_lo), s_hi)
            if _gap(p, tau, q, t_k, u, s) <= 1e-12 and _gap(p, tau, q, t_k, u, max(s_lo, s - 1e-9)) >= -1e-9:
                return s
    return None


def _bisect(p: GameParams, tau: float, q: Point, t_k: float, u: Point, lo: float, hi: float) -> float:
    """The earliest feasible time in [lo, hi] of the decreasing f (f(hi) <= 0): its hi end, to 1e-12."""
    for _ in range(80):
        if hi - lo <= 1e-12:
            break
        mid = 0.5 * (lo + hi)
        if _gap(p, tau, q, t_k, u, mid) <= 0.0:
            hi = mid
        else:
            lo = mid
    return hi


@dataclass
class ChainBound:
    """The longest chain: ``captures`` (the bound U), ``arrivals`` (N), the labels searched, and
    one longest chain as (intruder index, contact time)."""

    captures: int
    arrivals: int
    labels: int
    chain: list[tuple[int, float]]

    @property
    def fraction(self) -> float:
        return self.captures / self.arrivals if self.arrivals else math.nan


def capture_chain_bound(
    params: GameParams, arrivals: Sequence[Arrival], horizon: float, start: Point | None = (0.0, 0.0)
) -> ChainBound:
    """The longest chain of the module docstring: no defender captures more of ``arrivals`` by
    ``horizon``. ``start``: the defender's position at time 0 (None: anywhere, as for a team).
    """
    if not (math.isfinite(horizon) and horizon > 0):
        raise ValueError(f"horizon={horizon!r}: must be a finite number > 0")
    for a in arrivals:
        if a.speed_ratio not in (None, params.speed_ratio) or a.sensing_radius not in (None, params.sensing_radius):
            raise ValueError(
                f"arrival at t={a.t!r} has its own speed ratio or sensing radius: the chain bound is "
                "derived for homogeneous intruders"
            )
    ts = [a.t for a in arrivals if a.t < horizon]
    th = [a.theta for a in arrivals if a.t < horizon]
    n = len(ts)
    if n == 0:
        return ChainBound(0, 0, 0, [])
    window = contact_window(params)
    reach_all = 2.0 * params.spawn_radius  # from any chain state, any later spawn is reachable after this
    units = [(math.cos(t), math.sin(t)) for t in th]

    # label: (contact time, intruder, length, open intruders of the chain, parent label id)
    labels: list[tuple[float, int, int, frozenset[int], int]] = []
    fronts: dict[int, list[tuple[float, int, frozenset[int]]]] = {}
    heap: list[tuple[float, int, int]] = []  # (time, kind 0 = label / 1 = fresh start, id)

    def add(e: float, k: int, length: int, used: frozenset[int], parent: int) -> None:
        if e > horizon:
            return
        front = fronts.setdefault(k, [])
        for e2, l2, u2 in front:
            if e2 <= e and l2 >= length and u2 <= used:
                return
        front[:] = [(e2, l2, u2) for e2, l2, u2 in front if not (e <= e2 and length >= l2 and used <= u2)]
        front.append((e, length, used))
        labels.append((e, k, length, used, parent))
        heapq.heappush(heap, (e, 0, len(labels) - 1))

    if start is None:
        for k in range(n):
            add(ts[k], k, 1, frozenset(), -1)
    else:
        for k in range(n):
            e = earliest_contact(params, 0.0, start, ts[k], th[k])
            if e is not None:
                add(e, k, 1, frozenset(), -1)
    for k in range(n):
        # a spawn reach_all after a chain's contact is reachable at once: one event per intruder
        heapq.heappush(heap, (ts[k] - reach_all, 1, k))

    best_len, best_id = 0, -1
    popped_best, popped_id = 0, -1  # the longest label popped so far (for the fresh starts)
    while heap:
        e, kind, idx = heapq.heappop(heap)
        if kind == 1:
            if popped_best > 0:
                add(ts[idx], idx, popped_best + 1, frozenset(), popped_id)
            continue
        e, k, length, used, _ = labels[idx]
        if length > best_len:
            best_len, best_id = length, idx
        if length > popped_best:
            popped_best, popped_id = length, idx
        q = _position(params, ts[k], units[k], e)
        chain_open = used | {k}
        for j in range(bisect.bisect_right(ts, e - window.breach), bisect.bisect_right(ts, e + reach_all)):
            if j == k or j in used:
                continue
            s = earliest_contact(params, e, q, ts[j], th[j])
            if s is None:
                continue
            still = frozenset(i for i in chain_open if ts[i] + window.breach > s)
            add(s, j, length + 1, still, idx)
    chain: list[tuple[int, float]] = []
    i = best_id
    while i >= 0:
        chain.append((labels[i][1], labels[i][0]))
        i = labels[i][4]
    chain.reverse()
    return ChainBound(best_len, n, len(labels), chain)


def windowed_chain_bound(
    params: GameParams,
    arrivals: Sequence[Arrival],
    horizon: float,
    window: float,
    start: Point | None = (0.0, 0.0),
) -> ChainBound:
    """A sum of longest chains over consecutive windows [a, a + ``window``) of *arrival* times:
    an upper bound on every defender's captures, at most the number of arrivals, and far cheaper
    on long horizons (the label search of one chain grows about quadratically with the horizon at
    T = 1).

    Why it bounds: a defender's captures of the intruders arriving in one window, in contact
    order, are a subset of its captures, hence a chain (module docstring, after step 5) of that
    window's arrivals, whose first member needs no link to anything before: at most the longest
    chain of the window's arrivals from a free start (the first window from ``start``). The
    windows split the intruders, so the sum counts each at most once. It is usually looser than
    one chain, because each window's chain may start wherever it pays and need not link to the
    previous window's, but not always: a chain of the label search (not a defender's captures)
    may take a later window's intruder before an earlier one's, and dropping a member of such a
    chain can break it, so one chain over the horizon can exceed the sum (6 against 5 in
    tests/test_capture_rate_bound.py). Both are bounds; ``window`` trades time for tightness.
    ``captures`` is the sum, ``labels`` the labels of all windows, ``chain`` the windows' chains
    one after the other (not one chain).
    """
    if not (math.isfinite(window) and window > 0):
        raise ValueError(f"window={window!r}: must be a finite number > 0")
    if not (math.isfinite(horizon) and horizon > 0):
        raise ValueError(f"horizon={horizon!r}: must be a finite number > 0")
    chosen = [i for i, a in enumerate(arrivals) if a.t < horizon]
    captures, labels = 0, 0
    chain: list[tuple[int, float]] = []
    lo = 0
    while lo < len(chosen):
        # the window of the first arrival not yet counted: [t, t + window)
        end = arrivals[chosen[lo]].t + window
        hi = lo
        while hi < len(chosen) and arrivals[chosen[hi]].t < end:
            hi += 1
        part = [arrivals[i] for i in chosen[lo:hi]]
        piece = capture_chain_bound(params, part, horizon, start if lo == 0 else None)
        captures, labels = captures + piece.captures, labels + piece.labels
        chain += [(chosen[lo + k], contact) for k, contact in piece.chain]
        lo = hi
    return ChainBound(captures, len(chosen), labels, chain)


def team_bound(single: ChainBound, defenders: int, contact: str = "pair", max_speed: float = 1.0) -> int:
    """A team of ``defenders`` captures at most ``defenders`` chains' worth, and at most every
    arrival (use a bound computed with ``start=None``: team members do not start at the origin).

    Valid for ``contact='pair'`` and defenders of speed at most 1 only: step 2 uses the capturing
    pair's own circle (under 'intersect' a capture can happen where every single pair's disc would
    let the intruder escape) and step 3 a speed-1 cone; other teams are refused.
    """
    if defenders < 1:
        raise ValueError(f"defenders={defenders!r}: must be >= 1")
    if contact != "pair":
        raise ValueError(f"contact={contact!r}: the chain bound is derived for the pair rule only")
    if max_speed > 1.0:
        raise ValueError(f"max_speed={max_speed!r}: the chain bound assumes defenders of speed <= 1")
    return min(single.arrivals, defenders * single.captures)
