"""Hypothesis profiles: ``TDSIM_HYPOTHESIS=ci`` (set by .ci/run) derandomizes every property
test, so a CI run is reproducible to the example; without it each run explores new examples.

Before the session, `pytest_configure` compiles the numba kernels once (see tdsim.model.jit.warm).

Also the tiny runs the figure tests (tests/viz/) share, executed once per session."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import settings

settings.register_profile("ci", derandomize=True, print_blob=True)
settings.register_profile("dev", print_blob=True)
settings.load_profile(os.environ.get("TDSIM_HYPOTHESIS", "dev"))


def pytest_configure(config: pytest.Config) -> None:
    """Compile the numba kernels once, in the session's controller (an xdist worker has ``workerinput``),
    before any worker starts: the workers then load the cache instead of all compiling and saving at once."""
    if not hasattr(config, "workerinput"):
        from tdsim.model import jit

        jit.warm()


# --------------------------------------------------------------------------------------
# tiny runs shared by the figure tests
# --------------------------------------------------------------------------------------

VIZ_SWEEP = """
name: test-plotting
game: {target_radius: 4, sensing_radius: 1, tsr_width: 5, speed_ratio: 0.75}
arrivals: {process: periodic, period: [2, 4]}
defender: {strategy: [nearest_agent, earliest_breach]}
run: {horizon: 30, trials: 2, seed: 5}
record: [trials, intruders, defender_path, events]
"""

VIZ_SINGLE = """
name: test-plotting-single
game: {target_radius: 4, sensing_radius: 1, tsr_width: 5, speed_ratio: 0.75}
arrivals: {process: periodic, period: 2}
defender: {strategy: weighted_distance, weight: [0.25, 0.5]}
run: {horizon: 30, trials: 2, seed: 5}
"""

VIZ_GAMES = """
name: test-plotting-games
game: {target_radius: 4, sensing_radius: 1, tsr_width: 5, speed_ratio: [0.75, 0.5]}
arrivals: {process: periodic, period: [2, 4]}
defender: {strategy: nearest_agent}
run: {horizon: 30, trials: 2, seed: 5}
"""


def _viz_execute(text: str, out: Path) -> Path:
    from tdsim.io.runner import execute
    from tdsim.io.scenario import parse_scenario

    execute(parse_scenario(text), out, workers=1, progress=False)
    return out


@pytest.fixture(scope="session")
def viz_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Two periods, Nearest Agent and Earliest Breach, every table recorded."""
    return _viz_execute(VIZ_SWEEP, tmp_path_factory.mktemp("viz") / "run")


@pytest.fixture(scope="session")
def viz_single(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One period, two weights, the trials and intruders tables only (no Earliest Breach)."""
    return _viz_execute(VIZ_SINGLE, tmp_path_factory.mktemp("viz") / "single")


@pytest.fixture(scope="session")
def viz_games(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Two periods, one strategy in two games (nu = 0.75 and 0.5): curves that differ."""
    return _viz_execute(VIZ_GAMES, tmp_path_factory.mktemp("viz") / "games")
