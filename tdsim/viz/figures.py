"""Old import path of the `tdsim.viz` package (the figures were one module, now one per figure family)."""

import sys

from tdsim import viz as _module

sys.modules[__name__] = _module
