"""LinearScore (tdsim.strategies.linear_score): inside `run_trial` it plays what the environment's
linear policy plays, its trained weights file, its errors; the shared slot features."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
import yaml

from tdsim.engine import Candidate, DecisionContext, TrialResult, run_trial
from tdsim.envs import TargetDefenseEnv
from tdsim.io.scenario import parse_scenario
from tdsim.io.trial_specs import cell_spec, trial_rng
from tdsim.model.params import PAPER_PARAMS
from tdsim.strategies import make_strategy
from tdsim.strategies.linear_score import (
    EARLIEST_BREACH_WEIGHTS,
    NEVER_IDLE,
    SCORED_FEATURES,
    LinearScore,
    feature_scale,
    load_weights,
    trained_policy,
)
from tdsim.strategies.slot_features import clamp_near
from tdsim.studies.learned import linear_policy
from tdsim.studies.study_rows import LEARNED_GAME, learned_factory, learned_periods

K = 5  # fewer slots than intruders in the TSR at T = 1: the strategy must not see past the K closest
HORIZON = 30.0
SCENARIO: dict[str, Any] = {
    "name": "linear-score-test",
    "game": {"target_radius": 4, "sensing_radius": 1, "tsr_width": 5, "speed_ratio": 0.75},
    "arrivals": {"process": "periodic", "period": 1},
    "defender": {"strategy": "earliest_breach", "replan": "arrival"},
    "run": {"horizon": HORIZON, "trials": 2, "seed": 7},
}
SCALE = feature_scale(PAPER_PARAMS)


def _env_result(env: TargetDefenseEnv, weights: tuple[float, ...], threshold: float, trial: int) -> TrialResult:
    policy = linear_policy(weights, threshold, SCALE, K)
    obs, info = env.reset(seed=7, options={"trial": trial})
    while True:
        obs, _, terminated, _, info = env.step(policy(obs, info["action_mask"]))
        if terminated:
            return env.trial_result


def _run_trial(strategy: Any, trial: int) -> TrialResult:
    plan = parse_scenario(yaml.safe_dump(SCENARIO))
    return run_trial(cell_spec(plan.cells[0], plan.scenario.name, trial, HORIZON, strategy), trial_rng(7, trial))


def _outcomes(res: TrialResult) -> list[tuple[Any, Any, Any]]:
    t = res.tables["intruders"]
    return list(zip(t["intruder"], t["outcome"], [repr(x) for x in t["t_end"]], strict=True))


def test_linear_score_in_run_trial_plays_the_environment_policy() -> None:
    env = TargetDefenseEnv(SCENARIO, max_candidates=K)
    rng = np.random.default_rng(17)
    eb = [_outcomes(_run_trial(make_strategy("earliest_breach"), trial)) for trial in (0, 1)]
    # random directions, one of them never idle; the others idle below a threshold some scores miss
    cases = [(tuple(rng.normal(0.0, 0.7, 6).tolist()), t) for t in (NEVER_IDLE, -0.3, 0.0)]
    differs = 0
    for weights, threshold in cases:
        for trial in (0, 1):
            got = _outcomes(_run_trial(LinearScore(weights, threshold, SCALE, K), trial))
            assert got == _outcomes(_env_result(env, weights, threshold, trial)), (weights, threshold, trial)
            differs += got != eb[trial]
    assert differs >= 3  # the weights choose otherwise than Earliest Breach: the comparison has teeth


def test_earliest_breach_weights_are_earliest_breach() -> None:
    # K = 10 >= the intruders in the TSR at T = 1 (a radial run lasts 5/0.75 < 7 periods)
    eb = LinearScore(EARLIEST_BREACH_WEIGHTS, NEVER_IDLE, SCALE, 10)
    assert _outcomes(_run_trial(eb, 0)) == _outcomes(_run_trial(make_strategy("earliest_breach"), 0))


def test_the_weights_file_and_the_study_factory() -> None:
    data = load_weights()
    assert data["features"] == list(SCORED_FEATURES)
    periods = learned_periods()
    assert periods, f"no trained weights for {LEARNED_GAME}"
    for game in data["games"].values():
        for entry in game["periods"].values():
            assert len(entry["weights"]) == len(SCORED_FEATURES) and math.isfinite(entry["threshold"])
            for key in ("command", "train_seed", "iterations", "episodes", "minutes"):
                assert key in entry["training"], key
            assert entry["training"]["train_seed"] != 2023  # never trained on the evaluation seed
    trained = learned_factory(periods[0])
    assert isinstance(trained, LinearScore) and trained.name == "linear_score"
    entry = data["games"][LEARNED_GAME]["periods"][f"{periods[0]:g}"]
    assert trained.weights == tuple(entry["weights"]) and trained.threshold == entry["threshold"]
    untrained = learned_factory(1234.5)
    assert untrained.name == "linear_score_untrained" and untrained.weights == EARLIEST_BREACH_WEIGHTS
    with pytest.raises(ValueError, match="game='nope'"):
        trained_policy("nope", 1.0, PAPER_PARAMS)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"weights": (1.0, 2.0)}, "weights=.*6 finite numbers"),
        ({"weights": (math.nan,) * 6}, "weights=.*finite"),
        ({"scale": (1.0,) * 5 + (0.0,)}, "scale=.*> 0"),
        ({"threshold": math.nan}, "threshold=nan"),
        ({"max_candidates": 0}, "max_candidates=0"),
    ],
)
def test_bad_arguments_are_named(kwargs: dict[str, Any], message: str) -> None:
    args: dict[str, Any] = {"weights": EARLIEST_BREACH_WEIGHTS, "threshold": 0.0, "scale": SCALE, **kwargs}
    with pytest.raises(ValueError, match=message):
        LinearScore(**args)


def test_a_candidate_without_breach_time_is_a_clear_error() -> None:
    from tdsim.model.engagement import Engagement

    fake = object.__new__(Engagement)
    ctx = DecisionContext(0.0, (0.0, 0.0), [Candidate(3, (5.0, 0.0), 5.0, 5.0, False)], lambda i: fake)
    with pytest.raises(ValueError, match=r"candidate 3 .* no breach_time"):
        LinearScore(EARLIEST_BREACH_WEIGHTS, NEVER_IDLE, SCALE).choose(ctx)


def test_clamp_near_clamps_rounding_and_keeps_real_violations() -> None:
    assert clamp_near(9.0 + 1e-14, 0.0, 9.0) == 9.0
    assert clamp_near(-1e-12, 0.0, 9.0) == 0.0
    assert clamp_near(9.1, 0.0, 9.0) == 9.1  # a real violation is kept, so the Box check reports it
    assert clamp_near(4.5, 0.0, 9.0) == 4.5


def test_the_study_report_says_where_the_learned_row_is_earliest_breach() -> None:
    from tdsim.studies.study_report import _learned_note

    trained = learned_periods()
    text = _learned_note([*trained, 1234.5])
    assert f"Trained weights at T = {', '.join(f'{t:g}' for t in trained)}" in text
    assert "At T = 1234.5 no weights were trained" in text and "Earliest Breach itself" in text
    from tdsim.studies.study_report import _policy_name

    assert _policy_name("learned", None, trained[0]) == "learned"  # type: ignore[arg-type]
    assert "Earliest Breach" in _policy_name("learned", None, 1234.5)  # type: ignore[arg-type]
