"""Old import path of the `tdsim.viz` package, kept so that user code and scenario files that name it keep working."""

import sys

from tdsim import viz as _module

sys.modules[__name__] = _module
