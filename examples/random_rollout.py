"""A random-policy rollout of tdsim's Gymnasium environment, against Earliest Breach.

    PYTHONPATH=. python examples/random_rollout.py [--trials 10]

Plays the same trials with a uniformly random allowed action, with the first capturable slot
(which is Earliest Breach: the capture fractions must agree to the last digit), and with idle
only; prints each policy's mean capture fraction next to `run_trial` with Earliest Breach.
"""

from __future__ import annotations

import argparse

import numpy as np

from examples.common import MAX_CANDIDATES, compare


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=10)
    ap.add_argument("--seed", type=int, default=2023)
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    policies = {
        "random allowed action": lambda obs, mask: int(rng.choice(np.flatnonzero(mask))),
        "first capturable slot": lambda obs, mask: int(np.flatnonzero(mask)[0]),
        "always idle": lambda obs, mask: MAX_CANDIDATES,
    }
    compare(policies, args.seed, range(args.trials))


if __name__ == "__main__":
    main()
