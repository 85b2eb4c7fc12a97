"""Figures of a warning-time sweep: one series per warning time, labelled with it."""

from __future__ import annotations

from pathlib import Path

from tdsim.analysis import summaries
from tdsim.io.runner import execute
from tdsim.io.scenario import parse_scenario
from tdsim.viz.series import _cell_attrs, _Series
from tdsim.viz.style import arrival_kind

TEXT = """
name: warned-figure
arrivals: {process: periodic, period: [2, 4]}
defender: {strategy: earliest_breach, warning_time: [0, 4]}
run: {horizon: 30, trials: 2, seed: 1}
"""


def test_each_warning_time_is_its_own_series(tmp_path: Path) -> None:
    out = tmp_path / "run"
    execute(parse_scenario(TEXT), out, workers=1, progress=False)
    series = _Series(_cell_attrs(out))
    labels = [series.label(k) for k in series.keys]
    assert len(labels) == 2 and len(set(labels)) == 2
    assert any("warning 0" in s for s in labels) and any("warning 4" in s for s in labels)
    ps = summaries.period_summary(out)
    ps["arrivals"] = ps["arrivals"].map(arrival_kind).astype("str")  # as the figures read it
    for key in series.keys:
        rows = series.select(ps, key)
        assert sorted(rows["period"]) == [2.0, 4.0]  # one point per period, never two warning times pooled
    assert len({series.style(k)["linestyle"] for k in series.keys}) == 2
