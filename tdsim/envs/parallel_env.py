"""`TargetDefenseParallelEnv`: the game for a team of defenders, PettingZoo's Parallel API.

Agents are ``defender_0 .. defender_{N-1}``, one per defender of the engine's game
(``game.defenders``; the engine plays one defender today, so N = 1 until teams land).

Each step is a decision epoch of the exact game at which at least one defender has a
pending decision with a capturable shown slot (the engine publishes the defenders' decisions
one at a time, so today exactly one agent decides per step). The deciding agent's action is
``Discrete(K + 2)``: slot k < K, K for the idle run, K + 1 "continue" (masked for it); every
other agent's ``info["action_mask"]`` allows only "continue" (K + 1). An action that its mask
forbids raises ValueError; an agent that is not deciding may also be left out of the actions.

Observation: each agent's own view in the layout of `tdsim.envs.observation` (its position,
its distances); the engagement entries (capturable, tau, time to capture) are filled only for
the deciding agent, from the engine's planner, and are zero for the others, which cannot act.

Reward: the team reward ``capture * captures - breach * breaches + escape * escapes`` for every
agent (default), or with ``reward="individual"`` each agent's own captures (the intruders'
``captured_by``) with the breaches and escapes shared. Reset, termination at the horizon,
``info["dt"]``, ``info["events"]`` and the final ``info["summary"]`` are as in
`tdsim.envs.TargetDefenseEnv`.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Literal

import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray
from pettingzoo import ParallelEnv

from tdsim.engine import Game, TrialResult
from tdsim.envs.drawing import draw_frame
from tdsim.envs.episode import Counts, Episode, ScenarioSource, load_cell
from tdsim.envs.gym_env import check_weights, reward_of, warn_unknown_options
from tdsim.envs.observation import build, observation_bounds, ordered, radial_candidates
from tdsim.io.runner import trial_rng

Observation = NDArray[np.float64]
AgentID = str


def agent_name(defender: int) -> AgentID:
    return f"defender_{defender}"


class TargetDefenseParallelEnv(ParallelEnv[AgentID, Observation, int]):
    """A team of defenders choosing targets at decision epochs of the exact game (module docstring)."""

    metadata: dict[str, Any] = {"render_modes": ["rgb_array"], "name": "tdsim_target_defense_v0", "render_fps": 4}  # noqa: RUF012

    def __init__(
        self,
        scenario: ScenarioSource,
        max_candidates: int = 8,
        *,
        cell: int | None = None,
        overrides: Mapping[str, Any] | None = None,
        reward: Literal["team", "individual"] = "team",
        reward_weights: tuple[float, float, float] = (1.0, 1.0, 0.0),
        render_mode: str | None = None,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode={render_mode!r}: must be None or one of {self.metadata['render_modes']}")
        if reward not in ("team", "individual"):
            raise ValueError(f"reward={reward!r}: must be 'team' or 'individual'")
        plan, chosen = load_cell(scenario, cell, overrides)
        self.episode = Episode(plan, chosen, max_candidates)
        self.max_candidates = max_candidates
        self.reward = reward
        self.reward_weights = check_weights(reward_weights)
        self.render_mode = render_mode
        self.idle = max_candidates
        self.cont = max_candidates + 1
        # the team as the engine builds it for this spec (a game is cheap to construct: arrivals only)
        probe = Game(self.episode.spec(0), trial_rng(self.episode.seed, 0), outside=True)
        self.possible_agents: list[AgentID] = [agent_name(d.id) for d in probe.defenders]
        self.agents: list[AgentID] = []
        bounds = observation_bounds(chosen.params, self.episode.horizon, max_candidates)
        self.bounds = bounds
        self._observation_space = spaces.Box(bounds.low, bounds.high, dtype=np.float64)
        self._action_spaces = {a: spaces.Discrete(max_candidates + 2) for a in self.possible_agents}

    # -- spaces (the same object on every call, as PettingZoo asks) ----------------------------
    def observation_space(self, agent: AgentID) -> spaces.Space[Any]:
        self._known(agent)
        return self._observation_space

    def action_space(self, agent: AgentID) -> spaces.Space[Any]:
        self._known(agent)
        return self._action_spaces[agent]

    # -- Parallel API --------------------------------------------------------------------------
    def reset(
        self, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[AgentID, Observation], dict[AgentID, dict[str, Any]]]:
        ep = self.episode
        opts = dict(options or {})
        warn_unknown_options(opts)
        if seed is not None:
            counts = ep.start(int(seed), opts.get("trial", 0))
        else:
            counts = ep.start(ep.seed, opts.get("trial", ep.trial + 1 if ep.started else 0))
        self.agents = list(self.possible_agents)
        return self._observe(), self._infos(counts, 0.0)

    def step(
        self, actions: Mapping[AgentID, Any]
    ) -> tuple[
        dict[AgentID, Observation],
        dict[AgentID, float],
        dict[AgentID, bool],
        dict[AgentID, bool],
        dict[AgentID, dict[str, Any]],
    ]:
        ep = self.episode
        if not ep.started:
            raise RuntimeError("step() before reset(): call reset() first")
        if ep.done or not self.agents:
            raise RuntimeError("step() after the episode terminated at its horizon: call reset()")
        deciding = self._deciding()
        assert deciding is not None  # not done: a decision is pending
        for agent, action in actions.items():
            self._known(agent)
            if agent != deciding:
                k = self._integer(agent, action)
                if k != self.cont:
                    raise ValueError(
                        f"actions[{agent!r}]={action!r}: {agent} has no pending decision; "
                        f"the only allowed action is continue ({self.cont})"
                    )
        if deciding not in actions:
            raise ValueError(
                f"actions: {deciding} has a pending decision and needs an action (slot, or idle {self.idle})"
            )
        k = self._check_decision(deciding, actions[deciding])
        t0 = ep.now
        ep.answer_slot(None if k == self.idle else k)
        counts = ep.advance()
        done = ep.done
        infos = self._infos(counts, ep.now - t0)
        if done:
            summary = ep.summary()
            for info in infos.values():
                info["summary"] = dict(summary)
        rewards = {a: self._reward(a, counts) for a in self.agents}
        observations = self._observe()
        terminations: dict[AgentID, bool] = dict.fromkeys(self.agents, done)
        truncations = dict.fromkeys(self.agents, False)
        if done:
            self.agents = []
        return observations, rewards, terminations, truncations, infos

    def render(self) -> NDArray[np.uint8] | None:
        if self.render_mode != "rgb_array":
            return None
        ep = self.episode
        if ep.driver is None:
            raise RuntimeError("render() before reset(): call reset() first")
        return draw_frame(ep.driver.game, ep.now, None if ep.pending is None else ep.pending.defender)

    def close(self) -> None:
        pass

    @property
    def trial_result(self) -> TrialResult:
        """Every table of the trial (as `run_trial` gives them), once the episode has terminated."""
        return self.episode.result()

    # -- internals -----------------------------------------------------------------------------
    def _known(self, agent: AgentID) -> None:
        if agent not in self.possible_agents:
            raise ValueError(f"agent={agent!r}: not an agent of this environment ({self.possible_agents})")

    def _deciding(self) -> AgentID | None:
        pending = self.episode.pending
        return None if pending is None else agent_name(pending.defender)

    def _integer(self, agent: AgentID, action: Any) -> int:
        try:
            k = int(action)
        except (TypeError, ValueError):
            k = -1
        if k != action or not 0 <= k <= self.cont:
            raise ValueError(f"actions[{agent!r}]={action!r}: must be an integer in [0, {self.cont}]")
        return k

    def _check_decision(self, agent: AgentID, action: Any) -> int:
        k = self._integer(agent, action)
        mask = self._mask(agent)
        if not mask[k]:
            allowed = [int(i) for i in np.flatnonzero(mask)]
            what = "continue is only for agents without a pending decision" if k == self.cont else "a masked slot"
            raise ValueError(
                f"actions[{agent!r}]={k}: {what} at t={self.episode.now!r}; allowed actions: {allowed} "
                "(infos[agent]['action_mask'])"
            )
        return k

    def _mask(self, agent: AgentID) -> NDArray[np.int8]:
        mask = np.zeros(self.max_candidates + 2, dtype=np.int8)
        if agent == self._deciding():
            mask[: len(self.episode.mask)] = self.episode.mask
            mask[self.idle] = 1
        else:
            mask[self.cont] = 1
        return mask

    def _reward(self, agent: AgentID, counts: Counts) -> float:
        if self.reward == "team":
            return reward_of(counts, self.reward_weights)
        defender = self.possible_agents.index(agent)
        return reward_of(counts, self.reward_weights, captures=counts.captures_by.get(defender, 0))

    def _observe(self) -> dict[AgentID, Observation]:
        ep = self.episode
        assert ep.driver is not None
        game = ep.driver.game
        now = ep.now
        pending = ep.pending
        out: dict[AgentID, Observation] = {}
        for d in game.defenders:
            name = agent_name(d.id)
            if pending is not None and pending.defender == d.id:
                ctx = pending.context
                out[name] = build(game, ep.slots, ctx.engagement, ctx.defender, now, self.max_candidates, self.bounds)
            else:
                xd = d.pos(now)
                slots = ordered(radial_candidates(game, xd, now), self.max_candidates)
                out[name] = build(game, slots, None, xd, now, self.max_candidates, self.bounds)
        return out

    def _infos(self, counts: Counts, dt: float) -> dict[AgentID, dict[str, Any]]:
        ep = self.episode
        deciding = self._deciding()
        return {
            a: {
                "action_mask": self._mask(a),
                "deciding": a == deciding,
                "dt": float(dt),
                "time": float(ep.now),
                "events": counts.as_info(),
                "trial": ep.trial,
                "seed": ep.seed,
            }
            for a in self.possible_agents
        }
