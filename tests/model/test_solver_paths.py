"""The solver's two paths: its kernels compiled (numba) and the same functions interpreted (Python).

Both paths run on the same random problems (several games and planners, defenders near and far,
the quartic's breaks and the certified Eq. (8) search, the infimum); every answer must agree to the
last bit: tau, offset, kind, branch and every leg of the plan. This checks numba's semantics against
Python's (rounding, modulo, integer conversions) on the one source; the answers themselves are
checked against independent constructions in tests/model/test_engagement.py and tests/model/test_reach.py.
"""

from __future__ import annotations

import math
import os
from collections import Counter
from collections.abc import Iterator

import numpy as np
import pytest
from numba.core.registry import CPUDispatcher

from tdsim.model import engagement as eng
from tdsim.model import jit
from tdsim.model.detour import PlannerConfig
from tdsim.model.geometry import Point
from tdsim.model.params import PAPER_PARAMS, GameParams
from tdsim.model.solver import game, layout, plan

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


@pytest.mark.parametrize("game_index", range(len(GAMES)))
def test_compiled_and_interpreted_solves_agree_to_the_last_bit(game_index: int) -> None:
    p, cfg = GAMES[game_index]
    methods: Counter[str] = Counter()
    for xd, xa in _problems(p, 150, 100 + game_index):
        python, compiled = _both(lambda a, b: eng.earliest_engagement(p, a, b, config=cfg), xd, xa)
        assert python == compiled, (xd, xa)
        methods[getattr(python, "method", "none")] += 1
        python8, compiled8 = _both(eng.eq8_engagement, p, xd, xa)
        assert python8 == compiled8, (xd, xa)
    # the problems reach every branch of the solve
    assert methods["straight"] and methods["detour-ccw"] + methods["detour-cw"] and methods["none"], methods


def test_certified_eq8_search_and_infimum_agree() -> None:
    """Without the quartic's breaks (eq8='certified') both paths run the certified Eq. (8) search; the
    infimum's search (tangent and arc, the elliptic integral) agrees too."""
    p, cfg = GAMES[0]
    answered = 0
    for xd, xa in _problems(p, 60, 7):
        fr = eng._frame(xd, xa)
        if math.hypot(*fr.q0) <= p.sensing_radius:
            continue
        python, compiled = _both(eng._solve, p, fr, eng.KINDS_SAFE, cfg, "certified")
        assert python == compiled, (xd, xa)
        python_inf, compiled_inf = _both(eng._solve, p, fr, eng.KINDS_INF, cfg)
        assert python_inf == compiled_inf, (xd, xa)
        answered += python is not None
    assert answered > 10


def test_the_switch_rebinds_every_kernel() -> None:
    """Interpreted, every kernel name of the solver is its plain function (callers and callees alike);
    compiled, its dispatcher."""
    with jit.solver_path(False):
        assert not isinstance(plan.build, CPUDispatcher) and not isinstance(layout.polygon_pieces, CPUDispatcher)
        assert any(k.py_func is plan.build for k in jit.KERNELS)
    with jit.solver_path(True):
        assert isinstance(plan.build, CPUDispatcher) and isinstance(layout.polygon_pieces, CPUDispatcher)
        assert plan.build in jit.KERNELS


def test_a_search_that_cannot_finish_raises() -> None:
    """A table overflow (here forced on the interpreted path) is an error naming the solver, not an answer."""
    p, cfg = GAMES[0]
    xd, xa = (6.2, 0.9), (7.0, 0.0)  # behind the intruder: a detour is searched
    with jit.solver_path(False):
        pieces = layout.polygon_pieces
        layout.polygon_pieces = lambda *args: -1
        try:
            with pytest.raises(RuntimeError, match="engagement solver: the certified search could not finish"):
                eng.earliest_engagement(p, xd, xa, config=cfg)
        finally:
            layout.polygon_pieces = pieces


def test_game_array_layout() -> None:
    p, cfg = GAMES[1]
    g = game.game_array(p, cfg)
    n = cfg.detour_sides
    assert g.shape == (game.HEADER + 6 * n + 1,) and g[game.SIDES] == n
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
