"""Every bad argument to the environments' constructors, reset and step is a ValueError or
TypeError naming it; NumPy integers work where Python integers do; copying after reset is
refused with a message that says why and what to do."""

from __future__ import annotations

import copy
import pickle
from typing import Any

import numpy as np
import pytest

from tdsim.envs import TargetDefenseEnv, TargetDefenseParallelEnv
from tdsim.envs.arguments import MAX_CANDIDATES

SCENARIO: dict[str, Any] = {
    "name": "arguments",
    "arrivals": {"process": "periodic", "period": 2},
    "defender": {"strategy": "weighted_distance", "weight": 0.25},
    "run": {"horizon": 40, "trials": 2, "seed": 3},
}
TEAM = {**SCENARIO, "team": {"size": 2, "assignment": "independent"}}


@pytest.mark.parametrize(
    ("kwargs", "error", "pattern"),
    [
        ({"max_candidates": 0}, ValueError, r"max_candidates=0: must be an integer with 1 <= max_candidates <= 1024"),
        ({"max_candidates": 10**6}, ValueError, r"max_candidates=1000000: must be an integer with 1 <="),
        ({"max_candidates": 2.5}, TypeError, r"max_candidates=2\.5: .* \(got float\)"),
        ({"max_candidates": True}, TypeError, r"max_candidates=True: .* \(got bool\)"),
        ({"cell": -1}, ValueError, r"cell=-1: must be an integer with 0 <= cell < 1"),
        ({"cell": True}, TypeError, r"cell=True: must be an integer"),
        ({"cell": 0.0}, TypeError, r"cell=0\.0: must be an integer"),
    ],
)
@pytest.mark.parametrize("make", [TargetDefenseEnv, TargetDefenseParallelEnv])
def test_constructor_arguments(make: Any, kwargs: dict[str, Any], error: type[Exception], pattern: str) -> None:
    with pytest.raises(error, match=pattern):
        make(TEAM if make is TargetDefenseParallelEnv else SCENARIO, **kwargs)


def test_numpy_integers_work_as_constructor_arguments() -> None:
    env = TargetDefenseEnv(SCENARIO, max_candidates=np.int64(4), cell=np.int32(0))
    assert type(env.max_candidates) is int and env.max_candidates == 4 and env.action_space.n == 5
    env.reset(seed=1)
    assert TargetDefenseEnv(SCENARIO, max_candidates=MAX_CANDIDATES).max_candidates == MAX_CANDIDATES


@pytest.mark.parametrize(
    ("seed", "error", "pattern"),
    [
        (1.5, TypeError, r"seed=1\.5: must be an integer with 0 <= seed < 2\^63 \(got float\)"),
        (-1, ValueError, r"seed=-1: must be an integer with 0 <= seed < 2\^63"),
        (2**63, ValueError, r"seed=9223372036854775808: must be an integer"),
        (2**64, ValueError, r"seed=18446744073709551616"),
        (True, TypeError, r"seed=True: .* \(got bool\)"),
        ("1", TypeError, r"seed='1': .* \(got str\)"),
    ],
)
@pytest.mark.parametrize("team", [False, True])
def test_bad_seeds(seed: Any, error: type[Exception], pattern: str, team: bool) -> None:
    env: Any = TargetDefenseParallelEnv(TEAM) if team else TargetDefenseEnv(SCENARIO)
    with pytest.raises(error, match=pattern):
        env.reset(seed=seed)


@pytest.mark.parametrize(
    ("trial", "error", "pattern"),
    [
        (True, TypeError, r"options\['trial'\]=True: must be an integer with 0 <= options\['trial'\] < 2\^63"),
        (-1, ValueError, r"options\['trial'\]=-1"),
        (1.5, TypeError, r"options\['trial'\]=1\.5"),
        ("1", TypeError, r"options\['trial'\]='1'"),
        (2**63, ValueError, r"options\['trial'\]=9223372036854775808"),
    ],
)
@pytest.mark.parametrize("team", [False, True])
def test_bad_trials(trial: Any, error: type[Exception], pattern: str, team: bool) -> None:
    env: Any = TargetDefenseParallelEnv(TEAM) if team else TargetDefenseEnv(SCENARIO)
    with pytest.raises(error, match=pattern):
        env.reset(seed=0, options={"trial": trial})


def test_options_must_be_a_mapping() -> None:
    with pytest.raises(TypeError, match=r"options=\[1\]: must be a mapping such as \{'trial': 3\}, or None"):
        TargetDefenseEnv(SCENARIO).reset(seed=0, options=[1])  # type: ignore[arg-type]


@pytest.mark.parametrize("team", [False, True])
def test_numpy_seeds_and_trials_play_what_python_integers_play(team: bool) -> None:
    def play(seed: Any, trial: Any) -> Any:
        env: Any = TargetDefenseParallelEnv(TEAM) if team else TargetDefenseEnv(SCENARIO)
        env.reset(seed=seed, options={"trial": trial})
        return env.episode.seed, env.episode.trial, type(env.episode.seed), type(env.episode.trial)

    assert play(np.int64(5), np.int32(1)) == play(5, 1) == (5, 1, int, int)
    assert play(np.uint8(3), np.int64(0)) == play(3, 0)
    assert play(2**63 - 1, 0)[0] == 2**63 - 1


@pytest.mark.parametrize("action", [float("inf"), float("-inf"), float("nan"), 1.5, -1, 10**30, "0", None, True])
def test_bad_actions_are_value_errors_naming_the_action(action: Any) -> None:
    env = TargetDefenseEnv(SCENARIO)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"action=.*: must be an integer in \[0, 8\]"):
        env.step(action)


@pytest.mark.parametrize("action", [float("inf"), 1.5, np.float64("nan"), False])
def test_bad_team_actions_are_value_errors_naming_the_agent(action: Any) -> None:
    env = TargetDefenseParallelEnv(TEAM)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"actions\['defender_\d'\]=.*: must be an integer in \[0, 9\]"):
        env.step(dict.fromkeys(env.agents, action))


def test_numpy_actions_work() -> None:
    env = TargetDefenseEnv(SCENARIO)
    env.reset(seed=0)
    env.step(np.int64(env.idle))
    env.step(np.array(env.idle))
    env.step(float(env.idle))  # an integral float names the slot it equals


@pytest.mark.parametrize("team", [False, True])
def test_copies_work_before_reset_and_are_refused_after(team: bool) -> None:
    env: Any = TargetDefenseParallelEnv(TEAM) if team else TargetDefenseEnv(SCENARIO)
    twin = copy.deepcopy(env)
    twin.reset(seed=0)
    pickle.loads(pickle.dumps(env)).reset(seed=0)
    env.reset(seed=0)
    for how in (copy.deepcopy, pickle.dumps, copy.copy):
        if how is copy.copy:
            continue  # a shallow copy shares the game: allowed, as for any Python object
        with pytest.raises(TypeError, match=r"cannot be pickled or copied .* after reset\(\): the game in progress"):
            how(env)
