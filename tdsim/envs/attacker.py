"""The intruders' agent of the two-sided environment: spawn angles and capture points as bins.

`TargetDefenseParallelEnv(scenario, attackers=True, angle_bins=K)` adds the agent ``attacker``.
It acts at two kinds of steps (every defender waits with "continue" then):

* **spawn**: an arrival is about to appear; action k < K puts it at angle ``-pi + 2 pi k / K`` on
  the spawn circle (`spawn_bin_angle`: the adversarial arrivals' candidate angles when K equals their
  ``candidates``, `tdsim.model.arrivals.candidate_angles`).
* **capture**: a contact made an intruder's capture inevitable; action k < C takes it at the k-th
  of C equally spaced points of its Apollonius circle, the farthest from the target first
  (`tdsim.model.capture_set.circle_points`; C = ``capture_bins``, by default the scenario's
  ``intruders.capture_candidates``, so the bins are ``lure``'s candidates).

Action space ``Discrete(B + 1)``, B = max(K, C): the action B is "continue", the only one allowed
while the defenders decide. ``info["action_mask"]`` allows the first K (spawn) or C (capture)
actions. Rewards are zero-sum: the attacker receives minus the team reward.

Observation (float64, `ATTACKER_FEATURES` then per defender x, y): the step's kind, the time, the
next arrival (angle and delay; at a spawn the one spawning), the capture's intruder, defender and
disc (zeros at a spawn), lengths in units of the spawn radius.
"""

from __future__ import annotations

import math

import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from tdsim.engine import Game
from tdsim.engine.attacker import PendingCapture, PendingSpawn
from tdsim.model.arrivals import candidate_angles
from tdsim.model.geometry import Point, wrap_angle

AGENT = "attacker"

ATTACKER_FEATURES = (
    "is_spawn",
    "is_capture",
    "time",
    "next_cos",
    "next_sin",
    "next_delay",
    "intruder_x",
    "intruder_y",
    "pursuer_x",
    "pursuer_y",
    "disc_x",
    "disc_y",
    "disc_radius",
)
"""The attacker's features before the defenders' positions (time in units of the horizon, delays of
the unopposed breach time rho_T / nu, lengths of the spawn radius)."""

LIMIT = 4.0
"""Every feature lies in [-LIMIT, LIMIT] (clipped: lengths stay within ~1.2 spawn radii)."""


def spawn_bin_angle(k: int, bins: int) -> float:
    """The spawn angle of bin k of ``bins``: -pi + 2 pi k / bins, the adversarial arrivals' candidate k."""
    return candidate_angles(bins)[k]


def nearest_bin(theta: float, bins: int) -> int:
    """The bin whose angle is nearest to ``theta`` (exact for a bin's own angle)."""
    angles = candidate_angles(bins)
    if theta in angles:
        return angles.index(theta)
    return min(range(bins), key=lambda k: abs(wrap_angle(theta - angles[k])))


class AttackerSide:
    """The attacker agent's spaces, masks, observation and answers (module docstring)."""

    def __init__(self, game: Game, horizon: float, angle_bins: int, capture_bins: int) -> None:
        self.angle_bins = angle_bins
        self.capture_bins = capture_bins
        self.cont = max(angle_bins, capture_bins)
        self.n_defenders = len(game.defenders)
        self.horizon = horizon
        self.action_space = spaces.Discrete(self.cont + 1)
        n = len(ATTACKER_FEATURES) + 2 * self.n_defenders
        self.observation_space = spaces.Box(-LIMIT, LIMIT, shape=(n,), dtype=np.float64)

    def mask(self, pending: PendingSpawn | PendingCapture | None) -> NDArray[np.int8]:
        mask = np.zeros(self.cont + 1, dtype=np.int8)
        if isinstance(pending, PendingSpawn):
            mask[: self.angle_bins] = 1
        elif isinstance(pending, PendingCapture):
            mask[: self.capture_bins] = 1
        else:
            mask[self.cont] = 1
        return mask

    def answer(self, pending: PendingSpawn | PendingCapture, k: int) -> None:
        """Apply action k (allowed by the mask) to the pending decision."""
        if isinstance(pending, PendingSpawn):
            pending.answer(spawn_bin_angle(k, self.angle_bins))
        else:
            pending.answer(pending.circle_points(self.capture_bins)[k])

    def engine_action(self, pending: PendingSpawn | PendingCapture | None) -> int:
        """The scenario's own choice as an action (exact when it is a bin's; else the nearest bin)."""
        if pending is None:
            return self.cont
        if isinstance(pending, PendingSpawn):
            return nearest_bin(pending.engine_theta, self.angle_bins)
        points = pending.circle_points(self.capture_bins)
        want = pending.engine_point
        if want in points:
            return points.index(want)
        return min(range(len(points)), key=lambda k: math.hypot(points[k][0] - want[0], points[k][1] - want[1]))

    def observe(self, game: Game, pending: PendingSpawn | PendingCapture | None, now: float) -> NDArray[np.float64]:
        p = game.p
        scale = p.spawn_radius
        unit_time = p.tsr_width / p.speed_ratio
        obs = np.zeros(self.observation_space.shape, dtype=np.float64)
        obs[2] = now / self.horizon
        idx = len(game.intruders)
        nxt = game.schedule[idx] if idx < len(game.schedule) else None
        if isinstance(pending, PendingSpawn):
            obs[0] = 1.0
            obs[5] = max(0.0, pending.time - now) / unit_time
        elif isinstance(pending, PendingCapture):
            obs[1] = 1.0
            if nxt is not None:
                obs[3], obs[4] = math.cos(nxt.theta), math.sin(nxt.theta)
                obs[5] = 0.0 if game.triggered else max(0.0, nxt.t - now) / unit_time
            cx, cy, rc = pending.disc()
            obs[6:13] = (*_scaled(pending.xa, scale), *_scaled(pending.xd, scale), cx / scale, cy / scale, rc / scale)
        for d in game.defenders:
            x, y = d.pos(now)
            obs[len(ATTACKER_FEATURES) + 2 * d.id : len(ATTACKER_FEATURES) + 2 * d.id + 2] = (x / scale, y / scale)
        return np.clip(obs, -LIMIT, LIMIT)


def _scaled(point: Point, scale: float) -> tuple[float, float]:
    return (point[0] / scale, point[1] / scale)
