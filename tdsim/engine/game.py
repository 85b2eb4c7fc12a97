"""One trial as a SimPy model: processes that jump between closed-form events.

Processes
---------
* arrivals: sleeps until each scheduled arrival, creates the intruder, and wakes the
  defenders that have no target (and, under ``replan='arrival'``, those still approaching one).
* one process per intruder, its lifecycle from arrival to fate: it sleeps on a timer until its
  next event. A radial run at speed nu ends in a breach at ``t_arrival + rho_T/nu`` unless a
  contact with a defender (`contacts`) starts a full-information phase, which the pair's
  Apollonius circle decides (`rules`).
* one process per defender: decision epochs (after each capture, at each arrival while it
  has no target, and whenever its target's fate changes). At an epoch the defender's decider
  picks a target among the capturable intruders (`decisions`) and the defender follows the
  planner's legs; with none it runs radially toward the centre, stopping at its stop radius.

Decisions (`tdsim.engine.epochs.Epochs`): the built-in path calls the strategy synchronously
inside the epoch. With ``outside=True`` the epoch publishes a `PendingDecision` and the
defender's process waits on its event (a team epoch: one `PendingTeamDecision` for every free
defender, on which the epoch's process waits); `tdsim.engine.driver.Driver` steps the game to
each pending decision and answers it. Wake-ups that arrive while a decision is pending are
queued and re-checked after the answer. `Game.commit` is how a decision becomes a flight.

Nothing is granted because a plan expected it: a planned engagement happens only if the
defender really is on the sensing boundary at the planned instant and was not sensed before;
contacts of the target that the plan did not foresee are counted (``plan_deviations``; zero
with the sensing-safe planner).

Contacts are kept per (defender, intruder) pair: when a defender's legs change only its
pairs are recomputed, and an intruder whose next event moved gets a new timer at once, onto which
its process's wait is moved: no process is ever interrupted (SimPy's timeouts cannot be
cancelled: the old one, no longer the intruder's, wakes no one when it fires; a defender is woken
by a `tdsim.engine.scheduling.Wakeup`, the cause as the value of its wait).
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Sequence
from dataclasses import replace
from typing import Any

import numpy as np
import simpy
from simpy.events import URGENT

from tdsim.engine.announcements import Announcements
from tdsim.engine.assignment import PendingTeamDecision
from tdsim.engine.attacker import OutsideAttacker
from tdsim.engine.bodies import CHASE, DONE, RADIAL, RUN, Defender, Intruder, Segment, leg_geometry, plan_on_clock
from tdsim.engine.capture_points import CapturePoints
from tdsim.engine.contacts import first_entry, first_exit
from tdsim.engine.decisions import Announcement, PendingDecision, Strategy
from tdsim.engine.epochs import Diverged, Epochs
from tdsim.engine.idle_paths import blocking, decide_again_at, guard, radial_first
from tdsim.engine.intersection_contacts import joint_full_info, members
from tdsim.engine.pair_games import PairGames
from tdsim.engine.recorder import Recorder
from tdsim.engine.rules import capture_duration_formula, contact_response
from tdsim.engine.scheduling import Wakeup, run_until, timer
from tdsim.engine.spawn_angles import AngleRule, angle_rule_for, angles_of
from tdsim.engine.specification import TrialResult, TrialSpec

__all__ = ["INTERVAL_SAMPLES", "Diverged", "Game", "run_trial"]
from tdsim.model import engagement as eng
from tdsim.model import geometry as geo
from tdsim.model import jit, tolerances
from tdsim.model.arrivals import angle_candidates, angles_name
from tdsim.model.capture_set import capture_run
from tdsim.model.defender_speed import at_defender_speed, check_pairs, pair_params
from tdsim.model.engagement import Engagement, Leg
from tdsim.model.geometry import Point
from tdsim.model.tolerances import PairTolerances

INTERVAL_SAMPLES = 513
"""Samples of theta_max's first search under ``capturable_set: interval`` (the bounded refinement
then finds the maximum to ~1e-15 on the paper's parameters; 4097 costs 2.5x as much per epoch)."""

Wake = tuple[str, int]
"""A defender's wake-up: (cause, the defender's version when it was sent)."""
Event = tuple[float, str, int]
"""An intruder's next event: (time, kind, the defender of the pair it comes from, -1 for its own)."""


class Game:
    """One trial of the game. Use `run_trial`, `run_lockstep` or `tdsim.engine.driver.Driver`.

    ``members``: strategies played in lockstep on this one game (default: the spec's). All must
    choose alike at every epoch, or the run stops with `Diverged`. ``outside``: decisions are
    published as `PendingDecision` for an outside decider instead of asking the strategy.
    """

    def __init__(
        self,
        spec: TrialSpec,
        rng: np.random.Generator,
        members: Sequence[Strategy] | None = None,
        outside: bool = False,
        attacker: bool = False,
    ):
        jit.warm_if_compiled()  # compile (or load) the kernels now, before any clock of this game starts
        self.spec = spec
        self.p = spec.params
        self.opt = spec.options
        self.env = simpy.Environment()
        self.schedule = spec.arrivals.schedule(spec.horizon, rng)
        # sequential arrivals (`SequentialArrivals`): the end of the last intruder in play fires
        # `next_due`, on which the arrivals process waits; `count` ends the trial at `end_time`
        source = getattr(spec.arrivals, "base", spec.arrivals)  # through HeterogeneousArrivals
        self.triggered: bool = getattr(source, "triggered", False)
        self.count: int | None = getattr(source, "count", None) if self.triggered else None
        self.next_due: simpy.Event | None = None
        self.angle_rule: AngleRule | None = angle_rule_for(spec.arrivals, spec.options.planner_config)
        """Chooses each spawn's angle at the spawn (`tdsim.engine.spawn_angles`); None: the schedule's.
        May be replaced before the game is played (an outside attacker)."""
        self.n_ended = 0
        self.finished = False
        self.end_time = spec.horizon
        self.intruders: list[Intruder] = []
        self.alive: dict[int, Intruder] = {}
        team = spec.team
        self.team = team
        if team.size > 1 and self.opt.capture_time == "printed":
            raise ValueError(
                "capture_time='printed' is a hypothesis about the paper's one-defender game; "
                f"a team is set (team.size={team.size})"
            )
        starts = team.start_points(self.p.guaranteed_radius)
        self.defenders = [Defender(k, starts[k], v) for k, v in enumerate(team.defender_speeds())]
        problems = check_pairs(self.p, team.defender_speeds(), check=self.p.check_assumption)
        if problems:
            raise ValueError("; ".join(problems))
        self.intersect = team.contact == "intersect" and len(self.defenders) > 1
        """Contacts with several sensed defenders are decided by their discs' intersection."""
        self.pair_games = PairGames(self.p, team.defender_speeds())
        """The game and tolerances of each (defender, intruder type) pair."""
        self._time_tol = PairTolerances(self.p, self.p, 1.0).time
        """The watchdog's tolerance (the game's own intruders')."""
        self._tiny = tolerances.tiny_length(self.p)
        self._safe_planner = self.opt.planner == "safe"
        self._interval_set = self.opt.capturable_set == "interval"
        self.plan_deviations = 0
        self._decide_at: dict[int, float] = {}
        """Per defender: the instant `stays_idle` last set for it to decide again."""
        self._held: set[int] = set()
        """Defenders whose idle flight the guard cut to a hold or a step aside since they last engaged: until back
        in the disc of their station's radius, their return enters it radially first (`_go_idle`)."""
        self.running: Intruder | None = None
        """The intruder whose event is being handled (it recomputes its next event itself)."""
        self.capture_points = (
            None
            if self.opt.capture_point == "farthest"
            else CapturePoints(self, self.opt.capture_point, self.opt.capture_candidates)
        )
        """The intruders' capture-point rule; None: the farthest point, the engine's own path."""
        self.attacker = OutsideAttacker(self) if attacker else None
        """The intruders' spawn angles and capture points decided from outside (`tdsim.engine.attacker`)."""
        self.epochs = Epochs(self, [spec.strategy] if members is None else list(members), outside)
        """The decisions: requests, pending decisions, the first-intruder rule, the counters."""
        self.rec = Recorder(self.opt.record_events, self.opt.record_path, self.opt.record_intruder_path)
        self.log = self.rec.log
        self.idle: str = team.idle or (self.opt.idle_stop if len(self.defenders) == 1 else "station")
        self.r_stop = [
            float(self.opt.idle_radius or 0.0)
            if self.idle == "radius"
            else max(0.0, pair_params(self.p, d.speed).guaranteed_radius)
            if self.idle == "guaranteed"
            else 0.0
            for d in self.defenders
        ]
        """Per defender: where its idle radial run stops (the guaranteed radius of its own game)."""
        # the defenders first: they must be waiting before the first arrival wakes them
        for d in self.defenders:
            d.proc = self.env.process(self._defender(d))
        self.announcements: Announcements | None = None
        """The arrivals announced before they spawn (None without a warning time)."""
        if self.opt.warning_time > 0:  # announced before the arrivals of the same instant spawn
            self.announcements = Announcements(
                self.schedule, self.opt.warning_time, self.p.speed_ratio, self.p.spawn_radius
            )
            self.env.process(self.announcements.process(self))
        self.arrivals_process: simpy.Process | None = self.env.process(self._arrivals())

    @property
    def pending(self) -> PendingDecision | PendingTeamDecision | None:
        """The decision an outside decider has yet to answer (`Epochs.pending`)."""
        return self.epochs.pending

    # -- processes ---------------------------------------------------------------------------
    def _arrivals(self) -> Any:
        env = self.env
        n_def = len(self.defenders)
        attacker, angle_rule = self.attacker, self.angle_rule  # set before play: read once, not per spawn
        pair_games = self.pair_games
        types = pair_games.types
        record_path = self.opt.record_intruder_path
        defenders = self.defenders
        replan_at_arrivals = self.opt.replan == "arrival"
        for idx, arr in enumerate(self.schedule):
            if self.triggered and idx > 0:
                self.next_due = env.event()
                yield self.next_due
                arr = replace(arr, t=env.now)
            elif arr.t > env._now:
                yield timer(env, arr.t - env._now)
            if attacker is not None and attacker.decided(idx):
                arr = attacker.spawned(idx, arr)
            elif angle_rule is not None:
                arr = replace(arr, theta=float(angle_rule.choose_angle(self, arr, env.now)))
            elif arr.theta != arr.theta:
                raise ValueError(f"arrival {idx}: its angle is chosen at the spawn, and the game has no angle rule")
            it = Intruder(idx, arr, pair_games.params_for(arr))
            it.pair_next = [None] * n_def
            p = it.p
            it.pair_p, it.pair_tol = types.get((p.speed_ratio, p.sensing_radius)) or pair_games.of_type(p)
            if record_path:
                it.path = []
            self.intruders.append(it)
            self.alive[idx] = it
            self.log(env.now, "arrival", idx, -1, (it.x0, it.y0))
            self._sleep(it, self._next_event(it))  # its first timer, before the defenders' wake-ups
            it.proc = env.process(self._lifecycle(it))
            for d in defenders:
                mode = d.mode  # `_wants_arrivals`, inline
                if mode == "idle" or (mode == "engage" and replan_at_arrivals):
                    self.wake(d, ("arrival", d.version))
        if self.triggered and self.count is None:
            self.next_due = env.event()
            yield self.next_due
            raise RuntimeError(
                f"arrivals: sequential: all {len(self.schedule)} angles drawn up front are used before the horizon "
                f"{self.spec.horizon!r}; set arrivals.count or a shorter horizon"
            )

    def sensing_radius_of(self, k: int) -> float:
        """Arrival ``k``'s sensing radius (its own, or the game's)."""
        r = self.schedule[k].sensing_radius
        return self.p.sensing_radius if r is None else r

    def announced(self) -> tuple[Announcement, ...]:
        """The arrivals announced and not yet spawned, by spawn time (empty without a warning time)."""
        a = self.announcements
        return () if a is None else a.announced(len(self.intruders))

    def _wants_arrivals(self, d: Defender) -> bool:
        return d.mode == "idle" or (d.mode == "engage" and self.opt.replan == "arrival")

    # -- an intruder's lifecycle: one process, never interrupted --------------------------------
    # The process sleeps on one SimPy timeout per next event. When that event moves (`reschedule`),
    # a new timer is set at once and the process's wait is moved onto it, as an interrupt would
    # move it but without the interrupt's own event and exception; the old timer stays in SimPy's
    # queue (timeouts cannot be cancelled) and, no longer the intruder's ``wake_timer``, wakes no one.
    def _lifecycle(self, it: Intruder) -> Any:
        """From arrival to fate: handle each next event when its timer fires, then sleep until the next."""
        while True:
            yield it.wake_timer  # set at the arrival, then by _sleep and moved by reschedule
            _, kind, who = it.wake_at
            self.running = it
            try:
                self._handle(it, kind, who)
            finally:
                self.running = None
            if it.state == DONE:
                return
            self._sleep(it, self._next_event(it))

    def _sleep(self, it: Intruder, ev: Event) -> None:
        """Set the intruder's timer to its next event ``ev`` (one that never fires when it has none)."""
        t_next = ev[0]
        if t_next == it.last_t:
            it.same_instant += 1
            if it.same_instant > 1000:
                raise RuntimeError(
                    f"intruder {it.id}: more than 1000 events at t={t_next!r} ({ev[1]}); "
                    "this is a tdsim bug, please report the scenario and seed"
                )
        else:
            it.same_instant, it.last_t = 0, t_next
        it.wake_at = ev
        if t_next == math.inf:
            it.wake_timer = self.env.event()  # nothing to wait for: only a reschedule moves it on
        else:
            env = self.env
            it.wake_timer = timer(env, max(0.0, t_next - env._now))

    def _defender(self, d: Defender) -> Any:
        env = self.env
        idle = env.event()  # never fires: an idle defender waits on it for a wake-up (`Wakeup`)
        while True:
            pending = self.epochs.start(d)
            if pending is not None:
                queued: list[Wake] = []
                while True:
                    wake = yield pending.answered  # None: answered; else a wake-up that came meanwhile
                    if wake is None:
                        break
                    queued.append(wake)
                if any(self._wakes(d, w) for w in queued):
                    continue  # a wake-up that came while the decision was pending: decide again
            while True:
                if d.mode == "engage" and math.isfinite(d.plan_t):
                    # watchdog: the planned contact must have happened by then
                    version = d.version
                    slack = 10 * self._time_tol.at(d.plan_t) + 8 * math.ulp(d.plan_t)
                    wake = yield env.timeout(max(0.0, d.plan_t - env.now) + slack)
                    if wake is None:  # the watchdog fired
                        if d.version == version and d.mode == "engage":
                            self._plan_failed(d)
                            break
                        continue
                else:
                    wake = yield idle  # only a wake-up resumes it
                if self._wakes(d, wake):
                    break

    def _wakes(self, d: Defender, wake: Wake) -> bool:
        """Does this wake-up start a new epoch? Not if stale, nor an arrival the defender ignores."""
        cause, version = wake
        if version != d.version or cause == "rearm":
            return False
        if cause == "announcement":
            return d.mode == "idle"
        return not (cause == "arrival" and not self._wants_arrivals(d))

    def wake(self, d: Defender, cause: Wake) -> None:
        """Wake ``d``'s process with ``cause`` (a new epoch if `_wakes` agrees); never itself, nor mid-decision."""
        if d.proc is not None and d.proc.is_alive and d.proc is not self.env.active_process and not d.deciding:
            Wakeup(d.proc, cause)

    # -- intruder events ---------------------------------------------------------------------
    def _next_event(self, it: Intruder) -> Event:
        if it.state == RUN or it.state == CHASE:
            return (it.t_stop, "arrive", -1)
        best: Event = (it.t_breach, "breach", -1)
        cache = it.pair_next
        for d in self.defenders:
            ev = cache[d.id]
            if ev is None:
                ev = cache[d.id] = self._pair_event(it, d)
            if ev[0] < best[0]:
                best = ev
        return best

    def _pair_event(self, it: Intruder, d: Defender) -> Event:
        """The next event of the (defender, intruder) pair before the intruder's breach (inf: none)."""
        now = self.env._now
        t_b = it.t_breach
        a = it.p.sensing_radius
        if d.target == it.id and d.mode == "engage" and math.isfinite(d.plan_t):
            tols = it.pair_tol[d.id]
            t_early = first_entry(it, d, now, a, min(d.plan_t, t_b), tols)
            if t_early < d.plan_t - tols.time.at(d.plan_t):
                return (t_early, "contact", d.id)
            return (d.plan_t, "planned", d.id)
        if d.id in it.in_contact:
            return (first_exit(it, d, now, a, t_b, it.pair_tol[d.id]), "exit", d.id)
        return (first_entry(it, d, now, a, t_b, it.pair_tol[d.id]), "contact", d.id)

    def moved(self, it: Intruder) -> None:
        """The intruder's own segment or contact state changed: its pairs are stale."""
        it.pair_next = [None] * len(self.defenders)

    def _handle(self, it: Intruder, kind: str, who: int) -> None:
        now = self.env._now
        if kind == "arrive":
            self._finish(it, it.end_kind, now)
        elif kind == "breach":
            self._finish(it, "breached", now)
        elif kind == "exit":
            it.in_contact.discard(who)
            self.moved(it)
        elif kind == "contact":
            d = self.defenders[who]
            is_target = d.engaging(it.id)
            if is_target:
                self.plan_deviations += 1
                self.log(now, "deviation", it.id, d.id, d.pos(now))
            self._full_info(it, d, now, is_target)
        elif kind == "planned":
            d = self.defenders[who]
            xd = d.pos(now)
            xa = it.pos(now)
            a = it.p.sensing_radius
            if math.hypot(xd[0] - xa[0], xd[1] - xa[1]) > a + it.pair_tol[d.id].planned.at(now):
                # the plan promised a contact the physics does not grant
                self.plan_deviations += 1
                self.log(now, "deviation", it.id, d.id, xd)
                self._plan_failed(d)
                return
            self._full_info(it, d, now, True)

    def _finish(self, it: Intruder, outcome: str, now: float) -> None:
        it.close_segment(now)
        x, y = it.pos(now)
        it.state = DONE
        it.outcome = outcome
        it.t_end, it.x_end, it.y_end = now, x, y
        if outcome == "captured":
            it.captured_by = it.reacts_to
        del self.alive[it.id]
        self.log(now, outcome, it.id, it.reacts_to, (x, y))
        if self.triggered:
            self._sequential_end(now)
        for d in self.defenders:
            if d.target == it.id:
                self.wake(d, ("target", d.version))

    def _sequential_end(self, now: float) -> None:
        """An intruder ended: the trial ends at the count-th, else the next arrival is due when none is left.

        The arrival is scheduled before the defenders' wake-ups (both urgent, in order), so the
        epoch after a capture already sees the next intruder.
        """
        self.n_ended += 1
        if self.count is not None and self.n_ended >= self.count:
            self.finished, self.end_time = True, now
        elif not self.alive and self.next_due is not None and not self.next_due.triggered:
            self.next_due._ok = True
            self.next_due._value = None
            self.env.schedule(self.next_due, URGENT)

    def _full_info(self, it: Intruder, d: Defender, now: float, is_target: bool) -> None:
        """Start of a full-information phase against ``d``: the pair's Apollonius circle decides
        (under ``contact: intersect``, the intersection of every sensed defender's disc)."""
        if self.intersect:
            team = members(self, it, d, now)
            if len(team) > 1:
                joint_full_info(self, it, d, team, now)
                return
        xa = it.pos(now)
        xd = d.pos(now)
        if math.isnan(it.t_sensed):
            it.t_sensed = now
        self.log(now, "sensed", it.id, d.id, xa)
        tol = it.pair_tol[d.id].tangency.at(now)
        resp = contact_response(
            it.pair_p[d.id], xa, xd, is_target, self.opt.non_target_escape, self.opt.breach_run, tol
        )
        nu = it.p.speed_ratio  # the intruder's own speed; the pair's ratio is it.pair_p[d.id]'s
        if resp.action != "resume" and len(self.defenders) > 1:
            for o in self.defenders:
                if o is not d and o.engaging(it.id):
                    self.wake(o, ("target", o.version))  # its target left the radial run
        if resp.action == "breach_run" or resp.action == "escape_run":
            it.state = RUN
            it.run_to(now, resp.point, nu, resp.outcome, d.id)
            if is_target:
                it.t_engaged = now
                self.wake(d, ("target", d.version))
        elif resp.action == "capture_run":
            it.state = CHASE
            it.t_engaged = now
            point = resp.point
            if self.attacker is not None:  # the outside decider chooses the point: hold until it does
                self.attacker.park(it, d, now, xa, xd, point)
                self.moved(it)
                self.reschedule(it)
                return
            if self.capture_points is not None:  # the intruder chooses where it is taken
                point = self.capture_points.choose(it, d, now, xa, xd, point)
                nu = capture_run(it.pair_p[d.id], xa, xd, point, nu, d.speed).intruder_speed
            elif self.opt.capture_time == "printed":  # the hypothesis: the capture ends when the printed formula says
                dur = capture_duration_formula(it.pair_p[d.id], xa, xd, +1.0)
                dist = math.hypot(resp.point[0] - xa[0], resp.point[1] - xa[1])
                nu = dist / dur if dur > 0.0 else nu
            it.run_to(now, point, nu, "captured", d.id)
            self.log(now, "engaged", it.id, d.id, xd)
            d.plan_t = math.nan
            self.set_legs(
                d, [Leg(now, it.t_stop, xd[0], xd[1], point[0], point[1])], [("chase", it.id)], "chase", it.id
            )
        else:
            it.in_contact.add(d.id)  # the defender is after someone else: resume the radial run
        self.moved(it)
        self.reschedule(it)

    def reschedule(self, it: Intruder) -> None:
        """The intruder's next event may have moved: if it did, set its new timer and move its wait there."""
        if it.state == DONE or it is self.running:
            return  # the running lifecycle recomputes its next event itself
        ev = self._next_event(it)
        if ev != it.wake_at:
            old = it.wake_timer
            self._sleep(it, ev)  # the old timer is stale from now on
            proc = it.proc
            if proc._target is old:  # else not started yet: its first yield takes the new timer
                resume = proc._resume
                old.callbacks.remove(resume)
                it.wake_timer.callbacks.append(resume)
                proc._target = it.wake_timer

    # -- defenders ------------------------------------------------------------------------------
    def set_legs(
        self,
        d: Defender,
        legs: list[Leg],
        modes: list[tuple[str, int]],
        mode: str,
        target: int,
        geometry: tuple[list[Segment], tuple[float, float, float, float]] | None = None,
    ) -> None:
        """``d`` flies ``legs`` from now (``geometry``: their `leg_geometry`, when the caller has it)."""
        if self.opt.record_path:
            Recorder.close_flown(d, self.env.now)
        d.legs = legs
        d.segs, d.box = leg_geometry(legs) if geometry is None else geometry
        d.leg_modes = modes
        d.mode = mode
        d.target = target
        k = d.id
        for other in self.alive.values():  # rescheduling handles no event: the dict does not change
            other.pair_next[k] = None
            if other.state == RADIAL:
                self.reschedule(other)

    def solve(self, it: Intruder, d: Defender, xd: Point) -> Engagement | None:
        """The pair's plan in real time: solved in the pair's speed-1 game, its clock scaled back."""
        xa = it.pos(self.env._now)
        pp = it.pair_p[d.id]
        if self._interval_set and not geo.is_capturable(pp, xd, xa, INTERVAL_SAMPLES):
            return None
        if self._safe_planner:
            plan = eng.earliest_engagement(pp, xd, xa, config=self.opt.planner_config)
        else:
            plan = eng.eq8_engagement(pp, xd, xa)
        if plan is None:
            return None
        if d.speed != 1.0:  # a defender of speed 1 plays the pair's game in real time
            plan = at_defender_speed(plan, d.speed)
        if len(self.defenders) > 1 and plan.method != "contact":
            # a flight that a teammate's reserved intruder would sense first is not flown (`idle_paths.blocking`)
            now = self.env.now
            if blocking(self, d, it.id, plan_on_clock(plan, now)[0], now):
                return None
        return plan

    def commit(self, d: Defender, xd: Point, it: Intruder | None, plan: Engagement | None) -> None:
        """Act on the epoch's decision: fly the plan toward ``it``, or go idle."""
        now = self.env.now
        self.log(now, "epoch", -1 if it is None else it.id, d.id, xd)
        if self.announcements is not None:
            self.announcements.waiting.pop(d.id, None)  # whatever it decides now, it waits for no one
        if it is None or plan is None:
            self._go_idle(d, xd)
            return
        self._held.discard(d.id)
        d.plan = plan
        if plan.method == "contact":
            d.plan_t = math.nan
            self.set_legs(d, [Leg(now, now, xd[0], xd[1], xd[0], xd[1])], [("engage", it.id)], "engage", it.id)
            self._full_info(it, d, now, True)
            return
        t_e = now + plan.tau
        legs, segs, box = plan_on_clock(plan, now)
        modes = [("engage", it.id)] * (len(legs) - 1) + [("chase", it.id)]
        d.plan_t = t_e
        self.set_legs(d, legs, modes, "engage", it.id, (segs, box))
        self.log(now, "plan", it.id, d.id, plan.point)
        if len(self.defenders) > 1:  # the new reservation may lie on a teammate's idle flight
            for o in self.defenders:
                if o is not d and o.mode == "idle":
                    self._reguard(o)

    def _go_idle(self, d: Defender, xd: Point) -> None:
        """No target: fly to the station, or radially toward the centre down to the stop radius."""
        now = self.env.now
        d.plan = None
        d.plan_t = math.nan
        hold = [Leg(now, now, xd[0], xd[1], xd[0], xd[1])]
        if self.announcements is not None:
            wait = self.announcements.waiting_flight(self, d, xd) if self.opt.warned_idle == "waiting_point" else None
            if wait is not None:  # fly to the waiting point of an announced arrival and hold there
                (wx, wy), k = wait
                dist = math.hypot(wx - xd[0], wy - xd[1])
                moves = dist > self._tiny
                legs = [Leg(now, now + dist / d.speed, xd[0], xd[1], wx, wy)] if moves else hold
                self.set_legs(d, legs, [("wait", k)], "idle", -1)
                return
        held = d.id in self._held
        if self.idle == "station":
            sx, sy = d.station
            dist = math.hypot(sx - xd[0], sy - xd[1])
            moves = dist > self._tiny
            legs = [Leg(now, now + dist / d.speed, xd[0], xd[1], sx, sy)] if moves else hold
            r, r_s = math.hypot(*xd), math.hypot(sx, sy)
            if r <= r_s + self._tiny:
                self._held.discard(d.id)
            elif held and moves:  # after a guarded hold, until back in the disc: into it first, radially
                legs = radial_first(now, xd, d.station, d.speed)
        else:
            r = math.hypot(*xd)
            r_stop = self.r_stop[d.id]
            if r > r_stop + self._tiny:
                s = r_stop / r
                end = (xd[0] * s, xd[1] * s)
                legs = [Leg(now, now + (r - r_stop) / d.speed, xd[0], xd[1], end[0], end[1])]
            else:
                legs = hold
        if len(self.defenders) > 1:
            legs = self._guarded(d, legs, held)
        self.set_legs(d, legs, [("idle", -1)] * len(legs), "idle", -1)
        self.stays_idle(d)

    def _guarded(self, d: Defender, legs: list[Leg], enter_first: bool = False) -> list[Leg]:
        """The idle legs kept out of the intruders a teammate is about to engage (`idle_paths.guard`)."""
        g = guard(self, d, legs, self.env.now, enter_first)
        if g.resume == g.resume:  # a hold: decide again when the reservation it respects ends
            self._held.add(d.id)
            self.env.process(self._resume_idle(d, d.version, g.resume))
        return g.legs

    def _reguard(self, d: Defender) -> None:
        """An idle defender's remaining flight (or hold), guarded against a reservation made after it was planned."""
        now = self.env.now
        x, y = d.pos(now)
        legs = [leg if leg.t0 >= now else Leg(now, leg.t1, x, y, leg.x1, leg.y1) for leg in d.legs if leg.t1 > now]
        legs = legs or [Leg(now, now, x, y, x, y)]
        g = guard(self, d, legs, now, d.id in self._held)
        if g.legs is not legs:  # a safe flight around, a hold or a step aside
            self.set_legs(d, g.legs, [("idle", -1)] * len(g.legs), "idle", -1)
        if g.resume == g.resume:
            self._held.add(d.id)
            self.env.process(self._resume_idle(d, d.version, g.resume))

    def stays_idle(self, d: Defender) -> None:
        """``d`` is idle after an epoch: it decides again when `idle_paths.decide_again_at` says (once per instant)."""
        t = decide_again_at(self, d) if len(self.defenders) > 1 else math.nan
        if t == t and self._decide_at.get(d.id) != t:
            self._decide_at[d.id] = t
            self.env.process(self._resume_idle(d, -1, t))

    def _resume_idle(self, d: Defender, version: int, t: float) -> Any:
        """Wake an idle defender at ``t`` unless it has decided since ``version`` (-1: whenever it decided)."""
        yield self.env.timeout(max(0.0, t - self.env.now))
        if d.mode == "idle" and version in (d.version, -1):
            self.wake(d, ("hold", d.version))

    def _plan_failed(self, d: Defender) -> None:
        """The planned engagement did not happen: hold here and decide again."""
        if d.mode != "engage":
            return
        d.plan_t = math.nan
        d.mode = "replan"
        for other in self.alive.values():
            other.pair_next[d.id] = None
        self.wake(d, ("target", d.version))

    def rearm(self, d: Defender) -> None:
        """Let the defender's process see its new plan (its watchdog waits on the plan's instant)."""
        if d.proc is not None and d.proc.is_alive and d.proc is not self.env.active_process:
            Wakeup(d.proc, ("rearm", d.version))

    # -- results -----------------------------------------------------------------------------
    def run(self) -> TrialResult:
        wall = self.play()
        return self.result(wall, self.spec.labels, self.epochs.solves())

    def play(self) -> float:
        """Play to the horizon (raises `Diverged`); returns the wall time spent."""
        t_start = _time.perf_counter()
        if self.triggered:
            env, horizon = self.env, self.spec.horizon
            while not self.finished and env.peek() < horizon:  # as env.run(until=horizon), or to the count
                env.step()
        else:
            run_until(self.env, self.spec.horizon)
        self.close()
        return _time.perf_counter() - t_start

    def close(self) -> None:
        """Close the flown paths at the end (the horizon, or the count-th end of sequential arrivals)."""
        if self.opt.record_path:
            for d in self.defenders:
                Recorder.close_flown(d, self.end_time)

    def result(self, wall: float, labels: dict[str, Any], solves: int) -> TrialResult:
        counters = {
            "plan_deviations": self.plan_deviations,
            "events": self.rec.n_events,
            "epochs": self.epochs.n_epochs,
            "solves": solves,
            "wall_seconds": wall,
        }
        angles = angles_of(self.spec.arrivals)
        team_columns = {  # table columns only: the summary stays the one-defender game's
            "angles": angles_name(angles),
            "angle_candidates": angle_candidates(angles),
            "team_size": len(self.defenders),
            "assignment": self.team.assignment_name,
            "contact": self.team.contact,
            "capture_point": self.opt.capture_point,
        }
        tables, trial = self.rec.tables(self.end_time, self.intruders, self.defenders, counters, labels, team_columns)
        return TrialResult(tables, trial)


def run_trial(spec: TrialSpec, rng: np.random.Generator) -> TrialResult:
    """Play one trial to its horizon; the arrival schedule is drawn from ``rng`` up front."""
    return Game(spec, rng).run()
