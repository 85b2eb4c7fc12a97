"""Train a target-choosing policy with Maskable PPO (sb3-contrib) and compare it with Earliest Breach.

    pip install -e '.[rl]'        # torch, stable-baselines3, sb3-contrib (PyPI's torch: large CUDA wheels)
    PYTHONPATH=. python examples/train_maskable_ppo.py --minutes 20 [--timesteps 1000000] [--eval-trials 100]

The agent learns which intruder to pursue at each decision epoch of the exact game
(examples/common.py: T = 1, ``replan: arrival``); invalid slots are masked with the env's
``action_masks()``. Observations are divided by their Box bounds (entries in [-1, 1]). Training
stops at ``--timesteps`` or after ``--minutes`` of wall time, whichever comes first; it plays
trials 0, 1, 2, ... of seed 0. The evaluation plays trials 0..N-1 of seed 2023, never seen in
training, with the learned policy (deterministic) and as `tdsim run` plays them with Earliest
Breach and Nearest Agent, and prints the paired differences (`tdsim.studies.learned`).
Training cost is not part of CI.
"""

from __future__ import annotations

import argparse
import time
from typing import Any

import gymnasium as gym
import numpy as np

from examples.common import MAX_CANDIDATES, SCENARIO, make_env
from tdsim.studies.learned import paired_comparison, policy_capture_fractions, rule_capture_fractions


class Scaled(gym.ObservationWrapper[np.ndarray, np.int64, np.ndarray]):
    """The observation divided by the larger absolute bound of each entry."""

    def __init__(self, env: gym.Env[np.ndarray, np.int64]) -> None:
        super().__init__(env)
        box = env.observation_space
        assert isinstance(box, gym.spaces.Box)
        self.scale = np.maximum(np.abs(box.low), np.abs(box.high))
        self.scale[self.scale == 0] = 1.0
        self.observation_space = gym.spaces.Box(box.low / self.scale, box.high / self.scale, dtype=np.float64)

    def observation(self, observation: np.ndarray) -> np.ndarray:
        return observation / self.scale


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--timesteps", type=int, default=1_000_000)
    ap.add_argument("--minutes", type=float, default=20.0, help="wall-time budget of the training")
    ap.add_argument("--eval-trials", type=int, default=100)
    ap.add_argument("--eval-seed", type=int, default=2023)
    ap.add_argument("--threads", type=int, default=1, help="torch threads (one core by default)")
    ap.add_argument("--save", default="maskable_ppo_tdsim.zip")
    args = ap.parse_args()
    try:
        import torch
        from sb3_contrib import MaskablePPO
        from sb3_contrib.common.wrappers import ActionMasker
        from stable_baselines3.common.callbacks import BaseCallback
    except ImportError as exc:
        raise SystemExit("this example needs the optional extra: pip install -e '.[rl]'") from exc
    torch.set_num_threads(args.threads)

    class WallClock(BaseCallback):  # type: ignore[misc]
        def __init__(self, seconds: float) -> None:
            super().__init__()
            self.deadline = time.perf_counter() + seconds

        def _on_step(self) -> bool:
            return time.perf_counter() < self.deadline

    env = Scaled(make_env())
    masked = ActionMasker(env, lambda e: e.unwrapped.action_masks())
    model = MaskablePPO("MlpPolicy", masked, gamma=0.99, n_steps=1024, seed=0, verbose=1, device="cpu")
    t0 = time.perf_counter()
    model.learn(total_timesteps=args.timesteps, callback=WallClock(60.0 * args.minutes))
    train_s = time.perf_counter() - t0
    model.save(args.save)
    print(f"trained {model.num_timesteps} decision steps in {train_s:.0f} s ({model.num_timesteps / train_s:.0f}/s)")

    def learned(obs: np.ndarray, mask: np.ndarray) -> Any:
        action, _ = model.predict(env.observation(obs), action_masks=mask.astype(bool), deterministic=True)
        return int(action)

    trials = range(args.eval_trials)
    seed = args.eval_seed
    t0 = time.perf_counter()
    got = policy_capture_fractions(learned, SCENARIO, trials, seed=seed, max_candidates=MAX_CANDIDATES)
    eb = rule_capture_fractions(SCENARIO, trials, seed=seed, strategy="earliest_breach")
    na = rule_capture_fractions(SCENARIO, trials, seed=seed, strategy="nearest_agent")
    print(f"evaluation: seed {seed}, trials 0..{args.eval_trials - 1} ({time.perf_counter() - t0:.0f} s)")
    print("  learned - Earliest Breach:", paired_comparison(got, eb))
    print("  learned - Nearest Agent:  ", paired_comparison(got, na))
    print("  Nearest Agent - Earliest Breach:", paired_comparison(na, eb))
    np.savez(args.save.replace(".zip", "_eval.npz"), learned=got, earliest_breach=eb, nearest_agent=na)


if __name__ == "__main__":
    main()
