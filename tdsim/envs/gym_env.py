"""`TargetDefenseEnv`: a Gymnasium environment whose step is a decision epoch of the exact game.

The agent chooses *which intruder to pursue*; between its decisions the event-driven engine
plays the game exactly (closed forms and root finding, no time step).

Construction: ``TargetDefenseEnv(scenario, max_candidates=8)`` with a scenario file's path,
a mapping in the scenario schema or a parsed `Plan`; ``cell=k`` picks a cell of a scenario
that expands to several, ``overrides={"run.horizon": 100}`` edits it as ``tdsim run`` does.
The scenario's ``defender.strategy`` (and ``weight``) is ignored, every other option applies,
``first_intruder: paper`` included (that engagement is played without asking the agent).

Reset: ``reset(seed=s, options={"trial": i})`` plays the arrivals of trial i of seed s, the
stream ``tdsim run`` uses for that scenario (``trial_rng(s, i)``). Without a seed the first
reset uses the scenario's ``run.seed``, later ones the next trial of the same seed; without
``trial`` a seeded reset starts at trial 0.

Observation: `tdsim.envs.observation` (K slots sorted by distance to the target centre,
closest first; the defender's position; the time; with a warning time, the announced arrivals),
a float64 ``Box`` with the bounds documented there.

Action: ``Discrete(K + 1)``: k < K pursues the intruder in slot k, K is the idle run.
``info["action_mask"]`` (int8, in every reset and step info; also `action_masks()`) marks the
capturable slots and idle. An action on a masked slot raises ValueError. ``action_space.sample()``
without a mask returns the one action allowed in every state, idle; for a uniform random allowed
action pass the mask: ``env.action_space.sample(mask=info["action_mask"])``.

Step: answers the decision, then plays the game to the next decision epoch at which at least
one shown slot is capturable; epochs with nothing to decide (no capturable shown slot) are
answered with the idle run and not shown. Intruders beyond the K closest are not offered.

Reward: ``capture * captures - breach * breaches + escape * escapes`` over the game time of the
step (weights ``reward_weights``, default (1, 1, 0)). What happened before the first shown
decision is in the reset's ``info["events"]`` and not rewarded. ``info["dt"]`` is the game time
the step took (for semi-Markov discounting), ``info["events"]`` counts arrivals, captures,
breaches, escapes, the decisions answered idle without asking (``decisions_skipped``) and the
decisions with more candidates than slots (``decisions_truncated``: while it is not zero, K is
too small for the agent to see every choice a strategy such as Earliest Breach would have).

Termination: the episode ends at the scenario's horizon with ``terminated=True`` (never
``truncated``): the horizon is part of the game, and the time is in the observation, which is
Gymnasium's criterion for termination rather than truncation. The final ``info["summary"]`` is
the trial's row of the trials table (n_arrived, n_captured, n_breached, capture_fraction, ...),
and `trial_result` holds every table of the trial.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from tdsim.engine import TrialResult
from tdsim.envs.arguments import action_index, options_of, seed_of
from tdsim.envs.drawing import draw_frame
from tdsim.envs.episode import Counts, Episode, ScenarioSource, load_cell
from tdsim.envs.observation import build, observation_bounds, radial_candidates

Observation = NDArray[np.float64]


class IdleDefaultDiscrete(spaces.Discrete):
    """``Discrete(K + 1)`` whose sample without a mask is idle (K), the action every state allows.

    Masks work as in Gymnasium: ``sample(mask=info["action_mask"])`` draws uniformly among the
    allowed actions.
    """

    def sample(self, mask: Any = None, probability: Any = None) -> np.int64:
        if mask is None and probability is None:
            return np.int64(self.start + self.n - 1)
        return super().sample(mask=mask, probability=probability)


def warn_unknown_options(options: Mapping[str, Any]) -> None:
    """Warn (not raise: PettingZoo's API test passes its own key) about reset options other than 'trial'."""
    unknown = sorted(set(options) - {"trial"})
    if unknown:
        warnings.warn(f"reset options {unknown} ignored; the only option is 'trial' (an integer >= 0)", stacklevel=3)


def reward_of(counts: Counts, weights: tuple[float, float, float], captures: int | None = None) -> float:
    """capture * captures - breach * breaches + escape * escapes (``captures``: override the count)."""
    w_capture, w_breach, w_escape = weights
    n = counts.captures if captures is None else captures
    return float(w_capture * n - w_breach * counts.breaches + w_escape * counts.escapes)


def check_weights(weights: tuple[float, float, float]) -> tuple[float, float, float]:
    w = tuple(float(x) for x in weights)
    if len(w) != 3 or not all(np.isfinite(w)):
        raise ValueError(f"reward_weights={weights!r}: must be three finite numbers (capture, breach, escape)")
    return (w[0], w[1], w[2])


class TargetDefenseEnv(gym.Env[Observation, np.int64]):
    """One defender choosing its target at decision epochs of the exact game (module docstring)."""

    metadata: dict[str, Any] = {"render_modes": ["rgb_array"], "render_fps": 4}  # noqa: RUF012 (Gymnasium's API)

    def __init__(
        self,
        scenario: ScenarioSource,
        max_candidates: int = 8,
        *,
        cell: int | None = None,
        overrides: Mapping[str, Any] | None = None,
        reward_weights: tuple[float, float, float] = (1.0, 1.0, 0.0),
        render_mode: str | None = None,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode={render_mode!r}: must be None or one of {self.metadata['render_modes']}")
        plan, chosen = load_cell(scenario, cell, overrides)
        self.episode = Episode(plan, chosen, max_candidates)
        self.max_candidates = max_candidates = self.episode.max_candidates
        self.reward_weights = check_weights(reward_weights)
        self.render_mode = render_mode
        ep = self.episode
        self.bounds = observation_bounds(chosen.params, ep.horizon, max_candidates, ep.max_announced, ep.warning_time)
        self.observation_space = spaces.Box(self.bounds.low, self.bounds.high, dtype=np.float64)
        self.action_space = IdleDefaultDiscrete(max_candidates + 1)
        self.idle = max_candidates

    # -- Gymnasium API -----------------------------------------------------------------------
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Observation, dict[str, Any]]:
        seed = seed_of(seed)  # before Gymnasium's own check, which raises its own error class
        opts = options_of(options)
        super().reset(seed=seed)
        ep = self.episode
        warn_unknown_options(opts)
        if seed is not None:
            trial = opts.get("trial", 0)
            counts = ep.start(seed, trial)
        else:
            trial = opts.get("trial", ep.trial + 1 if ep.started else 0)
            counts = ep.start(ep.seed, trial)
        assert ep.driver is not None
        n = len(ep.driver.game.defenders)
        if n != 1:
            raise ValueError(f"the game has {n} defenders: use tdsim.envs.TargetDefenseParallelEnv for teams")
        return self._observe(), self._info(counts, 0.0)

    def step(self, action: Any) -> tuple[Observation, SupportsFloat, bool, bool, dict[str, Any]]:
        ep = self.episode
        if not ep.started:
            raise RuntimeError("step() before reset(): call reset() first")
        if ep.done:
            raise RuntimeError("step() after the episode terminated at its horizon: call reset()")
        k = self._check_action(action)
        t0 = ep.now
        ep.answer_slot(None if k == self.idle else k)
        counts = ep.advance()
        info = self._info(counts, ep.now - t0)
        terminated = ep.done
        if terminated:
            info["summary"] = ep.summary()
        return self._observe(), reward_of(counts, self.reward_weights), terminated, False, info

    def render(self) -> NDArray[np.uint8] | None:
        if self.render_mode != "rgb_array":
            return None
        ep = self.episode
        if ep.driver is None:
            raise RuntimeError("render() before reset(): call reset() first")
        return draw_frame(ep.driver.game, ep.now, 0 if ep.pending is not None else None)

    # -- masks and results ---------------------------------------------------------------------
    def action_masks(self) -> NDArray[np.bool_]:
        """The current mask as booleans (the method sb3-contrib's MaskablePPO asks for)."""
        return self._mask().astype(bool)

    @property
    def trial_result(self) -> TrialResult:
        """Every table of the trial (as `run_trial` gives them), once the episode has terminated."""
        return self.episode.result()

    # -- internals -----------------------------------------------------------------------------
    def _mask(self) -> NDArray[np.int8]:
        shown = self.episode.mask
        return np.array([*shown, *[False] * (self.idle - len(shown)), True], dtype=np.int8)

    def _check_action(self, action: Any) -> int:
        k = action_index(action, "action", self.idle)
        if k is None:
            raise ValueError(f"action={action!r}: must be an integer in [0, {self.idle}] (slot k < {self.idle}, idle)")
        if k != self.idle and not (k < len(self.episode.mask) and self.episode.mask[k]):
            allowed = [int(i) for i in np.flatnonzero(self._mask())]
            reason = "empty" if k >= len(self.episode.slots) else "not capturable"
            raise ValueError(
                f"action={k}: slot {k} is masked ({reason}) at t={self.episode.now!r}; "
                f"allowed actions: {allowed} (info['action_mask'])"
            )
        return k

    def _observe(self) -> Observation:
        ep = self.episode
        game = ep.driver.game if ep.driver is not None else None
        assert game is not None
        now = ep.now
        if ep.pending is not None:
            view = ep.views[ep.deciding[0]]
            k, bounds, announced = self.max_candidates, self.bounds, ep.max_announced
            return build(game, view.slots, view.engagement, view.position, now, k, bounds, announced)
        xd = game.defenders[0].pos(now)
        slots = sorted(radial_candidates(game, xd, now), key=lambda c: (c.radius, c.id))[: self.max_candidates]
        return build(game, slots, None, xd, now, self.max_candidates, self.bounds, ep.max_announced)

    def _info(self, counts: Counts, dt: float) -> dict[str, Any]:
        return {
            "action_mask": self._mask(),
            "dt": float(dt),
            "time": float(self.episode.now),
            "events": counts.as_info(),
            "trial": self.episode.trial,
            "seed": self.episode.seed,
        }
