"""The environments with a warning time: announced arrivals in the observation (layout, bounds,
values), the layout without a warning unchanged, and the warned game played exactly."""

from __future__ import annotations

import math
import warnings
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
import yaml
from gymnasium.utils.env_checker import check_env
from pettingzoo.test import parallel_api_test

from tdsim.engine import run_trial
from tdsim.envs import ENV_ID, SLOT_FEATURES, TargetDefenseEnv, TargetDefenseParallelEnv
from tdsim.envs.observation import ANNOUNCED_FEATURES, ANNOUNCED_SLOTS, GLOBAL_FEATURES, announced_slots
from tdsim.io.scenario import parse_scenario
from tdsim.io.trial_specs import cell_spec, trial_rng
from tdsim.model.arrivals import BatchArrivals, PeriodicArrivals, PoissonArrivals
from tests.envs.test_envs import first_capturable, play, same_intruders

K = 6
F, G, A_F = len(SLOT_FEATURES), len(GLOBAL_FEATURES), len(ANNOUNCED_FEATURES)


def scenario(warning_time: float, arrivals: dict[str, Any] | None = None, team: int | None = None) -> dict[str, Any]:
    sc: dict[str, Any] = {
        "name": "env-warning",
        "arrivals": arrivals or {"process": "periodic", "period": 2},
        "defender": {"strategy": "earliest_breach", "warning_time": warning_time},
        "run": {"horizon": 80, "trials": 2, "seed": 3},
    }
    if team is not None:
        sc["team"] = {"size": team, "assignment": "optimal"}
    return sc


def test_announced_slots_per_process() -> None:
    assert announced_slots(PeriodicArrivals(2.0), 0.0) == 0
    assert announced_slots(PeriodicArrivals(2.0), 4.0) == 3  # now, now + 2, now + 4
    assert announced_slots(PeriodicArrivals(2.0), 3.9) == 2
    assert announced_slots(BatchArrivals(2.0, 3), 2.0) == 6
    assert announced_slots(PoissonArrivals(1.0), 2.0) == ANNOUNCED_SLOTS


def test_no_warning_keeps_the_layout() -> None:
    assert TargetDefenseEnv(scenario(0.0), max_candidates=K).observation_space.shape == (K * F + G,)
    env = TargetDefenseParallelEnv(scenario(0.0, team=2), max_candidates=K)
    assert env.observation_space("defender_0").shape == (K * F + G,)


def _check_announced(env: Any, obs: np.ndarray, slots: int, w: float) -> int:
    """The announcement part of ``obs`` is the game's announcements at the clock; returns how many."""
    game = env.episode.driver.game
    now = env.episode.now
    part = obs[K * F + G :].reshape(slots, A_F)
    want = [a for a in game.announced() if a.time >= now][:slots]
    for k, a in enumerate(want):
        x, y = game.p.spawn_radius * math.cos(a.angle), game.p.spawn_radius * math.sin(a.angle)
        assert part[k].tolist() == [1.0, a.time - now, x, y, a.speed_ratio]
        assert 0.0 <= a.time - now <= w + 1e-9
    assert (part[len(want) :] == 0.0).all()
    return len(want)


def test_gym_observation_shows_the_announced_arrivals_and_plays_the_warned_game() -> None:
    w = 4.0
    sc = scenario(w)
    made = gym.make(ENV_ID, scenario=sc, max_candidates=K)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(made.unwrapped)
    env = TargetDefenseEnv(sc, max_candidates=K)
    assert env.observation_space.shape == (K * F + G + 3 * A_F,)
    plan = parse_scenario(yaml.safe_dump(sc))
    shown = 0
    for trial in (0, 1):
        obs, info = env.reset(seed=3, options={"trial": trial})
        while True:
            assert env.observation_space.contains(obs)
            shown += _check_announced(env, obs, 3, w)
            obs, _, terminated, _, info = env.step(first_capturable(obs, info))
            if terminated:
                break
        # Earliest Breach's choices in the environment are tdsim run's trial, waiting flights included
        ref = run_trial(cell_spec(plan.cells[0], plan.scenario.name, trial, 80.0), trial_rng(3, trial))
        same_intruders(env.trial_result, ref)
    assert shown > 0


def test_gym_policy_reproduces_the_warned_trial() -> None:
    sc = scenario(8.0, {"process": "periodic", "period": 8})
    plan = parse_scenario(yaml.safe_dump(sc))
    env = TargetDefenseEnv(sc, max_candidates=K)
    got, _, _ = play(env, first_capturable, 3, 1)
    ref = run_trial(cell_spec(plan.cells[0], plan.scenario.name, 1, 80.0), trial_rng(3, 1))
    same_intruders(got, ref)
    assert ref.summary["n_captured"] > 0


@pytest.mark.parametrize("size", [1, 2])
def test_parallel_env_with_a_warning(size: int) -> None:
    sc = scenario(3.0, {"process": "poisson", "rate": 0.8}, team=size)
    sc["run"]["horizon"] = 30
    env = TargetDefenseParallelEnv(sc, max_candidates=K)
    assert env.observation_space("defender_0").shape == (K * F + G + ANNOUNCED_SLOTS * A_F,)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warnings.filterwarnings("ignore", message=r"reset options \['options'\] ignored")  # the test's own key
        parallel_api_test(env, num_cycles=1000)
    obs, _ = env.reset(seed=1)
    for agent, o in obs.items():
        assert env.observation_space(agent).contains(o)
        _check_announced(env, o, ANNOUNCED_SLOTS, 3.0)
