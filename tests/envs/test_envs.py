"""The Gymnasium environment (tdsim.envs.TargetDefenseEnv): API, exactness against `tdsim run`,
determinism, bounds, masks and errors, vectorised use."""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pandas as pd
import pytest
import yaml
from gymnasium.utils.env_checker import check_env

import tdsim.envs
from tdsim.engine import TrialResult, run_trial
from tdsim.envs import SLOT_FEATURES, TargetDefenseEnv
from tdsim.io.runner import execute
from tdsim.io.scenario import parse_scenario
from tdsim.io.trial_specs import cell_spec, trial_rng

F = len(SLOT_FEATURES)
K = 8


def scenario(**defender: Any) -> dict[str, Any]:
    return {
        "name": "env-test",
        "game": {"target_radius": 4, "sensing_radius": 1, "tsr_width": 5, "speed_ratio": 0.75},
        "arrivals": {"process": "periodic", "period": 2},
        "defender": {"strategy": "earliest_breach", **defender},
        "run": {"horizon": 150, "trials": 3, "seed": 11},
    }


def slots(obs: np.ndarray) -> np.ndarray:
    return obs[: K * F].reshape(K, F)


def first_capturable(obs: np.ndarray, info: dict[str, Any]) -> int:
    return int(np.flatnonzero(info["action_mask"])[0])


def nearest_capturable(obs: np.ndarray, info: dict[str, Any]) -> int:
    mask = info["action_mask"]
    rows = slots(obs)
    ok = [k for k in range(K) if mask[k]]
    if not ok:
        return K
    # Nearest Agent: the lowest distance to the defender (exact ties of two distances do not occur here)
    return min(ok, key=lambda k: (rows[k, 4], k))


def play(env: TargetDefenseEnv, policy: Any, seed: int, trial: int) -> tuple[TrialResult, list[float], dict[str, Any]]:
    obs, info = env.reset(seed=seed, options={"trial": trial})
    rewards: list[float] = []
    first_events = info["events"]
    while True:
        obs, r, terminated, truncated, info = env.step(policy(obs, info))
        rewards.append(float(r))
        assert not truncated
        if terminated:
            break
    info["reset_events"] = first_events
    return env.trial_result, rewards, info


def same_intruders(a: TrialResult, b: TrialResult) -> None:
    for col in ("intruder", "t_arrival", "outcome", "t_end", "x_end", "y_end", "t_sensed", "t_engaged", "captured_by"):
        assert repr(a.tables["intruders"][col]) == repr(b.tables["intruders"][col]), col  # to the last bit


EXACT = [
    ("earliest_breach", first_capturable, {}),
    ("nearest_agent", nearest_capturable, {}),
    ("earliest_breach", first_capturable, {"replan": "arrival"}),
    ("earliest_breach", first_capturable, {"first_intruder": "strategy"}),
]


@pytest.mark.parametrize(("strategy", "policy", "options"), EXACT, ids=["eb", "na", "eb-replan-arrival", "eb-first"])
def test_policy_reproduces_the_strategy_trial_of_tdsim_run(strategy: str, policy: Any, options: dict[str, Any]) -> None:
    sc = scenario(**options)
    sc["defender"]["strategy"] = strategy
    plan = parse_scenario(yaml.safe_dump(sc))
    cell = plan.cells[0]
    env = TargetDefenseEnv(sc, max_candidates=K)
    for seed, trial in ((11, 0), (11, 2), (4, 1)):
        ref = run_trial(cell_spec(cell, plan.scenario.name, trial, 150.0), trial_rng(seed, trial))
        got, rewards, info = play(env, policy, seed, trial)
        same_intruders(got, ref)
        for key in ("n_arrived", "n_captured", "n_breached", "n_escaped", "capture_fraction", "epochs"):
            assert got.summary[key] == ref.summary[key], key
            assert info["summary"][key] == ref.summary[key], key
        assert ref.summary["n_captured"] > 5
        # every capture and breach is counted once: before the first shown decision, or in a step
        first = info["reset_events"]
        total = sum(rewards) + first["captures"] - first["breaches"]
        assert total == ref.summary["n_captured"] - ref.summary["n_breached"]


def test_the_episode_equals_the_files_of_tdsim_run(tmp_path: Path) -> None:
    sc = scenario()
    sc["run"] = {"horizon": 80, "trials": 2, "seed": 5}
    out = tmp_path / "run"
    execute(parse_scenario(yaml.safe_dump(sc)), out, progress=False)
    table = pd.read_parquet(out / "intruders").sort_values(["trial", "intruder"])
    env = TargetDefenseEnv(sc)
    for trial in (0, 1):
        got, _, info = play(env, first_capturable, 5, trial)
        rows = table[table["trial"] == trial]
        assert list(rows["outcome"]) == got.tables["intruders"]["outcome"]
        assert list(rows["t_end"]) == got.tables["intruders"]["t_end"]
        assert info["summary"]["n_captured"] == int((rows["outcome"] == "captured").sum())


def test_check_env_passes_through_the_registry() -> None:
    assert tdsim.envs.ENV_ID in gym.registry
    env = gym.make("tdsim/TargetDefense-v0", scenario=scenario(), render_mode="rgb_array")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # check_env warns about near-misses of the API: none allowed
        check_env(env.unwrapped)
    env.reset(seed=0)
    frame = env.render()
    assert isinstance(frame, np.ndarray) and frame.dtype == np.uint8 and frame.shape == (480, 480, 3)
    assert frame.std() > 0  # something is drawn


def test_observation_layout_mask_and_bounds() -> None:
    for extra in ({}, {"replan": "arrival"}):
        sc = scenario(**extra)
        sc["arrivals"] = {"process": "poisson", "rate": 1.0}  # bursts: more candidates than slots at times
        env = TargetDefenseEnv(sc, max_candidates=4)
        env.action_space.seed(0)
        obs, info = env.reset(seed=3)
        steps, truncated = 0, 0
        while True:
            truncated += info["events"]["decisions_truncated"]
            assert env.observation_space.contains(obs)
            rows = obs[: 4 * F].reshape(4, F)
            valid = rows[:, 0] == 1.0
            n = int(valid.sum())
            assert valid[:n].all() and not valid[n:].any()  # slots first, padding after
            assert (rows[n:] == 0.0).all()
            assert list(rows[:n, 3]) == sorted(rows[:n, 3])  # closest to the target centre first
            mask = info["action_mask"]
            assert mask.dtype == np.int8 and mask[4] == 1
            assert list(mask[:4]) == [int(v) for v in rows[:, 6]]  # capturable flags are the mask
            assert (rows[rows[:, 6] == 0.0][:, 7:9] == 0.0).all()  # no engagement entries where not capturable
            assert (rows[rows[:, 6] == 1.0][:, 8] >= rows[rows[:, 6] == 1.0][:, 7]).all()
            if not info.get("summary"):
                assert mask[:4].any()  # a shown decision always has something to decide
            assert (env.action_masks() == mask.astype(bool)).all()
            obs, _, terminated, _, info = env.step(env.action_space.sample(mask=mask))
            steps += 1
            if terminated:
                break
        assert steps > 20
        assert truncated > 0  # bursts of more than 4 intruders in the TSR are reported
        assert obs[-1] == 150.0 and info["time"] == 150.0


def test_dt_is_the_game_time_of_each_step() -> None:
    env = TargetDefenseEnv(scenario())
    obs, info = env.reset(seed=2)
    start = info["time"]
    dts, times = [], [start]
    while True:
        obs, _, terminated, _, info = env.step(first_capturable(obs, info))
        dts.append(info["dt"])
        times.append(info["time"])
        if terminated:
            break
    assert all(dt >= 0.0 for dt in dts) and sum(dt > 0 for dt in dts) > len(dts) // 2
    assert np.allclose(np.cumsum(dts), np.array(times[1:]) - start, rtol=0, atol=1e-9)
    assert times[-1] == 150.0


def test_masked_and_malformed_actions_are_errors() -> None:
    env = TargetDefenseEnv(scenario())
    with pytest.raises(RuntimeError, match=r"before reset"):
        env.step(K)
    _, info = env.reset(seed=1)
    mask = info["action_mask"]
    masked = [k for k in range(K) if not mask[k]]
    assert masked
    with pytest.raises(ValueError, match=rf"action={masked[0]}: slot {masked[0]} is masked"):
        env.step(masked[0])
    for bad in (K + 1, -1, 1.5, "idle"):
        with pytest.raises(ValueError, match=r"must be an integer in \[0, 8\]"):
            env.step(bad)
    assert env.action_space.sample() == K  # without a mask: idle, the action every state allows
    while not env.step(K)[2]:
        pass
    with pytest.raises(RuntimeError, match=r"after the episode terminated"):
        env.step(K)


def test_scenario_errors_are_clear(tmp_path: Path) -> None:
    sc = scenario()
    sc["arrivals"]["period"] = [1, 2]
    with pytest.raises(ValueError, match=r"expands to 2 cells.*pass cell=k"):
        TargetDefenseEnv(sc)
    assert TargetDefenseEnv(sc, cell=1).episode.cell.period == 2.0
    with pytest.raises(ValueError, match=r"cell=2: must be an integer with 0 <= cell < 2"):
        TargetDefenseEnv(sc, cell=2)
    with pytest.raises(ValueError, match=r"max_candidates=0"):
        TargetDefenseEnv(scenario(), max_candidates=0)
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(scenario()))
    env = TargetDefenseEnv(path, overrides={"run.horizon": 40})
    assert env.observation_space.high[-1] == 40.0
    with pytest.warns(UserWarning, match=r"reset options \['trail'\] ignored"):
        env.reset(seed=0, options={"trail": 3})


def _trajectory(env: TargetDefenseEnv, seed: int, actions_from: list[int] | None = None) -> tuple[bytes, list[int]]:
    obs, info = env.reset(seed=seed, options={"trial": 0})
    rng = np.random.default_rng(99)
    chunks, actions = [obs.tobytes(), info["action_mask"].tobytes()], []
    k = 0
    while True:
        if actions_from is None:
            allowed = np.flatnonzero(info["action_mask"])
            a = int(rng.choice(allowed))
        else:
            a = actions_from[k]
        actions.append(a)
        k += 1
        obs, r, terminated, _, info = env.step(a)
        chunks += [obs.tobytes(), np.float64(r).tobytes(), np.float64(info["dt"]).tobytes()]
        if terminated:
            return b"".join(chunks), actions


def test_same_seed_same_actions_same_bits_and_seeds_differ() -> None:
    env = TargetDefenseEnv(scenario())
    a, actions = _trajectory(env, 21)
    b, _ = _trajectory(TargetDefenseEnv(scenario()), 21, actions)
    assert a == b
    c, _ = _trajectory(env, 22)
    assert c != a
    # without a seed: the scenario's seed first, then the next trial of the same seed
    env = TargetDefenseEnv(scenario())
    first, _ = env.reset()
    assert env.episode.seed == 11 and env.episode.trial == 0
    second, _ = env.reset()
    assert env.episode.trial == 1 and not np.array_equal(first, second)
    again, _ = env.reset(seed=11, options={"trial": 1})
    assert again.tobytes() == second.tobytes()


def _make() -> TargetDefenseEnv:
    return TargetDefenseEnv(scenario(), max_candidates=K)


@pytest.mark.parametrize("kind", ["sync", "async"])
def test_vector_envs_run_and_reset(kind: str) -> None:
    fns = [_make for _ in range(4)]
    venv = gym.vector.SyncVectorEnv(fns) if kind == "sync" else gym.vector.AsyncVectorEnv(fns)
    try:
        obs, info = venv.reset(seed=[7, 7, 8, 9])
        assert obs.shape == (4, K * F + 3)
        assert obs[0].tobytes() == obs[1].tobytes() and obs[0].tobytes() != obs[2].tobytes()
        single = _make()
        ref, _ = single.reset(seed=8)
        assert obs[2].tobytes() == ref.tobytes()
        finished = np.zeros(4, dtype=bool)
        for _ in range(400):
            actions = np.array([int(np.flatnonzero(m)[0]) for m in info["action_mask"]])
            obs, _, terminated, truncated, info = venv.step(actions)
            assert not truncated.any()
            finished |= terminated
            if finished.all():
                break
        assert finished.all()  # every sub-environment reached its horizon (then autoreset)
        assert venv.observation_space.contains(obs)
    finally:
        venv.close()
