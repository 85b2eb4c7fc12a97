"""Old import path of `tdsim.viz.figures`, kept so that user code and scenario files that name it keep working."""

import sys

from tdsim.viz import figures as _module

sys.modules[__name__] = _module
