"""The PettingZoo team environment (tdsim.envs.TargetDefenseParallelEnv): API test, agents from the
engine's defenders, masks with "continue", exactness against `run_trial` (one defender; teams:
tests/envs/test_envs_teams.py)."""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
import pytest
import yaml
from pettingzoo.test import parallel_api_test

from tdsim.engine import run_trial
from tdsim.envs import SLOT_FEATURES, TargetDefenseEnv, TargetDefenseParallelEnv
from tdsim.io.scenario import parse_scenario
from tdsim.io.trial_specs import cell_spec, trial_rng
from tests.envs.test_envs import same_intruders, scenario

K = 8
IDLE, CONTINUE = K, K + 1


def test_parallel_api_test_passes() -> None:
    env = TargetDefenseParallelEnv(scenario(), max_candidates=K)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warnings.filterwarnings("ignore", message=r"reset options \['options'\] ignored")  # the test's own key
        parallel_api_test(env, num_cycles=2000)


def test_agents_are_the_engines_defenders_and_masks_allow_continue_only_to_the_others() -> None:
    env = TargetDefenseParallelEnv(scenario(), max_candidates=K)
    assert env.possible_agents == ["defender_0"]  # no team section: one defender (teams: test_envs_teams.py)
    obs, infos = env.reset(seed=3)
    assert env.agents == ["defender_0"]
    assert env.observation_space("defender_0") is env.observation_space("defender_0")
    assert env.action_space("defender_0").n == K + 2
    info = infos["defender_0"]
    assert info["deciding"] and info["action_mask"][CONTINUE] == 0 and info["action_mask"][IDLE] == 1
    assert env.observation_space("defender_0").contains(obs["defender_0"])
    with pytest.raises(ValueError, match=r"continue is only for agents without a pending decision"):
        env.step({"defender_0": CONTINUE})
    masked = [k for k in range(K) if not info["action_mask"][k]]
    with pytest.raises(ValueError, match=rf"actions\['defender_0'\]={masked[0]}: a masked slot"):
        env.step({"defender_0": masked[0]})
    with pytest.raises(ValueError, match=r"defender_0 has a pending decision and needs an action"):
        env.step({})
    with pytest.raises(ValueError, match=r"agent='defender_7': not an agent"):
        env.step({"defender_0": IDLE, "defender_7": CONTINUE})
    while env.agents:
        _, _, terms, truncs, infos = env.step({"defender_0": IDLE})
    assert terms == {"defender_0": True} and truncs == {"defender_0": False}
    assert infos["defender_0"]["summary"]["n_arrived"] == 75
    assert infos["defender_0"]["action_mask"].tolist() == [0] * (K + 1) + [1]  # nobody decides at the horizon


def _team_play(env: TargetDefenseParallelEnv, seed: int, trial: int) -> tuple[Any, list[bytes], float]:
    obs, infos = env.reset(seed=seed, options={"trial": trial})
    frames, total = [obs["defender_0"].tobytes()], 0.0
    while env.agents:
        actions = {a: int(np.flatnonzero(infos[a]["action_mask"])[0]) for a in env.agents}
        obs, rewards, _, _, infos = env.step(actions)
        frames.append(obs["defender_0"].tobytes())
        total += rewards["defender_0"]
    return env.trial_result, frames, total


def test_one_defender_team_equals_the_gym_env_and_run_trial() -> None:
    sc = scenario()
    plan = parse_scenario(yaml.safe_dump(sc))
    team = TargetDefenseParallelEnv(sc, max_candidates=K)
    alone = TargetDefenseParallelEnv(sc, max_candidates=K, reward="individual")
    single = TargetDefenseEnv(sc, max_candidates=K)
    for seed, trial in ((11, 1), (6, 0)):
        got, frames, total = _team_play(team, seed, trial)
        ref = run_trial(cell_spec(plan.cells[0], plan.scenario.name, trial, 150.0), trial_rng(seed, trial))
        same_intruders(got, ref)
        assert got.summary["capture_fraction"] == ref.summary["capture_fraction"]
        _, frames_individual, total_individual = _team_play(alone, seed, trial)
        assert frames_individual == frames and total_individual == total  # one defender: both rewards agree
        obs, info = single.reset(seed=seed, options={"trial": trial})
        single_frames = [obs.tobytes()]
        while True:
            obs, _, terminated, _, info = single.step(int(np.flatnonzero(info["action_mask"])[0]))
            single_frames.append(obs.tobytes())
            if terminated:
                break
        assert single_frames == frames  # the same observation, to the last bit


def test_observation_of_an_agent_that_does_not_decide_has_no_engagement_entries() -> None:
    env = TargetDefenseParallelEnv(scenario(), max_candidates=K)
    env.reset(seed=4)
    while env.agents:
        obs, *_ = env.step({"defender_0": IDLE})
    rows = obs["defender_0"][: K * len(SLOT_FEATURES)].reshape(K, len(SLOT_FEATURES))
    assert rows[:, 0].sum() > 0  # intruders still in their radial run at the horizon are shown
    assert (rows[:, 6:9] == 0.0).all()  # nobody decides: capturable, tau, time to capture are zeros
    assert obs["defender_0"][-1] == 150.0


def test_render_and_errors() -> None:
    env = TargetDefenseParallelEnv(scenario(), render_mode="rgb_array")
    with pytest.raises(RuntimeError, match=r"before reset"):
        env.render()
    env.reset(seed=0)
    frame = env.render()
    assert frame is not None and frame.shape == (480, 480, 3)
    with pytest.raises(ValueError, match=r"reward='shared': must be 'team' or 'individual'"):
        TargetDefenseParallelEnv(scenario(), reward="shared")  # type: ignore[arg-type]
