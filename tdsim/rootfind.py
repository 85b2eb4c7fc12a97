"""Old import path of the certified search, now `tdsim.model.solver.search`, kept so that user code that names it
keeps importing."""

import sys

from tdsim.model.solver import search as _module

sys.modules[__name__] = _module
