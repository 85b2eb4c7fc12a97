"""A deliberately simple time-stepped simulator of the same game (the usual way such games are run).

Fixed step ``dt``: every step advances all positions, then checks sensing (distance <= rho_A),
capture (the chase ends within one step) and breach (|x_A| <= r_T). Decisions use the same
strategies and the same engagement solver as the event engine, at the same decision epochs,
so on a fixed arrival sequence it must reproduce the engine's outcomes, and its event times
converge to the engine's as dt shrinks (first order: every event is detected up to one step
late). It serves as a cross-check and as the baseline of the speed benchmarks; it is not
used by the engine.
"""

from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass
from typing import Any

import numpy as np

from tdsim.engine import OUTCOMES, TrialResult, TrialSpec, outcome_counts
from tdsim.engine.rules import rational_breach_point
from tdsim.model import engagement as eng
from tdsim.model import geometry as geo
from tdsim.model.engagement import Engagement, Leg
from tdsim.model.geometry import Point
from tdsim.strategies import Candidate, DecisionContext


@dataclass
class _Body:
    id: int
    t_arrival: float
    theta: float
    x: float
    y: float
    vx: float
    vy: float
    mode: str = "radial"  # radial | run | chase | done
    goal: Point = (0.0, 0.0)
    goal_kind: str = ""
    outcome: str = "active"
    t_end: float = math.nan
    t_sensed: float = math.nan
    t_engaged: float = math.nan
    in_contact: bool = False


def run_reference(spec: TrialSpec, rng: np.random.Generator, dt: float) -> TrialResult:
    """Play one trial with a fixed time step; same arrivals (drawn from ``rng``), same decisions."""
    if not (dt > 0 and math.isfinite(dt)):
        raise ValueError(f"dt={dt!r}: must be a finite number > 0")
    if getattr(getattr(spec.arrivals, "base", spec.arrivals), "triggered", False):
        raise ValueError(
            f"arrivals={type(spec.arrivals).__name__}: the time-stepped reference plays scheduled arrivals only; "
            "sequential arrivals depend on the game (use run_trial)"
        )
    if spec.options.warning_time > 0:
        raise ValueError(
            f"warning_time={spec.options.warning_time!r}: the time-stepped reference plays the game without "
            "announcements (use run_trial)"
        )
    p, opt = spec.params, spec.options
    a, nu, rt = p.sensing_radius, p.speed_ratio, p.target_radius
    schedule = spec.arrivals.schedule(spec.horizon, rng)
    r_stop = max(0.0, p.guaranteed_radius if opt.idle_stop == "guaranteed" else 0.0)
    if opt.idle_stop == "radius":
        r_stop = float(opt.idle_radius or 0.0)
    bodies: list[_Body] = []
    nxt = 0
    # defender: a plan is a list of legs in absolute time; beyond the last leg it holds
    legs: list[Leg] = [Leg(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)]
    mode, target = "idle", -1
    plan_t = math.inf
    first_pending = opt.first_intruder == "paper"
    n_steps = 0
    t0 = _time.perf_counter()

    def dpos(t: float) -> Point:
        for leg in legs:
            if t <= leg.t1:
                return leg.position(t)
        return (legs[-1].x1, legs[-1].y1)

    def solve(b: _Body, xd: Point) -> Engagement | None:
        if opt.planner == "safe":
            return eng.earliest_engagement(p, xd, (b.x, b.y), config=opt.planner_config)
        return eng.eq8_engagement(p, xd, (b.x, b.y))

    def epoch(t: float) -> None:
        nonlocal legs, mode, target, plan_t, first_pending
        xd = dpos(t)
        cands = [b for b in bodies if b.mode == "radial"]
        chosen: tuple[_Body, Engagement] | None = None
        if first_pending and cands:
            first_pending = False
            b0 = min(cands, key=lambda b: b.id)
            e0 = eng.first_intruder_engagement(p, xd, (b0.x, b0.y))
            if e0 is not None:
                chosen = (b0, e0)
        if chosen is None and cands:
            by_id = {b.id: b for b in cands}
            views = []
            for b in cands:
                d = math.hypot(b.x - xd[0], b.y - xd[1])
                t_breach = b.t_arrival + p.tsr_width / p.speed_ratio
                views.append(Candidate(b.id, (b.x, b.y), math.hypot(b.x, b.y), d, d <= a, t_breach))
            ctx = DecisionContext(t, xd, views, lambda i: solve(by_id[i], xd))
            cid = spec.strategy.choose(ctx)
            if cid is not None:
                e = ctx.engagement(cid)
                assert e is not None
                chosen = (by_id[cid], e)
        if chosen is None:
            r = math.hypot(*xd)
            end = (xd[0] * r_stop / r, xd[1] * r_stop / r) if r > r_stop else xd
            legs = [Leg(t, t + max(0.0, r - r_stop), xd[0], xd[1], end[0], end[1])]
            mode, target, plan_t = "idle", -1, math.inf
            return
        b, e = chosen
        legs = [leg.shifted(t) for leg in e.legs]
        te = t + e.tau
        legs.append(Leg(te, te + e.capture_duration, e.point[0], e.point[1], *e.capture_point))
        mode, target, plan_t = "engage", b.id, te
        if e.method == "contact":
            full_info(b, t, True)

    def full_info(b: _Body, t: float, is_target: bool) -> None:
        nonlocal legs, mode, plan_t
        xd = dpos(t)
        if math.isnan(b.t_sensed):
            b.t_sensed = t
        # a step-late contact perturbs a tangent configuration by O(dt): tangency tolerance O(dt)
        out = geo.classify_contact(p, (b.x, b.y), xd, tol=2.0 * dt)
        if out.outcome == "breach" or (out.outcome == "escape" and (is_target or opt.non_target_escape == "escape")):
            goal = out.point
            if out.outcome == "breach" and opt.breach_run == "rational":
                goal = rational_breach_point(p, (b.x, b.y), xd)
            b.mode, b.goal, b.goal_kind = "run", goal, "breached" if out.outcome == "breach" else "escaped"
            if is_target:
                b.t_engaged = t
                mode, plan_t = "replan", math.inf
        elif out.outcome == "capture" and is_target:
            b.mode, b.goal, b.goal_kind, b.t_engaged = "chase", out.point, "captured", t
            legs = [Leg(t, t + out.duration, xd[0], xd[1], *out.point)]
            mode, plan_t = "chase", math.inf
        else:
            b.in_contact = True

    def finish(b: _Body, outcome: str, t: float) -> None:
        nonlocal mode
        b.mode, b.outcome, b.t_end = "done", outcome, t
        if b.id == target:
            mode = "replan"

    horizon = spec.horizon
    k = 0
    t = 0.0
    while t < horizon:
        # arrivals due by now (created at the spawn point at this step)
        woke = False
        while nxt < len(schedule) and schedule[nxt].t <= t:
            arr = schedule[nxt]
            rs = p.spawn_radius
            c, s = math.cos(arr.theta), math.sin(arr.theta)
            bodies.append(_Body(nxt, arr.t, arr.theta, rs * c, rs * s, -nu * c, -nu * s))
            nxt += 1
            woke = woke or mode == "idle" or (mode == "engage" and opt.replan == "arrival")
        if woke or mode == "replan" or k == 0:
            epoch(t)
        # checks at this step's positions
        xd = dpos(t)
        for b in bodies:
            if b.mode == "done":
                continue
            if b.mode == "radial":
                if math.hypot(b.x, b.y) <= rt:
                    finish(b, "breached", t)
                    continue
                d = math.hypot(b.x - xd[0], b.y - xd[1])
                if d <= a and not b.in_contact:
                    is_target = b.id == target and mode == "engage"
                    full_info(b, t, is_target)
                elif d > a:
                    b.in_contact = False
            elif b.mode in ("run", "chase") and math.hypot(b.goal[0] - b.x, b.goal[1] - b.y) <= nu * dt * 0.5:
                finish(b, b.goal_kind, t)
        if mode == "replan":
            epoch(t)
        # advance one step
        k += 1
        n_steps += 1
        t = k * dt
        for b in bodies:
            if b.mode == "radial":
                b.x += b.vx * dt
                b.y += b.vy * dt
            elif b.mode in ("run", "chase"):
                gx, gy = b.goal[0] - b.x, b.goal[1] - b.y
                g = math.hypot(gx, gy)
                step = min(g, nu * dt)
                if g > 0:
                    b.x += gx / g * step
                    b.y += gy / g * step
    wall = _time.perf_counter() - t0
    counts = dict.fromkeys(OUTCOMES, 0)
    intr: dict[str, list[Any]] = {
        k_: [] for k_ in ("intruder", "t_arrival", "outcome", "t_end", "t_sensed", "t_engaged")
    }
    for b in bodies:
        counts[b.outcome] += 1
        intr["intruder"].append(b.id)
        intr["t_arrival"].append(b.t_arrival)
        intr["outcome"].append(b.outcome)
        intr["t_end"].append(b.t_end if b.outcome != "active" else horizon)
        intr["t_sensed"].append(b.t_sensed)
        intr["t_engaged"].append(b.t_engaged)
    n = len(bodies)
    summary = {
        **outcome_counts(counts, n),
        "steps": n_steps,
        "wall_seconds": wall,
    }
    return TrialResult({"intruders": intr}, summary)
