"""The PettingZoo environment for teams (tdsim.envs.TargetDefenseParallelEnv with a `team:`
section): API test for sizes 1-3, agents acting together at team epochs, continue masks,
conflicts, individual rewards, determinism, and exactness against `tdsim run`'s team trial."""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
import pytest
import yaml
from pettingzoo.test import parallel_api_test

from tdsim.engine import TrialResult, run_trial
from tdsim.envs import SLOT_FEATURES, TargetDefenseParallelEnv
from tdsim.io.scenario import parse_scenario
from tdsim.io.trial_specs import cell_spec, trial_rng
from tests.envs.test_envs import same_intruders

K = 10
IDLE, CONTINUE = K, K + 1
F = len(SLOT_FEATURES)


def team_scenario(size: int, assignment: str = "optimal", horizon: float = 40.0, **team: Any) -> dict[str, Any]:
    return {
        "name": "env-team-test",
        "game": {"target_radius": 4, "sensing_radius": 1, "tsr_width": 5, "speed_ratio": 0.75},
        "arrivals": {"process": "periodic", "period": 1},
        "defender": {"strategy": "earliest_breach", "replan": "arrival"},
        "team": {"size": size, "assignment": assignment, **team},
        "run": {"horizon": horizon, "trials": 2, "seed": 5},
    }


@pytest.mark.parametrize("size", [1, 2, 3])
def test_parallel_api_test_passes_for_teams(size: int) -> None:
    env = TargetDefenseParallelEnv(team_scenario(size, horizon=15.0), max_candidates=K)
    assert env.possible_agents == [f"defender_{k}" for k in range(size)]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warnings.filterwarnings("ignore", message=r"reset options \['options'\] ignored")  # the test's own key
        parallel_api_test(env, num_cycles=1000)  # two episodes to the horizon


def polite(env: TargetDefenseParallelEnv, infos: dict[str, Any]) -> dict[str, int]:
    """Each acting agent takes its first capturable slot whose intruder no lower agent took; else idle."""
    taken: set[int] = set()
    out: dict[str, int] = {}
    for a in env.agents:
        if not infos[a]["deciding"]:
            out[a] = CONTINUE
            continue
        view = env.episode.views[int(a.split("_")[1])]
        free = [k for k in np.flatnonzero(infos[a]["action_mask"][:K]) if view.slots[k].id not in taken]
        out[a] = int(free[0]) if free else IDLE
        if free:
            taken.add(view.slots[free[0]].id)
    return out


def test_acting_agents_masks_continue_and_conflicts() -> None:
    sc = team_scenario(2, start="center")
    env = TargetDefenseParallelEnv(sc, max_candidates=K)
    strict = TargetDefenseParallelEnv(sc, max_candidates=K, conflicts="error")
    _, infos = env.reset(seed=1)
    strict.reset(seed=1)
    waiting = 0
    conflict = False
    while env.agents:
        acting = [a for a in env.agents if infos[a]["deciding"]]
        assert acting  # every step is a decision of at least one agent
        for a in env.agents:
            mask = infos[a]["action_mask"]
            if a in acting:
                assert mask[IDLE] == 1 and mask[CONTINUE] == 0 and mask[:K].any()
            else:
                waiting += 1
                assert mask.tolist() == [0] * (K + 1) + [1]  # only continue
                with pytest.raises(ValueError, match=rf"{a} has no pending decision; the only allowed action is conti"):
                    env.step({a: IDLE})
        views = env.episode.views
        shared = [k for k in range(K) if len(acting) == 2 and all(infos[a]["action_mask"][k] for a in acting)]
        if shared and not conflict:
            conflict = True
            k = shared[0]
            target = views[0].slots[k].id
            assert views[1].slots[k].id == target  # both see the epoch's candidates in the same order
            with pytest.raises(ValueError, match=rf"chose intruder {target} .* never engages an intruder another"):
                strict.step(dict.fromkeys(acting, k))
            plans = [views[d].engagement(target) for d in (0, 1)]
            times = [(p.tau + p.capture_duration, d) for d, p in enumerate(plans) if p is not None]
            winner = min(times)[1]
            _, _, _, _, infos = env.step(dict.fromkeys(acting, k))
            assert infos["defender_0"]["conflicts"] == 1
            assert env.episode.driver is not None
            assert env.episode.driver.game.defenders[winner].target == target
            continue
        _, _, _, _, infos = env.step(polite(env, infos))
    assert conflict and waiting > 0


def _play(
    env: TargetDefenseParallelEnv, seed: int, trial: int, policy: Any
) -> tuple[TrialResult, list[bytes], dict[str, float]]:
    obs, infos = env.reset(seed=seed, options={"trial": trial})
    frames = [b"".join(obs[a].tobytes() for a in env.possible_agents)]
    totals = dict.fromkeys(env.possible_agents, 0.0)
    while env.agents:
        obs, rewards, _, _, infos = env.step(policy(env, infos))
        frames.append(b"".join(obs[a].tobytes() for a in env.possible_agents))
        for a, r in rewards.items():
            totals[a] += r
    return env.trial_result, frames, totals


def engine(env: TargetDefenseParallelEnv, infos: dict[str, Any]) -> dict[str, int]:
    return env.engine_actions()


@pytest.mark.parametrize(("size", "assignment"), [(2, "optimal"), (3, "independent")])
def test_agents_following_the_engine_rules_reproduce_tdsim_run(size: int, assignment: str) -> None:
    sc = team_scenario(size, assignment, horizon=30.0)
    plan = parse_scenario(yaml.safe_dump(sc))
    env = TargetDefenseParallelEnv(sc, max_candidates=K)
    seed, trial = 5, 1
    got, _, totals = _play(env, seed, trial, engine)
    ref = run_trial(cell_spec(plan.cells[0], plan.scenario.name, trial, 30.0), trial_rng(seed, trial))
    same_intruders(got, ref)
    # the masks solve every shown slot (the solves counter), and the agent replaces the strategy (its labels)
    other = ("solves", "wall_seconds", "strategy", "weight")
    a = {c: v for c, v in got.tables["trials"].items() if c not in other}
    b = {c: v for c, v in ref.tables["trials"].items() if c not in other}
    assert repr(a) == repr(b) and a["epochs"][0] > 0
    n = ref.summary
    assert totals["defender_0"] == n["n_captured"] - n["n_breached"]  # the team reward over the episode
    assert len(set(totals.values())) == 1


def test_individual_rewards_credit_the_capturing_defender_and_share_breaches() -> None:
    sc = team_scenario(3, horizon=25.0)
    team = TargetDefenseParallelEnv(sc, max_candidates=K)
    alone = TargetDefenseParallelEnv(sc, max_candidates=K, reward="individual")
    _, frames, _ = _play(team, 2, 0, engine)
    res_i, frames_i, totals_i = _play(alone, 2, 0, engine)
    assert frames == frames_i
    by = res_i.tables["intruders"]["captured_by"]
    n_breached = res_i.summary["n_breached"]
    for d in range(3):
        assert totals_i[f"defender_{d}"] == sum(1 for c in by if c == d) - n_breached
    assert len({c for c in by if c >= 0}) >= 2  # captures by more than one defender


def test_same_seed_same_actions_same_bits_and_seeds_differ() -> None:
    sc = team_scenario(3, horizon=12.0)
    env = TargetDefenseParallelEnv(sc, max_candidates=K)
    other = TargetDefenseParallelEnv(sc, max_candidates=K)

    def seeded(seed: int) -> Any:
        rng = np.random.default_rng(seed)
        return lambda e, infos: {a: int(rng.choice(np.flatnonzero(infos[a]["action_mask"]))) for a in e.agents}

    _, first, r1 = _play(env, 7, 0, seeded(0))
    _, again, r2 = _play(other, 7, 0, seeded(0))
    assert first == again and r1 == r2
    _, different, _ = _play(env, 8, 0, seeded(0))
    assert different != first
