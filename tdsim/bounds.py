"""Old import path of `tdsim.model.bounds`, kept so that user code and scenario files that name it keep working."""

import sys

from tdsim.model import bounds as _module

sys.modules[__name__] = _module
