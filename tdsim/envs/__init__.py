"""Learning interfaces: the exact game at decision epochs, for Gymnasium and PettingZoo.

`TargetDefenseEnv` (one defender, Gymnasium 1.x, registered as ``tdsim/TargetDefense-v0``
when this package is imported) and `TargetDefenseParallelEnv` (a team, PettingZoo's Parallel
API). Both need the optional extra: ``pip install 'tdsim[rl]'``.
"""

from __future__ import annotations

try:
    import gymnasium
except ImportError as exc:  # pragma: no cover - depends on the extra
    raise ImportError("tdsim.envs needs Gymnasium and PettingZoo: pip install 'tdsim[rl]'") from exc

from tdsim.envs.gym_env import TargetDefenseEnv
from tdsim.envs.observation import GLOBAL_FEATURES, SLOT_FEATURES, observation_bounds

ENV_ID = "tdsim/TargetDefense-v0"

if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="tdsim.envs.gym_env:TargetDefenseEnv")


def __getattr__(name: str) -> object:
    # PettingZoo is imported only when the team environment is asked for
    if name == "TargetDefenseParallelEnv":
        from tdsim.envs.parallel_env import TargetDefenseParallelEnv

        return TargetDefenseParallelEnv
    raise AttributeError(f"module 'tdsim.envs' has no attribute {name!r}")


__all__ = [
    "ENV_ID",
    "GLOBAL_FEATURES",
    "SLOT_FEATURES",
    "TargetDefenseEnv",
    "TargetDefenseParallelEnv",
    "observation_bounds",
]
