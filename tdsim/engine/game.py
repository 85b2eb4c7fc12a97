"""The event-driven game: SimPy processes that jump between closed-form events.

Processes
---------
* arrivals: sleeps until each scheduled arrival, creates the intruder, and wakes
  the defender if it has no target.
* one lifecycle per intruder: a radial run at speed nu that ends in a breach at
  ``t_arrival + rho_T/nu`` unless its first contact with the defender (a
  quadratic root along the defender's current legs) starts a full-information
  phase, which the Apollonius circle at that instant decides
  (`geometry.classify_contact`): breach, escape, capture if the defender is
  really coming for it, or a resumed radial run if the defender is after
  another intruder (paper, end of section III-B).
* the defender: decision epochs (after each capture, at each arrival while it
  has no target, and whenever its target's fate changes). At an epoch it asks
  the strategy for a target among the intruders in their radial run and
  follows the planner's legs; with no capturable intruder it runs radially
  toward the centre, stopping at the guaranteed radius (or the centre).

Nothing is granted because a plan expected it: a planned engagement happens
only if the defender really is on the sensing boundary at the planned instant
and was not sensed before; contacts of the target that the plan did not
foresee are counted (``plan_deviations``; zero with the sensing-safe planner).

Every event time is a closed form or a root to 1e-9; no time step exists.
Stale wake-ups are avoided by recomputing an intruder's next event only when
the defender's legs change, and by interrupting only those whose next event
moved.
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from typing import Any, Literal, cast

import numpy as np
import simpy

from tdsim.engine.decisions import Candidate, DecisionContext, Strategy
from tdsim.model import engagement as eng
from tdsim.model import geometry as geo
from tdsim.model.arrivals import Arrival, ArrivalProcess
from tdsim.model.engagement import Engagement, Leg, PlannerConfig
from tdsim.model.geometry import Point
from tdsim.model.params import GameParams

OUTCOMES = ("captured", "breached", "escaped", "active")
TIME_TOL = 1e-9
"""Time tolerance: a contact of the target within this of the planned instant is the planned one."""
LENGTH_TOL = 1e-9
"""Length tolerance: the target senses the defender early only if it comes within rho_A - LENGTH_TOL."""

RADIAL, RUN, CHASE, DONE = 0, 1, 2, 3
_PRUNE_MARGIN = 1e-6
"""Slack of the contact prune's box test: far above the rounding of any leg position."""


@dataclass(frozen=True, slots=True)
class EngineOptions:
    """Modelling choices the paper leaves open; each default is the paper's reading.

    planner: 'safe' (sensing-safe earliest engagement) or 'eq8' (the paper's Eq. 8
        as written; the physics decides what happens when its path is sensed early).
    first_intruder: 'paper' (closest engagement point, then wait: the rule of
        section IV, first capture at rho_T/nu + 2 gamma rho_A) or 'strategy'.
    idle_stop: where the idle radial run stops: 'guaranteed' (rho_T/nu - r_T, the
        radius Algorithm 2's text and Lemma 2 use) or 'center'.
    replan: 'capture' (Algorithm 2: decide after each capture, at arrivals only while
        idle, and when the target's fate changes) or 'arrival' (also re-decide at every
        arrival while still approaching a target, before its full-information phase; an
        explicit hypothesis for the strategy differences of the paper's Figs. 4-5).
    non_target_escape: what a non-target intruder does when its Apollonius circle
        leaves the TSR: 'resume' its radial run (paper: "a rational defender will
        not waste time engaging with an intruder that can escape", so it infers it
        is not the target) or 'escape'.
    """

    planner: Literal["safe", "eq8"] = "safe"
    replan: Literal["capture", "arrival"] = "capture"
    first_intruder: Literal["paper", "strategy"] = "paper"
    idle_stop: Literal["guaranteed", "center"] = "guaranteed"
    non_target_escape: Literal["resume", "escape"] = "resume"
    record_path: bool = False
    record_events: bool = False
    planner_config: PlannerConfig = field(default_factory=PlannerConfig)

    def __post_init__(self) -> None:
        for name, allowed in (
            ("planner", ("safe", "eq8")),
            ("replan", ("capture", "arrival")),
            ("first_intruder", ("paper", "strategy")),
            ("idle_stop", ("guaranteed", "center")),
            ("non_target_escape", ("resume", "escape")),
        ):
            v = getattr(self, name)
            if v not in allowed:
                raise ValueError(f"{name}={v!r}: must be one of {', '.join(allowed)}")


@dataclass(frozen=True)
class TrialSpec:
    """Everything one trial needs except its random stream."""

    params: GameParams
    arrivals: ArrivalProcess
    strategy: Strategy
    horizon: float
    options: EngineOptions = field(default_factory=EngineOptions)
    labels: dict[str, Any] = field(default_factory=dict)
    """Columns prepended to every record row (scenario, strategy, weight, period, trial, ...)."""

    def __post_init__(self) -> None:
        if not (isinstance(self.horizon, (int, float)) and math.isfinite(self.horizon) and self.horizon > 0):
            raise ValueError(f"horizon={self.horizon!r}: must be a finite number > 0")


@dataclass
class TrialResult:
    """Columnar records of one trial: table name -> column name -> values."""

    tables: dict[str, dict[str, list[Any]]]
    summary: dict[str, Any]


class _Intruder:
    __slots__ = (
        "end_kind",
        "id",
        "in_contact",
        "outcome",
        "p",
        "proc",
        "state",
        "t0",
        "t_arrival",
        "t_breach",
        "t_end",
        "t_engaged",
        "t_sensed",
        "t_stop",
        "theta",
        "vx",
        "vy",
        "wake_at",
        "x0",
        "x_end",
        "y0",
        "y_end",
    )

    def __init__(self, idx: int, arr: Arrival, p: GameParams):
        self.id = idx
        self.t_arrival = arr.t
        self.theta = arr.theta
        self.p = p
        self.state = RADIAL
        rs = p.spawn_radius
        c, s = math.cos(arr.theta), math.sin(arr.theta)
        self.t0, self.x0, self.y0 = arr.t, rs * c, rs * s
        self.vx, self.vy = -p.speed_ratio * c, -p.speed_ratio * s
        self.t_breach = arr.t + p.tsr_width / p.speed_ratio
        self.t_stop = self.t_breach
        self.end_kind = "breached"
        self.outcome = "active"
        self.t_end = math.nan
        self.x_end = math.nan
        self.y_end = math.nan
        self.t_sensed = math.nan
        self.t_engaged = math.nan
        self.in_contact = False
        self.proc: Any = None
        self.wake_at: tuple[float, str] = (math.nan, "")

    def pos(self, t: float) -> Point:
        dt = min(t, self.t_stop) - self.t0
        return (self.x0 + self.vx * dt, self.y0 + self.vy * dt)

    def run_to(self, t: float, target: Point, speed: float, kind: str) -> None:
        x, y = self.pos(t)
        d = math.hypot(target[0] - x, target[1] - y)
        dur = d / speed
        self.t0, self.x0, self.y0 = t, x, y
        self.vx, self.vy = ((target[0] - x) / dur, (target[1] - y) / dur) if dur > 0 else (0.0, 0.0)
        self.t_stop = t + dur
        self.end_kind = kind


class _Defender:
    __slots__ = ("box", "flown", "leg_modes", "legs", "mode", "plan", "plan_t", "proc", "segs", "target", "version")

    def __init__(self) -> None:
        self.legs: list[Leg] = [Leg(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)]
        self.segs = _segments(self.legs)
        self.box = _bounding_box(self.legs)
        self.leg_modes: list[tuple[str, int]] = [("hold", -1)]
        self.mode = "idle"
        self.target = -1
        self.plan: Engagement | None = None
        self.plan_t = math.nan  # absolute time of the planned engagement
        self.version = 0
        self.proc: Any = None
        self.flown: list[tuple[Leg, str, int]] = []

    def pos(self, t: float) -> Point:
        for leg in self.legs:
            if t <= leg.t1:
                return leg.position(t)
        last = self.legs[-1]
        return (last.x1, last.y1)


class Diverged(Exception):
    """Lockstep members chose differently at an epoch: ``parts`` partitions their indices by choice."""

    def __init__(self, parts: list[list[int]], time: float):
        super().__init__(parts, time)  # SimPy re-raises a process's exception as type(e)(*e.args)
        self.parts = parts
        self.time = time

    def __str__(self) -> str:
        return f"lockstep members diverged at t={self.time!r} into {self.parts}"


class Game:
    """One trial of the game as a SimPy model. Use `run_trial` (or `run_lockstep`).

    ``members``: strategies played in lockstep on this one game (default: the spec's). All
    must choose alike at every epoch, or the run stops with `Diverged`.
    """

    def __init__(self, spec: TrialSpec, rng: np.random.Generator, members: Sequence[Strategy] | None = None):
        self.spec = spec
        self.members: list[Strategy] = [spec.strategy] if members is None else list(members)
        self.member_solves = [0] * len(self.members)
        self.p = spec.params
        self.opt = spec.options
        self.env = simpy.Environment()
        self.schedule = spec.arrivals.schedule(spec.horizon, rng)
        self.intruders: list[_Intruder] = []
        self.alive: dict[int, _Intruder] = {}
        self.d = _Defender()
        self.first_rule_pending = self.opt.first_intruder == "paper"
        self.plan_deviations = 0
        self.n_events = 0
        self.n_epochs = 0
        self.n_solves = 0  # solves outside the strategies (the first-intruder rule)
        self.events: dict[str, list[Any]] = {k: [] for k in ("t", "kind", "intruder", "x", "y")}
        r_stop = self.p.guaranteed_radius if self.opt.idle_stop == "guaranteed" else 0.0
        self.r_stop = max(0.0, r_stop)
        # the defender first: it must be waiting before the first arrival wakes it
        self.d.proc = self.env.process(self._defender())
        self.env.process(self._arrivals())

    # -- logging ---------------------------------------------------------------------------
    def _log(self, kind: str, intruder: int, xy: Point) -> None:
        self.n_events += 1
        if self.opt.record_events:
            ev = self.events
            ev["t"].append(self.env.now)
            ev["kind"].append(kind)
            ev["intruder"].append(intruder)
            ev["x"].append(xy[0])
            ev["y"].append(xy[1])

    # -- intruder parameters (heterogeneous intruders keep the game's target and TSR) -------
    def _params_for(self, arr: Arrival) -> GameParams:
        if arr.speed_ratio is None and arr.sensing_radius is None:
            return self.p
        return replace(
            self.p,
            speed_ratio=self.p.speed_ratio if arr.speed_ratio is None else arr.speed_ratio,
            sensing_radius=self.p.sensing_radius if arr.sensing_radius is None else arr.sensing_radius,
        )

    # -- processes ---------------------------------------------------------------------------
    def _arrivals(self) -> Any:
        env = self.env
        for idx, arr in enumerate(self.schedule):
            if arr.t > env.now:
                yield env.timeout(arr.t - env.now)
            it = _Intruder(idx, arr, self._params_for(arr))
            self.intruders.append(it)
            self.alive[idx] = it
            self._log("arrival", idx, (it.x0, it.y0))
            it.proc = env.process(self._lifecycle(it))
            if self.d.mode == "idle" or (self.d.mode == "engage" and self.opt.replan == "arrival"):
                self._wake_defender(("arrival", self.d.version))

    def _lifecycle(self, it: _Intruder) -> Any:
        env = self.env
        same_instant = 0
        last_t = -1.0
        while it.state != DONE:
            t_next, kind = self._next_event(it)
            if t_next == last_t:
                same_instant += 1
                if same_instant > 1000:
                    raise RuntimeError(
                        f"intruder {it.id}: more than 1000 events at t={t_next!r} ({kind}); "
                        "this is a tdsim bug, please report the scenario and seed"
                    )
            else:
                same_instant, last_t = 0, t_next
            it.wake_at = (t_next, kind)
            try:
                if t_next == math.inf:
                    yield env.event()  # never fires: only an interrupt moves us on
                else:
                    yield env.timeout(max(0.0, t_next - env.now))
            except simpy.Interrupt:
                continue  # rescheduled (the defender's legs or our own state changed)
            self._handle(it, kind)

    def _defender(self) -> Any:
        env = self.env
        d = self.d
        while True:
            self._epoch()
            while True:
                try:
                    if d.mode == "engage" and math.isfinite(d.plan_t):
                        # watchdog: the planned contact must have happened by then
                        version = d.version
                        slack = 10 * TIME_TOL + 8 * math.ulp(d.plan_t)  # absolute 1e-9 fails at huge t
                        yield env.timeout(max(0.0, d.plan_t - env.now) + slack)
                        if d.version == version and d.mode == "engage":
                            self._plan_failed()
                            break
                        continue
                    yield env.event()  # only an interrupt wakes us
                except simpy.Interrupt as intr:
                    cause, version = cast(tuple[str, int], intr.cause)
                    if version != d.version:
                        continue  # stale
                    if cause == "arrival" and not (
                        d.mode == "idle" or (d.mode == "engage" and self.opt.replan == "arrival")
                    ):
                        continue
                    break

    def _wake_defender(self, cause: tuple[str, int]) -> None:
        if self.d.proc is not None and self.d.proc.is_alive and self.d.proc is not self.env.active_process:
            self.d.proc.interrupt(cause)

    # -- intruder events ---------------------------------------------------------------------
    def _next_event(self, it: _Intruder) -> tuple[float, str]:
        now = self.env.now
        if it.state in (RUN, CHASE):
            return it.t_stop, "arrive"
        t_b = it.t_breach
        d = self.d
        a = it.p.sensing_radius
        if d.target == it.id and d.mode == "engage" and math.isfinite(d.plan_t):
            t_early = self._entry(it, now, a, min(d.plan_t, t_b))
            if t_early < d.plan_t - TIME_TOL:
                return (t_early, "contact") if t_early < t_b else (t_b, "breach")
            return (d.plan_t, "planned") if d.plan_t < t_b else (t_b, "breach")
        if it.in_contact:
            t_x = self._exit(it, now, a, t_b)
            return (t_x, "exit") if t_x < t_b else (t_b, "breach")
        t_c = self._entry(it, now, a, t_b)
        return (t_c, "contact") if t_c < t_b else (t_b, "breach")

    def _entry(self, it: _Intruder, now: float, radius: float, t_max: float) -> float:
        # exact prune: if the boxes around both paths over [now, t_max] are farther apart
        # than the radius (with a margin far above rounding), no leg can bring a contact
        ivx, ivy = it.vx, it.vy
        ix0, iy0, it0 = it.x0, it.y0, it.t0
        ts = it.t_stop
        da, db = (now if now < ts else ts) - it0, (t_max if t_max < ts else ts) - it0
        ax, bx = ix0 + ivx * da, ix0 + ivx * db
        ay, by = iy0 + ivy * da, iy0 + ivy * db
        if ax > bx:
            ax, bx = bx, ax
        if ay > by:
            ay, by = by, ay
        xlo, xhi, ylo, yhi = self.d.box
        gx = ax - xhi if ax > xhi else (xlo - bx if xlo > bx else 0.0)
        gy = ay - yhi if ay > yhi else (ylo - by if ylo > by else 0.0)
        reach = radius + _PRUNE_MARGIN
        if gx * gx + gy * gy > reach * reach:
            return math.inf
        for t0, t1, x0, y0, vx, vy in self.d.segs:
            if t1 <= now:
                continue
            s0 = t0 if t0 > now else now
            if s0 >= t_max:
                break
            # relative position and velocity of the defender seen from the intruder
            px = x0 + vx * (s0 - t0) - (ix0 + ivx * (s0 - it0))
            py = y0 + vy * (s0 - t0) - (iy0 + ivy * (s0 - it0))
            rvx, rvy = vx - ivx, vy - ivy
            span = (t1 if t1 < t_max else t_max) - s0
            t = geo.first_contact_time((px, py), (rvx, rvy), radius, span)
            if t is not None and _penetrates(px, py, rvx, rvy, span, radius):
                return s0 + t
        return math.inf

    def _exit(self, it: _Intruder, now: float, radius: float, t_max: float) -> float:
        for t0, t1, x0, y0, vx, vy in self.d.segs:
            if t1 <= now:
                continue
            s0 = t0 if t0 > now else now
            if s0 >= t_max:
                break
            ix, iy = it.pos(s0)
            rel, relv = (x0 + vx * (s0 - t0) - ix, y0 + vy * (s0 - t0) - iy), (vx - it.vx, vy - it.vy)
            if math.hypot(*rel) > radius + LENGTH_TOL:
                return s0  # already outside at this piece's start (beyond the length tolerance)
            t = geo.exit_time(rel, relv, radius)
            if s0 + t < t1:
                return s0 + t
        return math.inf

    def _handle(self, it: _Intruder, kind: str) -> None:
        now = self.env.now
        if kind == "arrive":
            self._finish(it, it.end_kind, now)
        elif kind == "breach":
            self._finish(it, "breached", now)
        elif kind == "exit":
            it.in_contact = False
        elif kind == "contact":
            is_target = self.d.target == it.id and self.d.mode == "engage"
            if is_target:
                self.plan_deviations += 1
                self._log("deviation", it.id, self.d.pos(now))
            self._full_info(it, now, is_target)
        elif kind == "planned":
            xd = self.d.pos(now)
            xa = it.pos(now)
            if math.hypot(xd[0] - xa[0], xd[1] - xa[1]) > it.p.sensing_radius + 1e-7:
                # the plan promised a contact the physics does not grant
                self.plan_deviations += 1
                self._log("deviation", it.id, xd)
                self._plan_failed()
                return
            self._full_info(it, now, True)

    def _finish(self, it: _Intruder, outcome: str, now: float) -> None:
        x, y = it.pos(now)
        it.state = DONE
        it.outcome = outcome
        it.t_end, it.x_end, it.y_end = now, x, y
        del self.alive[it.id]
        self._log(outcome, it.id, (x, y))
        if self.d.target == it.id:
            self._wake_defender(("target", self.d.version))

    def _full_info(self, it: _Intruder, now: float, is_target: bool) -> None:
        """Start of a full-information phase: the Apollonius circle now decides."""
        xa = it.pos(now)
        xd = self.d.pos(now)
        if math.isnan(it.t_sensed):
            it.t_sensed = now
        self._log("sensed", it.id, xa)
        out = geo.classify_contact(it.p, xa, xd)
        nu = it.p.speed_ratio
        if out.outcome == "breach":
            it.state = RUN
            it.run_to(now, out.point, nu, "breached")
            if is_target:
                it.t_engaged = now
                self._wake_defender(("target", self.d.version))
        elif out.outcome == "escape" and (is_target or self.opt.non_target_escape == "escape"):
            it.state = RUN
            it.run_to(now, out.point, nu, "escaped")
            if is_target:
                it.t_engaged = now
                self._wake_defender(("target", self.d.version))
        elif out.outcome == "capture" and is_target:
            it.state = CHASE
            it.t_engaged = now
            it.run_to(now, out.point, nu, "captured")
            self._log("engaged", it.id, xd)
            self.d.plan_t = math.nan
            self._set_legs(
                [Leg(now, it.t_stop, xd[0], xd[1], out.point[0], out.point[1])],
                [("chase", it.id)],
                "chase",
                it.id,
            )
        else:
            it.in_contact = True  # the defender is after someone else: resume the radial run
        self._reschedule(it)

    def _reschedule(self, it: _Intruder) -> None:
        if it.proc is None or not it.proc.is_alive or it.proc is self.env.active_process:
            return  # the running lifecycle recomputes its next event itself
        if self._next_event(it) != it.wake_at:
            it.proc.interrupt("reschedule")

    # -- defender ------------------------------------------------------------------------------
    def _close_flown(self, now: float) -> None:
        """Append the part of the current legs flown before ``now`` to the path record."""
        d = self.d
        for leg, (m, tg) in zip(d.legs, d.leg_modes, strict=True):
            if leg.t0 >= now:
                break
            if leg.t1 > leg.t0:
                t1 = min(leg.t1, now)
                x1, y1 = leg.position(t1)
                d.flown.append((Leg(leg.t0, t1, leg.x0, leg.y0, x1, y1, leg.vx, leg.vy), m, tg))
        last = d.legs[-1]
        if now > last.t1:
            d.flown.append((Leg(last.t1, now, last.x1, last.y1, last.x1, last.y1), "hold", -1))

    def _set_legs(self, legs: list[Leg], modes: list[tuple[str, int]], mode: str, target: int) -> None:
        d = self.d
        if self.opt.record_path:
            self._close_flown(self.env.now)
        d.legs = legs
        d.segs = _segments(legs)
        d.box = _bounding_box(legs)
        d.leg_modes = modes
        d.mode = mode
        d.target = target
        for other in list(self.alive.values()):
            if other.state == RADIAL:
                self._reschedule(other)

    def _solve(self, it: _Intruder, xd: Point) -> Engagement | None:
        xa = it.pos(self.env.now)
        if self.opt.planner == "safe":
            return eng.earliest_engagement(it.p, xd, xa, config=self.opt.planner_config)
        return eng.eq8_engagement(it.p, xd, xa)

    def _epoch(self) -> None:
        env = self.env
        now = env.now
        d = self.d
        d.version += 1
        self.n_epochs += 1
        xd = d.pos(now)
        cands = [it for it in self.alive.values() if it.state == RADIAL and it.t_breach > now]
        chosen: tuple[_Intruder, Engagement] | None = None
        if self.first_rule_pending and cands:
            self.first_rule_pending = False
            first = min(cands, key=lambda it: it.id)
            plan = eng.first_intruder_engagement(first.p, xd, first.pos(now))
            if plan is not None:
                self.n_solves += 1
                chosen = (first, plan)
        if chosen is None and cands:
            by_id = {it.id: it for it in cands}
            views = []
            for it in cands:
                x, y = it.pos(now)
                dist = math.hypot(x - xd[0], y - xd[1])
                views.append(Candidate(it.id, (x, y), math.hypot(x, y), dist, dist <= it.p.sensing_radius))
            cid, ctx = self._choose(now, xd, views, by_id)
            if cid is not None:
                plan = ctx.engagement(cid)
                if plan is None:
                    raise RuntimeError(f"strategy chose intruder {cid}, which is not capturable")
                chosen = (by_id[cid], plan)
        self._log("epoch", -1 if chosen is None else chosen[0].id, xd)
        if chosen is None:
            self._go_idle(xd)
            return
        it, plan = chosen
        d.plan = plan
        if plan.method == "contact":
            d.plan_t = math.nan
            self._set_legs([Leg(now, now, xd[0], xd[1], xd[0], xd[1])], [("engage", it.id)], "engage", it.id)
            self._full_info(it, now, True)
            return
        legs = [leg.shifted(now) for leg in plan.legs]
        t_e = now + plan.tau
        cp = plan.capture_point
        legs.append(Leg(t_e, t_e + plan.capture_duration, plan.point[0], plan.point[1], cp[0], cp[1]))
        modes = [("engage", it.id)] * (len(legs) - 1) + [("chase", it.id)]
        d.plan_t = t_e
        self._set_legs(legs, modes, "engage", it.id)
        self._log("plan", it.id, plan.point)

    def _choose(
        self, now: float, xd: Point, views: list[Candidate], by_id: dict[int, _Intruder]
    ) -> tuple[int | None, DecisionContext]:
        """Every member's choice over one shared solve cache; each member counts its own solves."""
        shared: dict[int, Engagement | None] = {}

        def solve(i: int) -> Engagement | None:
            if i not in shared:
                shared[i] = self._solve(by_id[i], xd)
            return shared[i]

        ctxs = [DecisionContext(now, xd, views, solve) for _ in self.members]
        choices = [strat.choose(ctx) for strat, ctx in zip(self.members, ctxs, strict=True)]
        if any(c != choices[0] for c in choices):
            parts: dict[int | None, list[int]] = {}
            for k, c in enumerate(choices):
                parts.setdefault(c, []).append(k)
            raise Diverged(list(parts.values()), now)
        cid = choices[0]
        for k, ctx in enumerate(ctxs):
            if cid is not None:
                ctx.engagement(cid)  # the plan (cached, unless the strategy chose without asking)
            self.member_solves[k] += ctx.solves
        return cid, ctxs[0]

    def _go_idle(self, xd: Point) -> None:
        now = self.env.now
        r = math.hypot(*xd)
        self.d.plan = None
        self.d.plan_t = math.nan
        if r > self.r_stop + 1e-12:
            s = self.r_stop / r
            end = (xd[0] * s, xd[1] * s)
            legs = [Leg(now, now + (r - self.r_stop), xd[0], xd[1], end[0], end[1])]
        else:
            legs = [Leg(now, now, xd[0], xd[1], xd[0], xd[1])]
        self._set_legs(legs, [("idle", -1)], "idle", -1)

    def _plan_failed(self) -> None:
        """The planned engagement did not happen: hold here and decide again."""
        if self.d.mode != "engage":
            return
        self.d.plan_t = math.nan
        self.d.mode = "replan"
        self._wake_defender(("target", self.d.version))

    # -- results -----------------------------------------------------------------------------
    def run(self) -> TrialResult:
        wall = self.play()
        return self._results(wall, self.spec.labels, self.n_solves + self.member_solves[0])

    def play(self) -> float:
        """Play to the horizon (raises `Diverged`); returns the wall time spent."""
        t_start = _time.perf_counter()
        self.env.run(until=self.spec.horizon)
        if self.opt.record_path:
            self._close_flown(self.spec.horizon)
        return _time.perf_counter() - t_start

    def _results(self, wall: float, labels: dict[str, Any], solves: int) -> TrialResult:
        h = self.spec.horizon
        counts = dict.fromkeys(OUTCOMES, 0)
        intr: dict[str, list[Any]] = {
            k: []
            for k in (
                "intruder",
                "t_arrival",
                "theta_arrival",
                "outcome",
                "t_end",
                "x_end",
                "y_end",
                "t_sensed",
                "t_engaged",
            )
        }
        for it in self.intruders:
            if it.state != DONE:
                it.x_end, it.y_end = it.pos(h)
                it.t_end = h
                it.outcome = "active"
            counts[it.outcome] += 1
            intr["intruder"].append(it.id)
            intr["t_arrival"].append(it.t_arrival)
            intr["theta_arrival"].append(it.theta)
            intr["outcome"].append(it.outcome)
            intr["t_end"].append(it.t_end)
            intr["x_end"].append(it.x_end)
            intr["y_end"].append(it.y_end)
            intr["t_sensed"].append(it.t_sensed)
            intr["t_engaged"].append(it.t_engaged)
        n = len(self.intruders)
        trial = {
            "horizon": h,
            **outcome_counts(counts, n),
            "plan_deviations": self.plan_deviations,
            "events": self.n_events,
            "epochs": self.n_epochs,
            "solves": solves,
            "wall_seconds": wall,
        }
        tables: dict[str, dict[str, list[Any]]] = {}
        tables["trials"] = _with_labels(labels, {k: [v] for k, v in trial.items()}, 1)
        tables["intruders"] = _with_labels(labels, intr, n)
        if self.opt.record_path:
            path: dict[str, list[Any]] = {
                k: []
                for k in (
                    "seg",
                    "t_start",
                    "t_end",
                    "x_start",
                    "y_start",
                    "x_end",
                    "y_end",
                    "vx",
                    "vy",
                    "mode",
                    "target",
                )
            }
            for i, (leg, m, tg) in enumerate(self.d.flown):
                path["seg"].append(i)
                path["t_start"].append(leg.t0)
                path["t_end"].append(leg.t1)
                path["x_start"].append(leg.x0)
                path["y_start"].append(leg.y0)
                path["x_end"].append(leg.x1)
                path["y_end"].append(leg.y1)
                vx, vy = leg.velocity
                path["vx"].append(vx)
                path["vy"].append(vy)
                path["mode"].append(m)
                path["target"].append(tg)
            tables["defender_path"] = _with_labels(labels, path, len(self.d.flown))
        if self.opt.record_events:
            tables["events"] = _with_labels(labels, self.events, len(self.events["t"]))
        return TrialResult(tables, trial)


def _penetrates(px: float, py: float, vx: float, vy: float, span: float, radius: float) -> bool:
    """Does the relative motion p + v t, 0 <= t <= span, come within radius - LENGTH_TOL?

    Contacts shallower than the length tolerance (grazing touches) are not sensing events:
    counting them would let rounding alternate entry and exit at one instant.
    """
    v2 = vx * vx + vy * vy
    t = 0.0 if v2 == 0.0 else min(span, max(0.0, -(px * vx + py * vy) / v2))
    if not math.isfinite(t):
        t = 0.0
    return math.hypot(px + vx * t, py + vy * t) < radius - LENGTH_TOL


def _segments(legs: list[Leg]) -> list[tuple[float, float, float, float, float, float]]:
    """(t0, t1, x0, y0, vx, vy) of each leg with positive duration, then an endless hold."""
    out = []
    for leg in legs:
        if leg.t1 > leg.t0:
            vx, vy = leg.velocity
            out.append((leg.t0, leg.t1, leg.x0, leg.y0, vx, vy))
    last = legs[-1]
    out.append((last.t1, math.inf, last.x1, last.y1, 0.0, 0.0))
    return out


def _bounding_box(legs: list[Leg]) -> tuple[float, float, float, float]:
    """(xmin, xmax, ymin, ymax) of every leg's end points: the defender's whole path, holds included."""
    xs = [v for leg in legs for v in (leg.x0, leg.x1)]
    ys = [v for leg in legs for v in (leg.y0, leg.y1)]
    return min(xs), max(xs), min(ys), max(ys)


def outcome_counts(counts: dict[str, int], n: int) -> dict[str, Any]:
    """The trials-table counts of one trial: arrivals, each outcome, capture fraction."""
    return {
        "n_arrived": n,
        "n_captured": counts["captured"],
        "n_breached": counts["breached"],
        "n_escaped": counts["escaped"],
        "n_active": counts["active"],
        "capture_fraction": counts["captured"] / n if n else math.nan,
    }


def _with_labels(labels: dict[str, Any], cols: dict[str, list[Any]], n: int) -> dict[str, list[Any]]:
    out = {k: [v] * n for k, v in labels.items()}
    out.update(cols)
    return out


def run_trial(spec: TrialSpec, rng: np.random.Generator) -> TrialResult:
    """Play one trial to its horizon; the arrival schedule is drawn from ``rng`` up front."""
    return Game(spec, rng).run()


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
    )


def run_lockstep(specs: Sequence[TrialSpec], rng: Callable[[], np.random.Generator]) -> list[TrialResult]:
    """Play trials that differ only in their strategies on one shared game (same arrivals).

    The members share every event and every engagement solve for as long as they choose the
    same intruder at every epoch; where they first choose differently, each group of members
    that agrees is played again from the start (recursively, in lockstep), so every result is
    exactly what `run_trial` gives the member alone (``wall_seconds`` aside: each member is
    charged its share of the wall time of every game it took part in). ``rng()`` must return
    a fresh generator with the trial's stream on every call. Incompatible specs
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
            out[i] = game._results(
                charged[i] + wall / len(group), specs[i].labels, game.n_solves + game.member_solves[k]
            )
    return [r for r in out if r is not None]
