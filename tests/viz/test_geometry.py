"""tdsim.viz.geometry: Figs. 2-3 from the closed forms, the orbits and the outline of Omega_cap."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from tdsim.model import geometry as geo
from tdsim.model.params import PAPER_PARAMS
from tdsim.viz.geometry import _capturable_polygons, _orbit_count, fig_geometry, theta_max_profile
from tests.support.figure_checks import check_files, no_pyplot_figures


def test_fig_geometry(tmp_path: Path) -> None:
    paths = fig_geometry(PAPER_PARAMS, tmp_path, period=2.0, n_radii=40)
    check_files(paths, {"fig2_engagement_surface", "fig3_capturable_set"})
    no_pyplot_figures()


def test_capturable_polygons_split_on_gaps() -> None:
    r = np.linspace(1.0, 2.0, 6)
    tm = np.array([np.nan, 0.2, 0.3, np.nan, 0.4, 0.5])
    polys = _capturable_polygons(r, tm, n_arc=5)
    assert len(polys) == 2
    # upper curve, outer arc, lower curve, inner arc: 2 + 5 + 2 + 5 points each
    assert [p.shape for p in polys] == [(14, 2), (14, 2)]
    radii = np.hypot(polys[1][:, 0], polys[1][:, 1])
    assert math.isclose(radii.min(), r[4])
    assert math.isclose(radii.max(), r[5])


def test_orbit_count_is_the_ceiling_of_rho_T_over_T_nu() -> None:
    """k = ceil(rho_T / (T nu)) orbits, at least one, and an exact integer is not rounded up by float noise."""
    nu, width = PAPER_PARAMS.speed_ratio, PAPER_PARAMS.tsr_width
    assert _orbit_count(PAPER_PARAMS, 2.0) == 4  # 5 / 1.5 = 3.33
    assert _orbit_count(PAPER_PARAMS, width / (2.0 * nu)) == 2  # ratio 2 up to rounding
    assert _orbit_count(PAPER_PARAMS, 100.0) == 1


def test_theta_max_profile_is_nan_where_nothing_is_capturable() -> None:
    rd = PAPER_PARAMS.capture_radius
    radii = np.linspace(PAPER_PARAMS.target_radius, PAPER_PARAMS.spawn_radius, 7)
    got = theta_max_profile(PAPER_PARAMS, rd, radii)
    for r, g in zip(radii, got, strict=True):
        want = geo.max_angular_separation(PAPER_PARAMS, rd, float(r))
        assert (math.isnan(g) and want is None) or g == want
