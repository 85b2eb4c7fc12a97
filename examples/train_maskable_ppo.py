"""Train a target-choosing policy with Maskable PPO (sb3-contrib) and compare it with Earliest Breach.

    pip install -e '.[rl]'
    PYTHONPATH=. python examples/train_maskable_ppo.py --timesteps 200000 [--eval-trials 20]

The agent learns which intruder to pursue at each decision epoch of the exact game
(examples/common.py: T = 1, ``replan: arrival``); invalid slots are masked with the env's
``action_masks()``. Training episodes use seed 1 (trials 0, 1, 2, ...); the evaluation plays
trials of seed 2023, never seen in training, and prints the learned policy's mean capture
fraction next to Earliest Breach's on the same trials. Training cost is not part of CI.
"""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

from examples.common import compare, make_env


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--timesteps", type=int, default=200_000)
    ap.add_argument("--eval-trials", type=int, default=20)
    ap.add_argument("--save", default="maskable_ppo_tdsim.zip")
    args = ap.parse_args()
    try:
        from sb3_contrib import MaskablePPO
        from sb3_contrib.common.wrappers import ActionMasker
    except ImportError as exc:
        raise SystemExit("this example needs the optional extra: pip install -e '.[rl]'") from exc

    env = make_env()
    env.reset(seed=1)  # later resets without a seed play the next trials of seed 1
    masked = ActionMasker(env, lambda e: e.unwrapped.action_masks())
    model = MaskablePPO("MlpPolicy", masked, gamma=0.99, n_steps=2048, seed=0, verbose=1)
    model.learn(total_timesteps=args.timesteps)
    model.save(args.save)

    def learned(obs: np.ndarray, mask: np.ndarray) -> Any:
        action, _ = model.predict(obs, action_masks=mask.astype(bool), deterministic=True)
        return int(action)

    compare({"maskable PPO (deterministic)": learned}, 2023, range(args.eval_trials))


if __name__ == "__main__":
    main()
