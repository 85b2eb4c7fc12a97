"""Old import path of `tdsim.studies.paper`, kept so that user code and scenario files that name it keep working."""

import sys

from tdsim.studies import paper as _module

sys.modules[__name__] = _module
