"""Train both sides against each other in the two-sided environment (numpy only, no torch).

    PYTHONPATH=. python examples/train_two_sided.py [--iterations 40] [--episodes 4] [--period 6]
        [--bins 16] [--horizon 120] [--eval-trials 20] [--seed 0] [--replan capture|arrival]

`TargetDefenseParallelEnv(..., attackers=True)`: the defender (``defender_0``) chooses its target at
decision epochs, the attacker chooses every spawn angle (one of ``--bins``) and every inevitable
capture's point (one of ``--bins`` points of the Apollonius circle). Rewards are zero-sum.

Both policies are softmax policies trained by REINFORCE on the episode return (baseline: the
running mean), simultaneously:

* attacker, spawn: one logit per bin *relative to the defender's bearing* (bin k - the defender's
  bin), so the policy is rotation invariant; capture: one logit per circle point, mirrored when the
  next arrival lies on the other side of the intruder's ray.
* defender: a linear score of each capturable shown slot (its observation features) and one logit
  for the idle run.

The evaluation plays trials 0..N-1 of seed 2023 (never trained on) four ways and prints the mean
capture fraction: the scenario's own rules on both sides (uniform angles rounded to the bins, the
farthest capture point), the learned attacker against the scenario's defender, the learned
defender against the uniform attacker, learned against learned, and the scenario's defender against
the scenario rules' worst case (adversarial arrivals on the same bins, with the farthest and the lure
capture points).
"""

from __future__ import annotations

import argparse
import math
import time
from typing import Any

import numpy as np

from tdsim.engine.attacker import PendingCapture, PendingSpawn
from tdsim.envs import TargetDefenseParallelEnv
from tdsim.envs.attacker import AGENT
from tdsim.envs.observation import F

DEFENDER = "defender_0"


def scenario(
    period: float,
    horizon: float,
    bins: int,
    angles: str = "uniform",
    capture: str = "farthest",
    replan: str = "capture",
) -> dict[str, Any]:
    arrivals: dict[str, Any] = {"process": "periodic", "period": period}
    if angles == "adversarial":
        arrivals["angles"] = {"distribution": "adversarial", "candidates": bins}
    return {
        "name": "two-sided",
        "game": {"target_radius": 4, "sensing_radius": 1, "tsr_width": 5, "speed_ratio": 0.75},
        "arrivals": arrivals,
        "defender": {"strategy": "earliest_breach", "replan": replan},
        "intruders": {"capture_point": capture, "capture_candidates": bins},
        "run": {"horizon": horizon, "seed": 2023},
    }


def softmax(logits: np.ndarray) -> np.ndarray:
    z = np.exp(logits - logits.max())
    return z / z.sum()


class Attacker:
    """Spawn logits by bin relative to the defender's bearing; capture logits by circle point."""

    def __init__(self, bins: int, rng: np.random.Generator) -> None:
        self.bins = bins
        self.spawn = np.zeros(bins)
        self.capture = np.zeros(bins)
        self.rng = rng

    def act(self, env: TargetDefenseParallelEnv, pending: Any, learn: bool) -> tuple[int, Any]:
        game = env.episode.driver.game  # type: ignore[union-attr]
        if isinstance(pending, PendingSpawn):
            x, y = game.defenders[0].pos(env.episode.now)
            shift = round(math.atan2(y, x) % (2 * math.pi) / (2 * math.pi) * self.bins) % self.bins
            p = softmax(self.spawn)
            j = int(self.rng.choice(self.bins, p=p)) if learn else int(np.argmax(p))
            return (j + shift) % self.bins, ("spawn", j, p)
        idx = len(game.intruders)
        flip = False
        if idx < len(game.schedule):  # mirror when the next spawn is on the other side of the intruder's ray
            nxt = game.schedule[idx].theta
            xa = pending.xa
            flip = xa[0] * math.sin(nxt) - xa[1] * math.cos(nxt) < 0
        p = softmax(self.capture)
        j = int(self.rng.choice(self.bins, p=p)) if learn else int(np.argmax(p))
        return ((-j) % self.bins if flip else j), ("capture", j, p)

    def update(self, trace: list[Any], advantage: float, rate: float) -> None:
        for kind, j, p in trace:
            grad = -p
            grad[j] += 1.0
            (self.spawn if kind == "spawn" else self.capture)[:] += rate * advantage * grad


class Defender:
    """A linear score per capturable slot, one logit for idle."""

    def __init__(self, slots: int, scale: np.ndarray, rng: np.random.Generator) -> None:
        self.slots = slots
        self.scale = np.where(scale > 0, scale, 1.0)[: slots * F].reshape(slots, F)
        self.w = np.zeros(F)
        self.w[3] = -4.0  # radius (scaled): start near Earliest Breach, the closest to the target first
        self.idle = -4.0
        self.rng = rng

    def act(self, obs: np.ndarray, mask: np.ndarray, learn: bool) -> tuple[int, Any]:
        feats = obs[: self.slots * F].reshape(self.slots, F) / self.scale
        allowed = np.flatnonzero(mask[: self.slots + 1])
        logits = np.array([self.idle if k == self.slots else float(feats[k] @ self.w) for k in allowed])
        p = softmax(logits)
        i = int(self.rng.choice(len(allowed), p=p)) if learn else int(np.argmax(p))
        return int(allowed[i]), (allowed, i, p, feats)

    def update(self, trace: list[Any], advantage: float, rate: float) -> None:
        for allowed, i, p, feats in trace:
            for n, k in enumerate(allowed):
                g = (1.0 if n == i else 0.0) - p[n]
                if k == self.slots:
                    self.idle += rate * advantage * g
                else:
                    self.w += rate * advantage * g * feats[k]


def episode(
    env: TargetDefenseParallelEnv,
    seed: int,
    trial: int,
    attacker: Attacker | None,
    defender: Defender | None,
    learn: bool,
) -> tuple[float, list[Any], list[Any], float]:
    """One episode; None plays the scenario's own rule for that side. Returns the defender's return,
    both traces and the capture fraction."""
    obs, infos = env.reset(seed=seed, options={"trial": trial})
    total = 0.0
    a_trace: list[Any] = []
    d_trace: list[Any] = []
    while env.agents:
        actions = env.engine_actions()
        pending = env.episode.attacker_pending
        if pending is not None and attacker is not None:
            actions[AGENT], step = attacker.act(env, pending, learn)
            a_trace.append(step)
        elif pending is None and defender is not None and infos[DEFENDER]["deciding"]:
            actions[DEFENDER], step = defender.act(obs[DEFENDER], infos[DEFENDER]["action_mask"], learn)
            d_trace.append(step)
        obs, rewards, _, _, infos = env.step(actions)
        total += rewards[DEFENDER]
    summary = env.trial_result.summary
    return total, a_trace, d_trace, float(summary["capture_fraction"])


def evaluate(env: TargetDefenseParallelEnv, attacker: Attacker | None, defender: Defender | None, n: int) -> float:
    return float(np.mean([episode(env, 2023, i, attacker, defender, learn=False)[3] for i in range(n)]))


class Uniform(Attacker):
    """Uniformly random bins (the uniform arrivals on the bins) and the farthest capture point."""

    def act(self, env: TargetDefenseParallelEnv, pending: Any, learn: bool) -> tuple[int, Any]:
        if isinstance(pending, PendingCapture):
            return 0, ("capture", 0, softmax(self.capture))
        return int(self.rng.integers(self.bins)), ("spawn", 0, softmax(self.spawn))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--iterations", type=int, default=40)
    ap.add_argument("--episodes", type=int, default=4)
    ap.add_argument("--period", type=float, default=6.0)
    ap.add_argument("--bins", type=int, default=16)
    ap.add_argument("--horizon", type=float, default=120.0)
    ap.add_argument("--rate", type=float, default=0.05)
    ap.add_argument("--eval-trials", type=int, default=20)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--replan", choices=("capture", "arrival"), default="capture")
    args = ap.parse_args()
    sc = scenario(args.period, args.horizon, args.bins, replan=args.replan)
    env = TargetDefenseParallelEnv(sc, max_candidates=8, attackers=True, angle_bins=args.bins)
    rng = np.random.default_rng(args.seed)
    scale = np.maximum(np.abs(env.bounds.low), np.abs(env.bounds.high))
    attacker, defender = Attacker(args.bins, rng), Defender(8, scale, rng)
    baseline, spread, t0, trial = 0.0, 1.0, time.perf_counter(), 0
    for it in range(args.iterations):
        returns = []
        for _ in range(args.episodes):
            ret, a_trace, d_trace, _ = episode(env, args.seed + 1, trial, attacker, defender, learn=True)
            trial += 1
            advantage = (ret - baseline) / spread  # normalised by the running spread of the returns
            defender.update(d_trace, advantage, args.rate)
            attacker.update(a_trace, -advantage, args.rate)
            baseline += 0.1 * (ret - baseline)
            spread = max(1.0, spread + 0.1 * (abs(ret - baseline) - spread))  # floor: a settled game
            returns.append(ret)
        if it % 10 == 9 or it == args.iterations - 1:
            print(f"iteration {it + 1}: defender return {np.mean(returns):+.2f} (attacker {-np.mean(returns):+.2f})")
    minutes = (time.perf_counter() - t0) / 60
    print(f"trained on {trial} episodes in {minutes:.1f} min (period {args.period:g}, horizon {args.horizon:g})")
    print(f"attacker spawn logits by bin from the defender's bearing: {np.round(attacker.spawn, 2).tolist()}")
    print(f"attacker capture logits by circle point (0 = farthest): {np.round(attacker.capture, 2).tolist()}")
    if args.eval_trials:
        n = args.eval_trials

        def uniform() -> Uniform:  # the same random angles in every evaluation
            return Uniform(args.bins, np.random.default_rng(1))

        print(f"capture fraction, trials 0..{n - 1} of seed 2023 (mean):")
        print(f"  scenario's defender vs uniform attacker  {evaluate(env, uniform(), None, n):.4f}")
        print(f"  scenario's defender vs learned attacker  {evaluate(env, attacker, None, n):.4f}")
        print(f"  learned defender vs uniform attacker     {evaluate(env, uniform(), defender, n):.4f}")
        print(f"  learned defender vs learned attacker     {evaluate(env, attacker, defender, n):.4f}")
        for capture in ("farthest", "lure"):  # the scenario's own worst-case rules, as engine actions
            rules = scenario(args.period, args.horizon, args.bins, "adversarial", capture, args.replan)
            env_rules = TargetDefenseParallelEnv(rules, max_candidates=8, attackers=True, angle_bins=args.bins)
            print(f"  scenario's defender vs adversarial + {capture:8s} {evaluate(env_rules, None, None, n):.4f}")


if __name__ == "__main__":
    main()
