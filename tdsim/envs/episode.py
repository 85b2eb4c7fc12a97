"""One episode of a learning environment: a scenario cell's trial played by the `Driver`.

Shared by the single-defender Gymnasium environment and the PettingZoo team environment:
building the trial from a scenario exactly as `tdsim run` does (`tdsim.io.trial_specs.cell_spec`,
`trial_rng`), stepping to the next decision worth showing, and counting what happened since
the last step.

A decision is shown only if at least one of its K shown slots is capturable (for a team: for at
least one free defender); every other pending decision has the idle run as its only answer and
is answered so here. A pending decision is seen through one `View` per free defender: the
single-defender `PendingDecision`, or every free defender of a team epoch's `PendingTeamDecision`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from tdsim.engine import (
    Candidate,
    Decision,
    Driver,
    Intruder,
    PendingDecision,
    PendingTeamDecision,
    TrialResult,
    TrialSpec,
)
from tdsim.engine.attacker import PendingCapture, PendingSpawn
from tdsim.engine.decisions import DecisionContext, Strategy
from tdsim.envs.arguments import MAX_SEED, integer, max_candidates_of, trial_of
from tdsim.envs.observation import announced_slots, capturable_mask, ordered
from tdsim.io.scenario import Cell, Plan, load_scenario, parse_scenario
from tdsim.io.trial_specs import cell_spec, trial_columns, trial_rng
from tdsim.model.engagement import Engagement
from tdsim.model.geometry import Point

ScenarioSource = str | Path | Mapping[str, Any] | Plan
AttackerDecision = PendingSpawn | PendingCapture
"""The intruders' side's decisions (`tdsim.engine.attacker`), when an attacker plays."""
"""A scenario file's path, a mapping in the scenario schema, or a parsed `Plan`."""


class AgentStrategy:
    """The spec's strategy in an environment: the agent answers every decision, so this one never does."""

    name = "agent"

    def choose(self, ctx: DecisionContext) -> int | None:
        raise RuntimeError(
            f"a decision at t={ctx.time!r} was left to the spec's strategy: an environment's decisions "
            "are answered by its agent (step the environment to the horizon before reading its result)"
        )


def load_cell(scenario: ScenarioSource, cell: int | None, overrides: Mapping[str, Any] | None) -> tuple[Plan, Cell]:
    """The scenario's plan and the one cell an environment plays (``cell``: its index in the grid)."""
    ov = dict(overrides or {})
    if isinstance(scenario, Plan):
        if ov:
            raise ValueError("overrides: not applicable to a parsed Plan; pass the path or the mapping instead")
        plan = scenario
    elif isinstance(scenario, Mapping):
        plan = parse_scenario(yaml.safe_dump(dict(scenario), sort_keys=False), source="<mapping>", overrides=ov)
    else:
        plan = load_scenario(scenario, overrides=ov)
    n = len(plan.cells)
    if cell is None:
        if n != 1:
            raise ValueError(
                f"scenario {plan.scenario.name!r} expands to {n} cells (a list in game, arrivals or defender); "
                f"pass cell=k with 0 <= k < {n} to choose one"
            )
        return plan, plan.cells[0]
    if isinstance(cell, (bool, np.bool_)) or not isinstance(cell, (int, np.integer)) or not 0 <= cell < n:
        kind = (
            ValueError if isinstance(cell, (int, np.integer)) and not isinstance(cell, (bool, np.bool_)) else TypeError
        )
        raise kind(f"cell={cell!r}: must be an integer with 0 <= cell < {n} (the scenario's cells)")
    return plan, plan.cells[int(cell)]


NOT_COPYABLE = (
    "an environment cannot be pickled or copied (copy.deepcopy) after reset(): the game in progress is a live "
    "SimPy process; copy it before reset(), or build another environment from the same scenario and "
    "reset(seed=s, options={'trial': i}) to replay the trial"
)


@dataclass(frozen=True)
class View:
    """One free defender's part of a pending decision, as its agent sees it."""

    defender: int
    position: Point
    slots: list[Candidate]
    """the shown candidates, closest to the target centre first (`observation.ordered`)"""
    mask: list[bool]
    """per shown slot: capturable by this defender"""
    engagement: Callable[[int], Engagement | None]
    """this defender's planner engagement of an intruder id (cached)"""

    @property
    def deciding(self) -> bool:
        return any(self.mask)


def single_view(defender: int, ctx: DecisionContext, max_candidates: int) -> View:
    """One defender's view of its decision context."""
    slots = ordered(ctx.candidates, max_candidates)
    return View(defender, ctx.defender, slots, capturable_mask(slots, ctx.engagement), ctx.engagement)


def views_of(decision: Decision, max_candidates: int) -> tuple[dict[int, View], bool]:
    """Every free defender's view of ``decision``, and whether some had more candidates than slots."""
    if isinstance(decision, PendingDecision):
        view = single_view(decision.defender, decision.context, max_candidates)
        return {decision.defender: view}, len(decision.candidates) > max_candidates
    out: dict[int, View] = {}
    truncated = False
    positions = decision.context.positions
    for d in decision.free:
        cands = decision.candidates(d)
        truncated = truncated or len(cands) > max_candidates

        def engagement(i: int, d: int = d) -> Engagement | None:
            return decision.engagement(d, i)

        slots = ordered(cands, max_candidates)
        out[d] = View(d, positions[d], slots, capturable_mask(slots, engagement), engagement)
    return out, truncated


@dataclass
class Counts:
    """What happened in the game during one environment step."""

    arrivals: int = 0
    captures: int = 0
    breaches: int = 0
    escapes: int = 0
    decisions_skipped: int = 0
    """pending decisions without a capturable shown slot, answered with the idle run"""
    decisions_truncated: int = 0
    """decisions (shown or skipped) with more candidates than slots: raise K if this is not zero"""
    captures_by: dict[int, int] = field(default_factory=dict)
    """captures per defender id"""

    def as_info(self) -> dict[str, int]:
        return {
            "arrivals": self.arrivals,
            "captures": self.captures,
            "breaches": self.breaches,
            "escapes": self.escapes,
            "decisions_skipped": self.decisions_skipped,
            "decisions_truncated": self.decisions_truncated,
        }


class Episode:
    """A trial of one scenario cell played decision by decision."""

    def __init__(self, plan: Plan, cell: Cell, max_candidates: int, attacker: bool = False) -> None:
        max_candidates = max_candidates_of(max_candidates)
        self.attacker = attacker
        """the intruders' spawn angles and capture points are decided by an agent too"""
        self.plan = plan
        self.cell = cell
        self.max_candidates = max_candidates
        self.warning_time = cell.options.warning_time
        self.max_announced = announced_slots(cell.arrivals, self.warning_time)
        """Announcement slots of the observation (0 without a warning time)."""
        self.horizon = plan.scenario.run.horizon
        self.seed = plan.scenario.run.seed
        self.trial = 0
        self.driver: Driver | None = None
        self.pending: Decision | AttackerDecision | None = None
        self.views: dict[int, View] = {}
        """Per free defender of the pending decision: what its agent sees (empty at the horizon)."""
        self._deciding: list[int] = []
        """The defenders of ``views`` with a capturable shown slot (`deciding`)."""
        self._seen = 0
        self._watch: list[Intruder] = []
        self._result: TrialResult | None = None
        self._counts = Counts()
        """The counts of the step being played (`_screen` adds to them)."""
        self._screened: tuple[DecisionContext, View] | None = None
        """The context `_screen` found deciding (the decision the driver returns next) and its view."""

    def __getstate__(self) -> dict[str, Any]:
        if self.driver is not None:
            raise TypeError(NOT_COPYABLE)
        return self.__dict__.copy()

    def spec(self, trial: int) -> TrialSpec:
        return cell_spec(self.cell, self.plan.scenario.name, trial, self.horizon, AgentStrategy())

    def scenario_strategy(self) -> Strategy:
        """The scenario's own ``defender.strategy`` (what `tdsim run` plays; the agent replaces it)."""
        return cell_spec(self.cell, self.plan.scenario.name, self.trial, self.horizon).strategy

    @property
    def deciding(self) -> list[int]:
        """The defenders whose agents act now: free, with at least one capturable shown slot."""
        return list(self._deciding)

    @property
    def slots(self) -> list[Candidate]:
        """The first deciding defender's shown slots (the single-defender environment's)."""
        deciding = self._deciding
        return self.views[deciding[0]].slots if deciding else []

    @property
    def mask(self) -> list[bool]:
        deciding = self._deciding
        return self.views[deciding[0]].mask if deciding else []

    def _show(self, pending: Decision | AttackerDecision | None, views: dict[int, View]) -> None:
        self.pending, self.views = pending, views
        self._deciding = [d for d, v in views.items() if v.deciding]

    def start(self, seed: int, trial: int) -> Counts:
        """Start trial ``trial`` of ``seed`` (the stream `tdsim run` uses); plays to the first shown decision."""
        trial = trial_of(trial)
        seed = integer(seed, "seed", 0, MAX_SEED)
        self.seed, self.trial = seed, trial
        self.driver = Driver(self.spec(trial), trial_rng(seed, trial), attacker=self.attacker, screen=self._screen)
        self._screened = None
        self._seen = 0
        self._watch = []
        self._result = None
        return self.advance()

    @property
    def started(self) -> bool:
        return self.driver is not None

    @property
    def done(self) -> bool:
        return self.driver is not None and self.pending is None

    @property
    def now(self) -> float:
        """The game time: the pending decision's, or the horizon once the episode is done."""
        if self.driver is None or self.pending is None:
            return self.horizon
        return self.driver.now

    def advance(self) -> Counts:
        """Play to the next decision with a capturable shown slot (pending) or the horizon (None)."""
        driver = self.driver
        if driver is None:
            raise RuntimeError("the episode has not started: call reset() first")
        counts = self._counts = Counts()
        while (decision := driver.next_decision()) is not None:
            if isinstance(decision, (PendingSpawn, PendingCapture)):
                self._show(decision, {})
                self._count(counts)
                return counts
            screened, self._screened = self._screened, None
            if screened is not None and isinstance(decision, PendingDecision) and screened[0] is decision.context:
                views = {decision.defender: screened[1]}  # counted by _screen
            else:
                views, truncated = views_of(decision, self.max_candidates)
                counts.decisions_truncated += truncated
            if any(v.deciding for v in views.values()):
                self._show(decision, views)
                self._count(counts)
                return counts
            counts.decisions_skipped += 1
            _answer(decision, {})
        self._show(None, {})
        self._count(counts)
        return counts

    def _screen(self, defender: int, ctx: DecisionContext) -> bool:
        """The driver's screen of a one-defender decision: shown if a shown slot is capturable;
        otherwise counted as skipped here and answered idle by the game."""
        k = self.max_candidates
        slots = ordered(ctx.candidates, k)
        mask = capturable_mask(slots, ctx.engagement)
        counts = self._counts
        if len(ctx.candidates) > k:
            counts.decisions_truncated += 1
        if True in mask:
            self._screened = (ctx, View(defender, ctx.defender, slots, mask, ctx.engagement))
            return True
        counts.decisions_skipped += 1
        return False

    def answer_slot(self, slot: int | None) -> None:
        """Answer a single deciding defender's decision: the intruder in ``slot``, or None (idle)."""
        deciding = self._deciding
        if len(deciding) != 1:
            raise RuntimeError(f"answer_slot: {len(deciding)} defenders decide now; use answer_slots")
        pending = self.pending
        if isinstance(pending, PendingDecision):  # the one-defender decision: its answer is the intruder
            pending.answer(None if slot is None else self.views[deciding[0]].slots[slot].id)
            return
        self.answer_slots({deciding[0]: slot})

    def answer_slots(self, slots: Mapping[int, int | None]) -> None:
        """Answer the pending decision: per free defender a shown slot, or None (idle; also if left out)."""
        pending = self.pending
        if pending is None:
            raise RuntimeError("no pending decision: the episode is at its horizon; call reset()")
        if isinstance(pending, (PendingSpawn, PendingCapture)):
            raise RuntimeError(f"the pending decision is the intruders' ({type(pending).__name__}), not a defender's")
        choices = {d: None if k is None else self.views[d].slots[k].id for d, k in slots.items()}
        _answer(pending, choices)

    @property
    def attacker_pending(self) -> AttackerDecision | None:
        """The intruders' decision waiting for the attacker (None: none now)."""
        pending = self.pending
        return pending if isinstance(pending, (PendingSpawn, PendingCapture)) else None

    def _count(self, counts: Counts) -> None:
        game = self.driver.game if self.driver is not None else None
        if game is None:
            return
        fresh = game.intruders[self._seen :]
        counts.arrivals += len(fresh)
        self._seen = len(game.intruders)
        watch = self._watch + fresh
        still = []
        for it in watch:
            outcome = it.outcome
            if outcome == "active":
                still.append(it)
            elif outcome == "captured":
                counts.captures += 1
                counts.captures_by[it.captured_by] = counts.captures_by.get(it.captured_by, 0) + 1
            elif outcome == "breached":
                counts.breaches += 1
            elif outcome == "escaped":
                counts.escapes += 1
        self._watch = still

    def result(self) -> TrialResult:
        """The trial's tables once the episode reached its horizon (as `run_trial` gives them)."""
        if self.driver is None or not self.done:
            raise RuntimeError("the episode has not reached its horizon: step it until terminated")
        if self._result is None:
            self._result = self.driver.result()
        return self._result

    def engine_choices(self) -> dict[int, int | None]:
        """What the scenario's own rules would answer now (its strategy, its team assignment)."""
        pending = self.pending
        if pending is None:
            raise RuntimeError("no pending decision: the episode is at its horizon")
        if isinstance(pending, (PendingSpawn, PendingCapture)):
            return {}  # the intruders decide now: no defender does
        strategy = self.scenario_strategy()
        if isinstance(pending, PendingTeamDecision):
            return pending.engine_answer(strategy)
        return {pending.defender: strategy.choose(pending.context)}

    def summary(self) -> dict[str, Any]:
        """The trial's row of the trials table, with the columns `tdsim run` adds."""
        res = self.result()
        row = {k: v[0] for k, v in res.tables["trials"].items()}
        row.update({k: v[0] for k, v in trial_columns(self.cell, self.seed).items()})
        return row


def _answer(decision: Decision, choices: Mapping[int, int | None]) -> None:
    """Answer either kind of pending decision with ``{defender: intruder or None}``."""
    if isinstance(decision, PendingTeamDecision):
        decision.answer(choices)
    else:
        decision.answer(choices.get(decision.defender))
