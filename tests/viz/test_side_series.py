"""Figures of a sweep over the intruders' side: one series per angle distribution, adversarial candidate
count and capture-point rule."""

from __future__ import annotations

from pathlib import Path

import pytest

from tdsim.analysis import summaries
from tdsim.io.runner import execute
from tdsim.io.scenario import parse_scenario
from tdsim.viz.series import _cell_attrs, _Series
from tdsim.viz.style import arrival_kind

ANGLES = """
name: side-figure
arrivals:
  process: periodic
  period: [8, 15]
  angles: [{distribution: uniform}, {distribution: adversarial, candidates: 24}]
defender: {strategy: earliest_breach}
run: {horizon: 60, trials: 2, seed: 1}
"""
CANDIDATES = """
name: side-figure
arrivals:
  process: periodic
  period: [8, 15]
  angles: [{distribution: adversarial, candidates: 360}, {distribution: adversarial, candidates: 359}]
defender: {strategy: earliest_breach}
run: {horizon: 60, trials: 2, seed: 1}
"""
CAPTURE_POINTS = """
name: side-figure
arrivals: {process: periodic, period: [8, 15]}
defender: {strategy: earliest_breach}
intruders: {capture_point: [farthest, lure], capture_candidates: 8}
run: {horizon: 60, trials: 2, seed: 1}
"""


@pytest.mark.parametrize(
    ("text", "words"),
    [
        (ANGLES, ("uniform angles", "adversarial angles")),
        (CANDIDATES, ("360 candidates", "359 candidates")),
        (CAPTURE_POINTS, ("capture point farthest", "capture point lure")),
    ],
)
def test_each_side_is_its_own_series(tmp_path: Path, text: str, words: tuple[str, str]) -> None:
    out = tmp_path / "run"
    execute(parse_scenario(text), out, workers=1, progress=False)
    series = _Series(_cell_attrs(out))
    labels = [series.label(k) for k in series.keys]
    assert len(labels) == 2 and all(any(w in s for s in labels) for w in words)
    ps = summaries.period_summary(out)
    ps["arrivals"] = ps["arrivals"].map(arrival_kind).astype("str")  # as the figures read it
    for key in series.keys:
        assert sorted(series.select(ps, key)["period"]) == [8.0, 15.0]  # one point per period, never pooled
    assert len({series.style(k)["linestyle"] for k in series.keys}) == 2
