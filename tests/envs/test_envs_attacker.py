"""The two-sided environment (`TargetDefenseParallelEnv(..., attackers=True)`): the PettingZoo API
test, the attacker's steps and masks, zero-sum rewards, its answers in the game, engine actions, and
today's environment unchanged without it."""

from __future__ import annotations

import math
import warnings
from typing import Any

import numpy as np
import pytest
import yaml
from pettingzoo.test import parallel_api_test

from tdsim.engine import run_trial
from tdsim.engine.attacker import PendingCapture, PendingSpawn
from tdsim.envs import TargetDefenseParallelEnv
from tdsim.envs.attacker import AGENT, spawn_bin_angle
from tdsim.io.scenario import parse_scenario
from tdsim.io.trial_specs import cell_spec, trial_rng

K = 6
CONTINUE = K + 1


def scenario(size: int = 1, horizon: float = 40.0, period: float = 4.0, **intruders: Any) -> dict[str, Any]:
    sc: dict[str, Any] = {
        "name": "env-attacker-test",
        "game": {"target_radius": 4, "sensing_radius": 1, "tsr_width": 5, "speed_ratio": 0.75},
        "arrivals": {"process": "periodic", "period": period},
        "defender": {"strategy": "earliest_breach"},
        "intruders": {"capture_point": "lure", "capture_candidates": 12, **intruders},
        "run": {"horizon": horizon, "trials": 2, "seed": 5},
    }
    if size > 1:
        sc["team"] = {"size": size, "assignment": "optimal"}
    return sc


@pytest.mark.parametrize("size", [1, 2])
def test_parallel_api_test_passes_with_the_attacker(size: int) -> None:
    env = TargetDefenseParallelEnv(scenario(size, horizon=15.0), max_candidates=K, attackers=True, angle_bins=8)
    assert env.possible_agents == [*(f"defender_{k}" for k in range(size)), AGENT]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warnings.filterwarnings("ignore", message=r"reset options \['options'\] ignored")
        parallel_api_test(env, num_cycles=1000)


def test_without_attackers_the_environment_is_todays() -> None:
    env = TargetDefenseParallelEnv(scenario(), max_candidates=K)
    assert env.possible_agents == ["defender_0"] and env.attacker is None
    _, infos = env.reset(seed=1)
    assert AGENT not in infos


def test_attacker_steps_masks_and_zero_sum_rewards() -> None:
    env = TargetDefenseParallelEnv(scenario(), max_candidates=K, attackers=True, angle_bins=8, capture_bins=12)
    side = env.attacker
    assert side is not None and side.cont == 12
    assert env.action_space(AGENT).n == 13  # type: ignore[attr-defined]
    _, infos = env.reset(seed=2)
    kinds = {"spawn": 0, "capture": 0, "defender": 0}
    rng = np.random.default_rng(0)
    totals = dict.fromkeys(env.possible_agents, 0.0)
    while env.agents:
        pending = env.episode.attacker_pending
        mask = infos[AGENT]["action_mask"]
        if pending is not None:
            assert infos[AGENT]["deciding"] and not infos["defender_0"]["deciding"]
            assert infos["defender_0"]["action_mask"].tolist() == [0] * (K + 1) + [1]
            width = 8 if isinstance(pending, PendingSpawn) else 12
            assert mask.tolist() == [1] * width + [0] * (13 - width)
            kinds["spawn" if isinstance(pending, PendingSpawn) else "capture"] += 1
            k = int(rng.integers(width))
            with pytest.raises(ValueError, match=r"needs an action|not allowed"):
                env.step({AGENT: 12})  # continue is not an answer
            if isinstance(pending, PendingSpawn):
                index = pending.index
                obs, rewards, _, _, infos = env.step({AGENT: k})
                game = env.episode.driver.game  # type: ignore[union-attr]
                assert game.intruders[index].theta == spawn_bin_angle(k, 8)
            else:
                point = pending.circle_points(12)[k]
                who = pending.intruder
                obs, rewards, _, _, infos = env.step({AGENT: k})
                game = env.episode.driver.game  # type: ignore[union-attr]
                it = game.intruders[who]
                assert (it.x0 + it.vx * (it.t_stop - it.t0), it.y0 + it.vy * (it.t_stop - it.t0)) == pytest.approx(
                    point, abs=1e-9
                )
        else:
            kinds["defender"] += 1
            assert mask.tolist() == [0] * 12 + [1]
            with pytest.raises(ValueError, match=r"actions\['attacker'\]=0: not allowed"):
                env.step({**env.engine_actions(), AGENT: 0})
            obs, rewards, _, _, infos = env.step(env.engine_actions())
        assert env.observation_space(AGENT).contains(obs[AGENT])
        assert rewards[AGENT] == -rewards["defender_0"]
        for a, r in rewards.items():
            totals[a] += r
    assert all(kinds.values())
    assert totals[AGENT] == -totals["defender_0"]
    n = env.trial_result.summary
    assert totals["defender_0"] == n["n_captured"] - n["n_breached"]


def _follow_engine(env: TargetDefenseParallelEnv, seed: int, trial: int, exact_spawns: bool) -> Any:
    """Play the engine's actions; ``exact_spawns``: answer spawns with the schedule's own angle (not a bin)."""
    env.reset(seed=seed, options={"trial": trial})
    while env.agents and not env.episode.done:
        pending = env.episode.attacker_pending
        if exact_spawns and isinstance(pending, PendingSpawn):
            pending.answer(pending.engine_theta)  # then step on with "continue": the game is as run_trial's
            env.episode.advance()
            continue
        actions = env.engine_actions()
        if isinstance(pending, PendingCapture):
            k = actions[AGENT]
            assert pending.circle_points(env.attacker.capture_bins)[k] == pending.engine_point  # type: ignore[union-attr]
        env.step(actions)
    return env.trial_result


def test_engine_capture_points_reproduce_tdsim_run() -> None:
    """lure's choice is one of the capture bins (the default bins are its candidates), exactly."""
    sc = scenario(horizon=120.0, period=8.0)
    plan = parse_scenario(yaml.safe_dump(sc))
    env = TargetDefenseParallelEnv(sc, max_candidates=K, attackers=True, angle_bins=8)
    got = _follow_engine(env, 5, 1, exact_spawns=True)
    ref = run_trial(cell_spec(plan.cells[0], plan.scenario.name, 1, 120.0), trial_rng(5, 1))
    same_tables(got, ref)


def same_tables(got: Any, ref: Any) -> None:
    """Every column of the intruders and trials tables to the last bit, but the decider's labels and counters."""
    other = {"solves", "wall_seconds", "strategy", "weight"}
    for table in ("intruders", "trials"):
        a = {c: v for c, v in got.tables[table].items() if c not in other}
        b = {c: v for c, v in ref.tables[table].items() if c not in other}
        assert repr(a) == repr(b), table
    assert ref.summary["n_captured"] > 0


@pytest.mark.parametrize("size", [1, 2])
def test_agents_following_the_engine_reproduce_tdsim_run_under_adversarial_arrivals(size: int) -> None:
    """adversarial arrivals with angle_bins = candidates and lure capture points: every action through step()."""
    sc = scenario(size, horizon=60.0, period=6.0)
    sc["arrivals"]["angles"] = {"distribution": "adversarial", "candidates": 24}
    plan = parse_scenario(yaml.safe_dump(sc))
    env = TargetDefenseParallelEnv(sc, max_candidates=K, attackers=True, angle_bins=24)
    env.reset(seed=5, options={"trial": 1})
    spawns = 0
    while env.agents:
        actions = env.engine_actions()
        pending = env.episode.attacker_pending
        if isinstance(pending, PendingSpawn):
            assert spawn_bin_angle(actions[AGENT], 24) == pending.engine_theta  # a bin, exactly
            spawns += 1
        env.step(actions)
    ref = run_trial(cell_spec(plan.cells[0], plan.scenario.name, 1, 60.0), trial_rng(5, 1))
    same_tables(env.trial_result, ref)
    assert spawns == ref.summary["n_arrived"]
    assert ref.tables["trials"]["angles"] == ["adversarial"]


def test_bad_arguments() -> None:
    with pytest.raises(ValueError, match=r"angle_bins=0: must be an integer with 1 <= angle_bins"):
        TargetDefenseParallelEnv(scenario(), attackers=True, angle_bins=0)
    with pytest.raises(TypeError, match=r"capture_bins=2.5: must be an integer"):
        TargetDefenseParallelEnv(scenario(), attackers=True, capture_bins=2.5)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"angle_bins=0: must be an integer with 1 <= angle_bins"):
        TargetDefenseParallelEnv(scenario(), angle_bins=0)  # refused without the attacker too
    with pytest.raises(ValueError, match=r"capture_bins=0: must be an integer with 1 <= capture_bins"):
        TargetDefenseParallelEnv(scenario(), capture_bins=0)
    with pytest.raises(ValueError, match=r"attackers='yes': must be True or False"):
        TargetDefenseParallelEnv(scenario(), attackers="yes")  # type: ignore[arg-type]
    printed = scenario(capture_point="farthest")
    printed["defender"]["capture_time"] = "printed"
    with pytest.raises(ValueError, match=r"need defender.capture_time 'exact'"):
        TargetDefenseParallelEnv(printed, attackers=True)
    assert math.isclose(spawn_bin_angle(3, 4), math.pi / 2) and spawn_bin_angle(0, 4) == -math.pi
