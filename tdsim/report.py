"""Old import path of `tdsim.analysis.report`, kept so that user code and scenario files that name it keep working."""

import sys

from tdsim.analysis import report as _module

sys.modules[__name__] = _module
