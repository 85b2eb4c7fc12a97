"""`TargetDefenseParallelEnv`: the game for a team of defenders, PettingZoo's Parallel API.

Agents are ``defender_0 .. defender_{N-1}``, one per defender of the engine's game (the
scenario's ``team.size``; one without a ``team`` section).

Each step is a decision epoch of the exact game (a team epoch: every defender that asked to
decide and every one without a target, decided together; `tdsim.engine.epochs`) at which
at least one free defender has a capturable shown slot. Those defenders' agents act; every
other agent waits. Action space ``Discrete(K + 2)``: slot k < K pursues the intruder shown in
slot k, **K is the idle run, K + 1 is "continue"**. ``info["action_mask"]`` of an acting agent
allows its capturable slots and idle (never continue); a waiting agent's allows only continue
(K + 1), and it may also be left out of the actions. An action that its mask forbids raises
ValueError. ``info["deciding"]`` says which agents act.

Two acting agents may choose the same intruder (masks are per agent). A defender never engages
an intruder another defender engages, so with ``conflicts="earliest"`` (default) the intruder
goes to the agent whose planned capture is earliest (ties: lowest defender id) and the others
take their idle run (they are free again at the next arrival); ``info["conflicts"]`` counts the
agents overruled in the step. ``conflicts="error"`` raises ValueError instead.

Observation: each agent's own view in the layout of `tdsim.envs.observation`: its position, the
K intruder slots sorted by distance to the target centre (closest first) with distances to this
defender. An acting or free agent sees the team epoch's candidates (intruders in their radial
run that no busy defender engages) with capturability, tau and time to capture for this
defender; a busy agent sees every intruder in its radial run and zeros in the engagement
entries. With a warning time every agent also sees the announced arrivals (the same slots).

Reward: the team reward ``capture * captures - breach * breaches + escape * escapes`` for every
agent (default), or with ``reward="individual"`` each capture credited to the capturing defender
alone (the intruders' ``captured_by``) while every breach and escape is charged to every agent
(nobody owns an intruder that breached unengaged, and a defender's failing pursuit is the team's
loss as well). Reset, termination at the horizon, ``info["dt"]``, ``info["events"]`` and the final
``info["summary"]`` are as in `tdsim.envs.TargetDefenseEnv`. `engine_actions` gives the actions
that follow the scenario's own rules (its strategy and ``team.assignment``): with them the trial
is the one `tdsim run` plays (tests/envs/test_envs_teams.py).

Two sides: with ``attackers=True`` the agent ``attacker`` plays the intruders, choosing each spawn
angle (one of ``angle_bins``) and, when a capture is inevitable, the capture point (one of
``capture_bins`` points of the Apollonius circle), with zero-sum rewards (`tdsim.envs.attacker`).
At its steps every defender waits; at the defenders' steps it waits. `engine_actions` then also
gives the attacker's action under the scenario's own rules; with ``angle_bins`` equal to the
adversarial arrivals' ``candidates`` and the default ``capture_bins`` the trial is `tdsim run`'s.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Literal

import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray
from pettingzoo import ParallelEnv

from tdsim.engine import Game, TrialResult
from tdsim.envs.arguments import action_index, integer, options_of, seed_of
from tdsim.envs.attacker import AGENT, AttackerSide
from tdsim.envs.drawing import draw_frame
from tdsim.envs.episode import Counts, Episode, ScenarioSource, load_cell
from tdsim.envs.gym_env import check_weights, reward_of, warn_unknown_options
from tdsim.envs.observation import build, observation_bounds, ordered, radial_candidates
from tdsim.io.trial_specs import trial_rng

Observation = NDArray[np.float64]
AgentID = str
StepResult = tuple[
    dict[AgentID, Observation],
    dict[AgentID, float],
    dict[AgentID, bool],
    dict[AgentID, bool],
    dict[AgentID, dict[str, Any]],
]
"""What ``step`` returns: observations, rewards, terminations, truncations, infos (per agent)."""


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
        conflicts: Literal["earliest", "error"] = "earliest",
        render_mode: str | None = None,
        attackers: bool = False,
        angle_bins: int = 360,
        capture_bins: int | None = None,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode={render_mode!r}: must be None or one of {self.metadata['render_modes']}")
        if reward not in ("team", "individual"):
            raise ValueError(f"reward={reward!r}: must be 'team' or 'individual'")
        if conflicts not in ("earliest", "error"):
            raise ValueError(f"conflicts={conflicts!r}: must be 'earliest' or 'error'")
        if not isinstance(attackers, bool):
            raise ValueError(f"attackers={attackers!r}: must be True or False")
        # checked with or without the attacker: a bad count is a mistake either way
        angle_bins = integer(angle_bins, "angle_bins", 1, 1 << 16)
        if capture_bins is not None:
            capture_bins = integer(capture_bins, "capture_bins", 1, 1 << 16)
        plan, chosen = load_cell(scenario, cell, overrides)
        if attackers and chosen.options.capture_time == "printed":
            raise ValueError("attackers=True: the capture points need defender.capture_time 'exact' (got 'printed')")
        self.episode = Episode(plan, chosen, max_candidates, attacker=attackers)
        self.max_candidates = max_candidates = self.episode.max_candidates
        self.reward = reward
        self.reward_weights = check_weights(reward_weights)
        self.conflicts = conflicts
        self.render_mode = render_mode
        self.idle = max_candidates
        self.cont = max_candidates + 1
        # the team as the engine builds it for this spec (a game is cheap to construct: arrivals only)
        probe = Game(self.episode.spec(0), trial_rng(self.episode.seed, 0), outside=True)
        self.possible_agents: list[AgentID] = [agent_name(d.id) for d in probe.defenders]
        self.attacker: AttackerSide | None = None
        """The intruders' agent (``attackers=True``)."""
        if attackers:
            cbins = chosen.options.capture_candidates if capture_bins is None else capture_bins
            self.attacker = AttackerSide(probe, self.episode.horizon, angle_bins, cbins)
            self.possible_agents.append(AGENT)
        self.agents: list[AgentID] = []
        ep = self.episode
        bounds = observation_bounds(chosen.params, ep.horizon, max_candidates, ep.max_announced, ep.warning_time)
        self.bounds = bounds
        self._observation_space = spaces.Box(bounds.low, bounds.high, dtype=np.float64)
        self._action_spaces: dict[AgentID, spaces.Space[Any]] = {
            a: spaces.Discrete(max_candidates + 2) for a in self.possible_agents if a != AGENT
        }
        if self.attacker is not None:
            self._action_spaces[AGENT] = self.attacker.action_space

    # -- spaces (the same object on every call, as PettingZoo asks) ----------------------------
    def observation_space(self, agent: AgentID) -> spaces.Space[Any]:
        self._known(agent)
        if agent == AGENT and self.attacker is not None:
            return self.attacker.observation_space
        return self._observation_space

    def action_space(self, agent: AgentID) -> spaces.Space[Any]:
        self._known(agent)
        return self._action_spaces[agent]

    # -- Parallel API --------------------------------------------------------------------------
    def reset(
        self, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[AgentID, Observation], dict[AgentID, dict[str, Any]]]:
        ep = self.episode
        seed = seed_of(seed)
        opts = options_of(options)
        warn_unknown_options(opts)
        if seed is not None:
            counts = ep.start(seed, opts.get("trial", 0))
        else:
            counts = ep.start(ep.seed, opts.get("trial", ep.trial + 1 if ep.started else 0))
        self.agents = list(self.possible_agents)
        return self._observe(), self._infos(counts, 0.0, 0)

    def step(self, actions: Mapping[AgentID, Any]) -> StepResult:
        ep = self.episode
        if not ep.started:
            raise RuntimeError("step() before reset(): call reset() first")
        if ep.done or not self.agents:
            raise RuntimeError("step() after the episode terminated at its horizon: call reset()")
        deciding = {agent_name(d): d for d in ep.deciding}
        attacking = ep.attacker_pending
        for agent, action in actions.items():
            self._known(agent)
            if agent == AGENT:
                continue
            if agent not in deciding:
                k = self._integer(agent, action)
                if k != self.cont:
                    raise ValueError(
                        f"actions[{agent!r}]={action!r}: {agent} has no pending decision; "
                        f"the only allowed action is continue ({self.cont})"
                    )
        if self.attacker is not None:
            side = self.attacker
            chosen = action_index(actions.get(AGENT, side.cont), f"actions[{AGENT!r}]", side.cont)
            mask = side.mask(attacking)
            if chosen is None or not mask[chosen]:
                allowed = [int(i) for i in np.flatnonzero(mask)]
                raise ValueError(
                    f"actions[{AGENT!r}]={actions.get(AGENT)!r}: not allowed at t={ep.now!r}; allowed actions: "
                    f"{allowed} (infos[{AGENT!r}]['action_mask'])"
                )
            if attacking is not None:
                t0 = ep.now
                side.answer(attacking, chosen)
                return self._advance(t0, 0)
        missing = [a for a in deciding if a not in actions]
        if missing:
            raise ValueError(
                f"actions: {', '.join(missing)} {'has' if len(missing) == 1 else 'have'} a pending decision "
                f"and {'needs' if len(missing) == 1 else 'need'} an action (slot, or idle {self.idle})"
            )
        slots: dict[int, int | None] = {}
        for agent, d in deciding.items():
            k = self._check_decision(agent, actions[agent])
            slots[d] = None if k == self.idle else k
        overruled = self._resolve(slots)
        t0 = ep.now
        ep.answer_slots(slots)
        return self._advance(t0, overruled)

    def _advance(self, t0: float, overruled: int) -> StepResult:
        ep = self.episode
        counts = ep.advance()
        done = ep.done
        infos = self._infos(counts, ep.now - t0, overruled)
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

    def engine_actions(self) -> dict[AgentID, int]:
        """The actions that follow the scenario's own rules now (its strategy and team assignment).

        Raises ValueError if a choice is not among the shown slots (raise ``max_candidates``).
        """
        ep = self.episode
        choices = ep.engine_choices()
        out: dict[AgentID, int] = {}
        if self.attacker is not None:
            out[AGENT] = self.attacker.engine_action(ep.attacker_pending)
        for d in range(len(self.possible_agents) - (self.attacker is not None)):
            view = ep.views.get(d)
            choice = choices.get(d)
            if view is None or not view.deciding:
                if choice is not None:
                    raise ValueError(f"engine_actions: defender {d} would engage intruder {choice}, not shown")
                out[agent_name(d)] = self.cont
                continue
            ids = [c.id for c in view.slots]
            if choice is not None and choice not in ids:
                raise ValueError(
                    f"engine_actions: defender {d} would engage intruder {choice}, beyond the "
                    f"{self.max_candidates} shown slots at t={ep.now!r}; raise max_candidates"
                )
            out[agent_name(d)] = self.idle if choice is None else ids.index(choice)
        return out

    def render(self) -> NDArray[np.uint8] | None:
        if self.render_mode != "rgb_array":
            return None
        ep = self.episode
        if ep.driver is None:
            raise RuntimeError("render() before reset(): call reset() first")
        deciding = ep.deciding
        return draw_frame(ep.driver.game, ep.now, deciding[0] if deciding else None)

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

    def _integer(self, agent: AgentID, action: Any) -> int:
        k = action_index(action, f"actions[{agent!r}]", self.cont)
        if k is None:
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

    def _resolve(self, slots: dict[int, int | None]) -> int:
        """Give each intruder chosen by several agents to one (module docstring); returns how many lost."""
        views = self.episode.views
        by_intruder: dict[int, list[int]] = {}
        for d, k in slots.items():
            if k is not None:
                by_intruder.setdefault(views[d].slots[k].id, []).append(d)
        overruled = 0
        for intruder, rivals in by_intruder.items():
            if len(rivals) < 2:
                continue
            if self.conflicts == "error":
                names = ", ".join(f"{agent_name(d)} (slot {slots[d]})" for d in rivals)
                raise ValueError(
                    f"actions: {names} chose intruder {intruder} at t={self.episode.now!r}: a defender never "
                    "engages an intruder another defender engages (conflicts='error')"
                )

            def capture_time(d: int, intruder: int = intruder) -> tuple[float, int]:
                plan = views[d].engagement(intruder)
                assert plan is not None  # the mask allowed it
                return (plan.tau + plan.capture_duration, d)

            winner = min(rivals, key=capture_time)
            for d in rivals:
                if d != winner:
                    slots[d] = None
                    overruled += 1
        return overruled

    def _mask(self, agent: AgentID) -> NDArray[np.int8]:
        if agent == AGENT and self.attacker is not None:
            return self.attacker.mask(self.episode.attacker_pending)
        mask = np.zeros(self.max_candidates + 2, dtype=np.int8)
        view = self.episode.views.get(self.possible_agents.index(agent))
        if view is not None and view.deciding:
            mask[: len(view.mask)] = view.mask
            mask[self.idle] = 1
        else:
            mask[self.cont] = 1
        return mask

    def _reward(self, agent: AgentID, counts: Counts) -> float:
        if agent == AGENT:  # zero-sum against the team
            return -reward_of(counts, self.reward_weights)
        if self.reward == "team":
            return reward_of(counts, self.reward_weights)
        defender = self.possible_agents.index(agent)
        return reward_of(counts, self.reward_weights, captures=counts.captures_by.get(defender, 0))

    def _observe(self) -> dict[AgentID, Observation]:
        ep = self.episode
        assert ep.driver is not None
        game = ep.driver.game
        now = ep.now
        out: dict[AgentID, Observation] = {}
        for d in game.defenders:
            view = ep.views.get(d.id)
            if view is not None:
                obs = build(
                    game, view.slots, view.engagement, view.position, now, self.max_candidates, self.bounds,
                    ep.max_announced,
                )  # fmt: skip
            else:
                xd = d.pos(now)
                slots = ordered(radial_candidates(game, xd, now), self.max_candidates)
                obs = build(game, slots, None, xd, now, self.max_candidates, self.bounds, ep.max_announced)
            out[agent_name(d.id)] = obs
        if self.attacker is not None:
            out[AGENT] = self.attacker.observe(game, ep.attacker_pending, now)
        return out

    def _infos(self, counts: Counts, dt: float, overruled: int) -> dict[AgentID, dict[str, Any]]:
        ep = self.episode
        deciding = {agent_name(d) for d in ep.deciding}
        if ep.attacker_pending is not None:
            deciding.add(AGENT)
        return {
            a: {
                "action_mask": self._mask(a),
                "deciding": a in deciding,
                "dt": float(dt),
                "time": float(ep.now),
                "events": counts.as_info(),
                "conflicts": overruled,
                "trial": ep.trial,
                "seed": ep.seed,
            }
            for a in self.possible_agents
        }
