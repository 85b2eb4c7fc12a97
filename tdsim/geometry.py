"""Old import path of `tdsim.model.geometry`, kept so that user code and scenario files that name it keep working."""

import sys

from tdsim.model import geometry as _module

sys.modules[__name__] = _module
