"""The Omega_cap disagreement map: Eq. (7)'s interval is geometry.is_capturable, point by point."""

from __future__ import annotations

import math
from pathlib import Path

from tdsim.model import geometry as geo
from tdsim.model.params import GameParams
from tdsim.viz.capturable import capturability_grid, disagreement_counts, fig_capturable_disagreement

P = GameParams(target_radius=4, sensing_radius=1, tsr_width=5, speed_ratio=0.75)


def test_interval_is_geometry_is_capturable() -> None:
    g = capturability_grid(P, P.capture_radius, n_radii=5, n_angles=9)
    for i, r in enumerate(g["radii"]):
        for j, a in enumerate(g["angles"]):
            want = geo.is_capturable(P, (P.capture_radius, 0.0), (r * math.cos(a), r * math.sin(a)))
            assert bool(g["interval"][i, j]) == want
    c = disagreement_counts(g)
    assert c["cells"] == 45 and 0 < c["interval"] < 45


def test_figure_is_written(tmp_path: Path) -> None:
    paths, counts = fig_capturable_disagreement(P, tmp_path, n_radii=3, n_angles=5)
    assert all(p.exists() and p.stat().st_size > 0 for p in paths)
    assert set(counts) == {"capture circle", "guaranteed radius", "centre"}
