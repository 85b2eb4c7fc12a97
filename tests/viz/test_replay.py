"""tdsim.viz.replay: the self-contained replay page.

The browser tests load the page in a real headless Chromium (``@pytest.mark.browser``; skipped
with the reason when no Chromium is installed, `.ci/run` installs it): no console message,
``#t=`` sets the clock, and what the page says it draws equals `analysis.positions` to 1e-9.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from tdsim import analysis
from tdsim.analysis.positions import PathsError
from tdsim.io.runner import execute
from tdsim.io.scenario import parse_scenario
from tdsim.viz.replay import render_page, replay_payload, write_replay
from tests.support import headless
from tests.support import synthetic_game as sg

REAL = """
name: test-replay
game: {target_radius: 4, sensing_radius: 1, tsr_width: 5, speed_ratio: 0.75}
arrivals: {process: periodic, period: 2}
defender: {strategy: weighted_distance, weight: 0.25}
run: {horizon: 120, trials: 1, seed: 3}
record: [trials, intruders, defender_path, intruder_path, events]
"""

browser = pytest.mark.skipif(
    headless.chromium() is None and not os.environ.get("TDSIM_REQUIRE_BROWSER"),  # CI sets it: fail, never skip
    reason="no Chromium installed (apt-get install chromium, or set TDSIM_CHROMIUM); .ci/run installs it",
)


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return sg.write(tmp_path_factory.mktemp("replay") / "synthetic")


@pytest.fixture(scope="module")
def real(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("replay") / "real"
    execute(parse_scenario(REAL), out, workers=1, progress=False)
    return out


def _assert_state_equals_positions(state: dict, out: Path, t: float) -> None:
    want = analysis.positions(out, None, None, t)
    assert state["t"] == t
    assert np.allclose(state["defenders"], want.defenders, rtol=0.0, atol=1e-9)
    assert set(state["intruders"]) == {str(i) for i in want.intruders}, t
    for i, xy in want.intruders.items():
        assert np.allclose(state["intruders"][str(i)], xy, rtol=0.0, atol=1e-9), (t, i)


def test_page_is_self_contained(synthetic: Path, tmp_path: Path) -> None:
    page = write_replay(synthetic, tmp_path / "r.html").read_text()
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:|//)""", page), "the page must not load anything"
    assert "fetch(" not in page and "XMLHttpRequest" not in page
    data = re.search(r"const DATA = (\{.*?\});\n", page, re.S)
    assert data is not None
    payload = json.loads(data.group(1))
    assert payload["horizon"] == sg.HORIZON
    assert payload["intruders"]["id"] == [0, 1, 2, 3, 4, 5]
    assert payload["intruder_modes"][:4] == ["radial", "capture_run", "breach_run", "escape_run"]


def test_payload_cannot_end_the_script(synthetic: Path) -> None:
    payload = replay_payload(analysis.load_paths(synthetic))
    payload["title"] = "</script><script>alert(1)</script>"
    payload["labels"]["scenario"] = "</script>"
    page = render_page(payload)
    assert page.count("</script>") == 1


def test_missing_intruder_path_is_a_clear_error(tmp_path: Path) -> None:
    out = sg.write(tmp_path / "no-ipath", skip=("intruder_path",))
    with pytest.raises(PathsError, match=r"intruder_path.*record"):
        write_replay(out, tmp_path / "r.html")
    res = subprocess.run(
        [sys.executable, "-m", "tdsim", "replay", str(out), "-o", str(tmp_path / "r.html")],
        capture_output=True,
        text=True,
        check=False,
    )
    assert res.returncode == 2
    assert "intruder_path" in res.stderr and "record" in res.stderr


def test_replay_command_writes_the_page(synthetic: Path, tmp_path: Path) -> None:
    dest = tmp_path / "cli.html"
    res = subprocess.run(
        [sys.executable, "-m", "tdsim", "replay", str(synthetic), "--trial", "0", "-o", str(dest)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert res.returncode == 0, res.stderr
    assert dest.exists() and str(dest) in res.stdout
    assert "const DATA = {" in dest.read_text()


@pytest.mark.browser
@browser
def test_browser_synthetic_state_equals_positions(synthetic: Path, tmp_path: Path) -> None:
    page = write_replay(synthetic, tmp_path / "r.html")
    for t in (7.3, 12.5):
        got = headless.dump_dom(page, f"t={t}")
        assert got.console == [], got.console
        assert got.output("errors") == ""
        state = json.loads(got.output("state"))
        _assert_state_equals_positions(state, synthetic, t)
    assert json.loads(got.output("state"))["intruders"] == {}  # at 12.5 every intruder of the first wave is done


@pytest.mark.browser
@browser
def test_browser_real_run_state_equals_positions(real: Path, tmp_path: Path) -> None:
    page = write_replay(real, tmp_path / "r.html")
    paths = analysis.load_paths(real)
    events = paths.event_times()
    rng = np.random.default_rng(5)
    times = [float(rng.uniform(0, paths.horizon)), float(events[len(events) // 2])]
    for t in times:
        got = headless.dump_dom(page, f"t={t!r}")
        assert got.console == [], got.console
        state = json.loads(got.output("state"))
        _assert_state_equals_positions(state, real, t)
        assert len(state["intruders"]) > 0


def _expected_fates(out: Path, t: float, trail: float) -> dict[str, str]:
    """The fates the page shows at t: every intruder that ended in (t - trail, t) as captured, breached or escaped."""
    intr = analysis.load(out, "intruders")
    glyphs = {"captured": "cross", "breached": "ring", "escaped": "square"}
    recent = intr[(intr["t_end"] < t) & (t - intr["t_end"] <= trail) & intr["outcome"].isin(list(glyphs))]
    return {str(int(r.intruder)): glyphs[str(r.outcome)] for r in recent.itertuples()}


@pytest.mark.browser
@browser
def test_browser_live_intruders_and_fates_have_distinct_glyphs(real: Path, tmp_path: Path) -> None:
    """A live intruder is a filled dot; a breach a ring, a capture a cross, an escape a square (never a dot)."""
    page = write_replay(real, tmp_path / "r.html")
    paths = analysis.load_paths(real)
    trail = 2 * paths.params.tsr_width / paths.params.speed_ratio
    intr = analysis.load(real, "intruders")
    breach = float(intr[intr["outcome"] == "breached"]["t_end"].sort_values().iloc[3])
    capture = float(intr[intr["outcome"] == "captured"]["t_end"].sort_values().iloc[1])
    seen: set[str] = set()
    for t in (breach + 0.5, capture + 0.25):
        got = headless.dump_dom(page, f"t={t!r}")
        assert got.console == [], got.console
        drawn = json.loads(got.output("drawn"))
        state = json.loads(got.output("state"))
        assert drawn["t"] == t
        assert set(drawn["intruders"]) == set(state["intruders"]) and drawn["intruders"], t
        assert {d["glyph"] for d in drawn["intruders"].values()} == {"dot"}
        for i, d in drawn["intruders"].items():
            assert d["xy"] == state["intruders"][i]
        fates = {i: d["glyph"] for i, d in drawn["fates"].items()}
        assert fates == _expected_fates(real, t, trail), t
        assert "dot" not in fates.values()
        seen |= set(fates.values())
    assert {"ring", "cross"} <= seen  # both kinds of fate were on the page


@pytest.mark.browser
@browser
def test_browser_glyphs_differ_on_the_canvas(real: Path, tmp_path: Path) -> None:
    """On the canvas a live intruder's centre has its colour (a filled dot); a breach's centre does not,
    while its rim does (a ring)."""
    page = write_replay(real, tmp_path / "r.html")
    intr = analysis.load(real, "intruders")
    breach = float(intr[intr["outcome"] == "breached"]["t_end"].sort_values().iloc[3])
    got = headless.dump_dom(page, f"t={breach + 0.5!r}&sensing=0&trails=0&probe=1")  # nothing but the glyphs
    assert got.console == [], got.console
    drawn = json.loads(got.output("drawn"))
    colours = re.search(r"const COLOURS = (\[.*?\]);", page.read_text())
    assert colours is not None
    palette = [np.array([int(c[k : k + 2], 16) for k in (1, 3, 5)], dtype=float) for c in json.loads(colours.group(1))]

    def off(pixel: list[int], colour: np.ndarray) -> float:
        return float(np.abs(np.asarray(pixel, dtype=float) - colour).max())

    live = drawn["intruders"]
    rings = {i: g for i, g in drawn["fates"].items() if g["glyph"] == "ring"}
    assert live and rings
    for i, g in live.items():
        colour = palette[int(i) % len(palette)]
        assert off(g["row"][6], colour) < 8, (i, g["row"][6])  # filled: its colour at the centre
    for i, g in rings.items():
        colour = palette[int(i) % len(palette)]
        centre = off(g["row"][6], colour)
        rim = min(off(p, colour) for p in g["row"][:5] + g["row"][8:])  # the stroke, antialiased, 4-5 pixels out
        assert centre > 60, (i, g["row"])  # hollow
        assert rim < centre - 40, (i, g["row"])  # ...inside a rim of its colour
