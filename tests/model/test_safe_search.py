"""The compiled solve (tdsim.model.safe_search) against the pure-Python solver it ports.

Both paths run on the same random problems (several games and planners, defenders near and far,
the quartic's breaks and the certified Eq. (8) search); every answer must agree to the last bit:
tau, offset, kind, branch and every leg of the plan.
"""

from __future__ import annotations

import math
import os
from collections import Counter
from collections.abc import Iterator

import numpy as np
import pytest

from tdsim.model import engagement as eng
from tdsim.model import jit, safe_search
from tdsim.model.detour import PlannerConfig
from tdsim.model.geometry import Point
from tdsim.model.params import PAPER_PARAMS, GameParams

GAMES = [
    (PAPER_PARAMS, PlannerConfig()),
    (GameParams(target_radius=2.0, sensing_radius=0.6, tsr_width=3.0, speed_ratio=0.55), PlannerConfig(16, 1e-4)),
    (GameParams(target_radius=5.0, sensing_radius=1.5, tsr_width=16.0, speed_ratio=0.9), PlannerConfig(64, 1e-6)),
]


def _problems(p: GameParams, n: int, seed: int) -> list[tuple[Point, Point]]:
    """Intruders across the surface's radial range; defenders anywhere inside the spawn circle or
    a little outside the intruder's sensing disc (where detours are needed)."""
    rng = np.random.default_rng(seed)
    lo, _ = p.surface_radial_range
    out = []
    for k in range(n):
        ra, ta = rng.uniform(lo, p.spawn_radius), rng.uniform(-math.pi, math.pi)
        xa = (ra * math.cos(ta), ra * math.sin(ta))
        if k % 2:
            rd, td = rng.uniform(0.0, p.spawn_radius), rng.uniform(-math.pi, math.pi)
            xd = (rd * math.cos(td), rd * math.sin(td))
        else:
            rd, td = p.sensing_radius * rng.uniform(1.0, 2.5), rng.uniform(-math.pi, math.pi)
            xd = (xa[0] + rd * math.cos(td), xa[1] + rd * math.sin(td))
        out.append((xd, xa))
    return out


def _both(fn: object, *args: object) -> Iterator[object]:
    for flag in (False, True):
        with jit.solver_path(flag):
            yield fn(*args)  # type: ignore[operator]


@pytest.fixture
def kernel_statuses(monkeypatch: pytest.MonkeyPatch) -> Counter[int]:
    """Statuses the compiled solve answered during the test: a FALLBACK would let the Python path answer
    (and the comparison pass) for a problem the kernel is meant to handle."""
    statuses: Counter[int] = Counter()
    compiled_solve = safe_search.solve

    def spy(*args: object) -> tuple[int, float, int, int]:
        out = compiled_solve(*args)
        statuses[int(out[0])] += 1
        return out

    monkeypatch.setattr(safe_search, "solve", spy)
    return statuses


def _kernel_answered(statuses: Counter[int], fallbacks_before: int) -> None:
    assert statuses[safe_search.FOUND] > 0, statuses  # the kernel ran (and found engagements)
    assert statuses[safe_search.FALLBACK] == 0, statuses
    assert eng.kernel_fallbacks() == fallbacks_before


@pytest.mark.parametrize("game", range(len(GAMES)))
def test_compiled_solve_matches_python_to_the_last_bit(game: int, kernel_statuses: Counter[int]) -> None:
    p, cfg = GAMES[game]
    fallbacks = eng.kernel_fallbacks()
    methods: Counter[str] = Counter()
    for xd, xa in _problems(p, 150, 100 + game):
        python, compiled = _both(lambda a, b: eng.earliest_engagement(p, a, b, config=cfg), xd, xa)
        assert python == compiled, (xd, xa)
        methods[getattr(python, "method", "none")] += 1
        python8, compiled8 = _both(eng.eq8_engagement, p, xd, xa)
        assert python8 == compiled8, (xd, xa)
    # the problems reach every branch of the kernel
    assert methods["straight"] and methods["detour-ccw"] + methods["detour-cw"] and methods["none"], methods
    _kernel_answered(kernel_statuses, fallbacks)


def test_certified_eq8_search_matches_python(kernel_statuses: Counter[int]) -> None:
    """Without the quartic's breaks (eq8='certified') both paths run the certified Eq. (8) search."""
    p, cfg = GAMES[0]
    fallbacks = eng.kernel_fallbacks()
    for xd, xa in _problems(p, 60, 7):
        fr = eng._frame(xd, xa)
        if math.hypot(*fr.q0) <= p.sensing_radius:
            continue
        python, compiled = _both(eng._solve_on_branch, p, fr, eng.KINDS_SAFE, cfg, "certified")
        assert (python is None) == (compiled is None)
        if python is not None and compiled is not None:
            assert python[:3] == compiled[:3]
    _kernel_answered(kernel_statuses, fallbacks)


def test_a_fallback_is_counted_and_the_python_path_answers(monkeypatch: pytest.MonkeyPatch) -> None:
    """The spy above can see a fallback: a kernel answering FALLBACK is counted, and the answer is Python's."""
    p, cfg = GAMES[0]
    xd, xa = (4.5, 0.0), (6.0, 2.0)
    with jit.solver_path(False):
        python = eng.earliest_engagement(p, xd, xa, config=cfg)
    monkeypatch.setattr(safe_search, "solve", lambda *args: (safe_search.FALLBACK, 0.0, -1, 0))
    before = eng.kernel_fallbacks()
    with jit.solver_path(True):
        assert eng.earliest_engagement(p, xd, xa, config=cfg) == python
    assert eng.kernel_fallbacks() > before


def test_game_array_layout() -> None:
    p, cfg = GAMES[1]
    g = safe_search.game_array(p, cfg)
    n = cfg.detour_sides
    assert g.shape == (safe_search.HEADER + 6 * n + 1,) and g[safe_search.SIDES] == n
    assert not g.flags.writeable


def test_kernel_switch_rejects_unknown_values(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(jit.ENV_VAR, "fast")
    with pytest.raises(ValueError, match="TDSIM_KERNELS='fast'"):
        jit._from_environment()
    monkeypatch.setenv(jit.ENV_VAR, "python")
    assert jit._from_environment() is False


def test_kernel_cache_is_keyed_by_the_model_sources() -> None:
    """numba checks a cached kernel against its own file only: the directory carries a hash of them all."""
    import numba

    assert jit.CACHE_DIRECTORY is not None and jit.CACHE_DIRECTORY == numba.config.CACHE_DIR
    assert os.path.basename(jit.CACHE_DIRECTORY) == jit._kernels_folder_name()
    assert jit._kernels_folder_name().startswith("kernels-")
