"""The sequential paper's Figs. 6-7 maps (`tdsim.studies.sequential`): blanks, closed forms, iso-line slopes."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from tdsim.model import sequential as seq
from tdsim.model.params import GameParams
from tdsim.studies import sequential as seqs


@pytest.mark.parametrize("spec", seqs.MAPS, ids=lambda s: s.name)
def test_blank_exactly_where_an_assumption_fails(spec: seqs.MapSpec) -> None:
    tab = seqs.closed_form_map(spec, 9, 9)
    for _, row in tab.iterrows():
        v = {**spec.fixed, spec.x: row["x"], spec.y: row["y"]}
        r_t, a, w, nu = v["target_radius"], v["sensing_radius"], v["tsr_width"], v["speed_ratio"]
        gamma = nu / (1 - nu * nu)
        fails_2a = (1 + 2 * gamma) * a > w * (1 + 1e-12)
        fails_2b = nu * r_t > w * (1 + 1e-12)
        # after a breach the defender left r_c = r_T + 2 gamma rho_A one run rho_T/nu earlier
        fails_chain = (r_t + 2 * gamma * a) - w / nu > w / nu - r_t
        assert (row["assumption"] == "holds") == (not (fails_2a or fails_2b or fails_chain)), dict(row)
        if row["assumption"] == "holds":
            p = seq.capture_probability(GameParams(r_t, a, w, nu))
            assert row["eq13"] == seq.expected_percentage(p, seqs.MAP_COUNT)
            assert row["eq14"] == pytest.approx(100 / (2 - p), rel=1e-15)
        else:
            assert math.isnan(row["eq13"]) and math.isnan(row["eq14"])
    assert (tab["assumption"] == "holds").any() and (tab["assumption"] != "holds").any()


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_isoline_slope_of_a_known_surface(sign: float) -> None:
    """eq14 = 50 + 3 (y - 2.5 x) (or decreasing in y): every iso-line has slope 2.5 exactly."""
    rows = []
    for x in np.linspace(0, 2, 11):
        for y in np.linspace(0, 10, 21):
            rows.append({"x": x, "y": y, "eq14": 50 + sign * 3 * (y - 2.5 * x)})
    s = seqs.isoline_slopes(pd.DataFrame(rows), (45.0, 50.0, 55.0))
    assert len(s) == 3
    assert np.allclose(s["slope"], 2.5, atol=1e-9)
    assert (s["max_residual"] < 1e-9).all()


def test_simulated_cell_with_certain_capture_is_100_percent() -> None:
    """Fig. 6's top-left corner has p* = 1: every intruder is captured (and the cell is not blank)."""
    spec = seqs.MapSpec(
        "t", "sensing_radius", (0.25, 0.25), "tsr_width", (14.0, 14.0), {"target_radius": 5.0, "speed_ratio": 0.75}
    )
    assert seq.capture_probability(spec.params(0.25, 14.0)) == 1.0
    tab = seqs.simulated_map(spec, 1, 1, trials=2, count=6)
    assert list(tab["simulated"]) == [100.0] and list(tab["eq13"]) == [100.0]
