"""Old import path of `tdsim.model.engagement`, kept so that user code and scenario files that name it keep working."""

import sys

from tdsim.model import engagement as _module

sys.modules[__name__] = _module
