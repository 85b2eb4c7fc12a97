"""Hypothesis profiles: ``TDSIM_HYPOTHESIS=ci`` (set by .ci/run) derandomizes every property
test, so a CI run is reproducible to the example; without it each run explores new examples."""

from __future__ import annotations

import os

from hypothesis import settings

settings.register_profile("ci", derandomize=True, print_blob=True)
settings.register_profile("dev", print_blob=True)
settings.load_profile(os.environ.get("TDSIM_HYPOTHESIS", "dev"))
