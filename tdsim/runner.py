"""Old import path of `tdsim.io.runner`, kept so that user code and scenario files that name it keep working."""

import sys

from tdsim.io import runner as _module

sys.modules[__name__] = _module
