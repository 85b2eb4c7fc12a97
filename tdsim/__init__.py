"""tdsim: an exact, event-driven simulator of target-defense games.

The game of Pourghorban & Maity, "Target Defense against Periodically Arriving
Intruders": one defender (speed 1) guards a circular target against intruders
that arrive periodically on the TSR boundary and run radially inward.
"""

from tdsim import old_paths
from tdsim.model.params import PAPER_PARAMS, GameParams, ParameterError

old_paths.install()  # `import tdsim.geometry` and the other old paths: a DeprecationWarning, then the new module

__version__ = "0.1.0"
__all__ = ["PAPER_PARAMS", "GameParams", "ParameterError", "__version__"]
