"""Decisions from outside: step a game to each pending decision, answer it, step on.

Inversion of control for learning environments and external planners. The game publishes a
`PendingDecision` at every epoch that needs a decider (the first-intruder rule of the paper and
epochs without candidates are played by the engine itself)::

    driver = Driver(spec, rng)
    while (decision := driver.next_decision()) is not None:
        decision.answer(my_agent(decision.context))   # an intruder id, or None for the idle run
    result = driver.result()

With a built-in strategy as the agent (``decision.answer(strategy.choose(decision.context))``)
the tables equal `run_trial`'s to the last bit (tests/engine/test_driver.py, over the golden set).

Team games (several defenders, or a team rule): each team epoch is one `PendingTeamDecision`
for all its free defenders, answered with ``{defender: intruder or None}``; its
``engine_answer(strategy)`` is the engine's own rule (tests/engine/test_driver_teams.py)::

    while (decision := driver.next_decision()) is not None:
        if isinstance(decision, PendingTeamDecision):
            decision.answer({d: my_agent(decision.decision_context(d)) for d in decision.free})
"""

from __future__ import annotations

import time as _time

import numpy as np

from tdsim.engine.assignment import PendingTeamDecision
from tdsim.engine.attacker import PendingCapture, PendingSpawn
from tdsim.engine.decisions import PendingDecision
from tdsim.engine.epochs import Screen
from tdsim.engine.game import Game
from tdsim.engine.specification import TrialResult, TrialSpec

Decision = PendingDecision | PendingTeamDecision
"""What `Driver.next_decision` returns: one defender deciding alone, or a team epoch."""

AnyDecision = Decision | PendingSpawn | PendingCapture
"""With ``attacker=True`` also the intruders' decisions (`tdsim.engine.attacker`)."""


class Driver:
    """One trial played step by step; the spec's strategy is not consulted."""

    def __init__(
        self, spec: TrialSpec, rng: np.random.Generator, attacker: bool = False, screen: Screen | None = None
    ) -> None:
        self.spec = spec
        self.game = Game(spec, rng, outside=True, attacker=attacker)
        self.game.epochs.screen = screen
        """``screen(defender, context)`` False: a one-defender decision is not returned but answered
        None (the idle run) inside the game, as ``decision.answer(None)`` would (team epochs: all returned)."""
        self.attacker = self.game.attacker
        """With ``attacker=True``: the intruders' side decides from outside too (`tdsim.engine.attacker`)."""
        self._wall = 0.0
        self._closed = False

    @property
    def now(self) -> float:
        return float(self.game.env.now)

    @property
    def done(self) -> bool:
        return self._closed

    def next_decision(self) -> AnyDecision | None:
        """Run the game until a decision is pending (returned) or the horizon (None).

        Events strictly before the horizon are played, as in `run_trial`.
        """
        if self._closed:
            return None
        game = self.game
        side = self.attacker
        if side is not None and side.pending_capture is not None:
            return side.pending_capture
        if game.pending is not None:
            return game.pending
        env = game.env
        horizon = self.spec.horizon
        t0 = _time.perf_counter()
        try:
            if side is None and not game.triggered:  # the usual game: only a published decision stops the loop
                epochs, peek, step = game.epochs, env.peek, env.step
                while peek() < horizon:
                    step()
                    if epochs.pending is not None:
                        return epochs.pending
                game.close()
                self._closed = True
                return None
            while not game.finished and env.peek() < horizon:
                if side is not None and (spawn := side.spawn_due()) is not None:
                    return spawn
                env.step()
                if side is not None and side.pending_capture is not None:
                    return side.pending_capture
                if game.pending is not None:
                    return game.pending
            game.close()
            self._closed = True
            return None
        finally:
            self._wall += _time.perf_counter() - t0

    def result(self) -> TrialResult:
        """The trial's tables; plays the rest with the spec's strategy (and team rule) answering if needed."""
        strategy = self.spec.strategy
        while (decision := self.next_decision()) is not None:
            if isinstance(decision, PendingSpawn):
                decision.answer(decision.engine_theta)
            elif isinstance(decision, PendingCapture):
                decision.answer(decision.engine_point)
            elif isinstance(decision, PendingTeamDecision):
                decision.answer(decision.engine_answer(strategy))
            else:
                decision.answer(strategy.choose(decision.context))
        return self.game.result(self._wall, self.spec.labels, self.game.epochs.solves())
