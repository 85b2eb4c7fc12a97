"""Replay page benchmark: one 10,000-time-unit trial (paper parameters, T = 2) in headless Chromium.

Prints the page's size, the time to write it, and the page's own timing of a redraw at 200
instants spread over the game (``#bench=200``: positions, trails of the last 2 rho_T/nu time
units, discs, counts, the state output). The target: the page stays responsive, i.e. a
redraw well under a frame at 60 Hz (16.7 ms). Needs Debian's ``chromium``.
"""

from __future__ import annotations

import json
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the checkout: tdsim and tests.support

from tdsim.io.runner import execute
from tdsim.io.scenario import parse_scenario
from tdsim.viz.replay import write_replay
from tests.support import headless

SCENARIO = """
name: bench-replay
game: {target_radius: 4, sensing_radius: 1, tsr_width: 5, speed_ratio: 0.75}
arrivals: {process: periodic, period: 2}
defender: {strategy: weighted_distance, weight: 0.25}
run: {horizon: 10000, trials: 1, seed: 2023}
record: [trials, intruders, defender_path, intruder_path, events]
"""


def main() -> None:
    if headless.chromium() is None:
        print("bench_replay: no chromium installed (apt-get install chromium); skipped")
        return
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "run"
        t0 = time.perf_counter()
        execute(parse_scenario(SCENARIO), out, workers=1, progress=False)
        t_run = time.perf_counter() - t0
        t0 = time.perf_counter()
        page = write_replay(out, Path(tmp) / "replay.html")
        t_write = time.perf_counter() - t0
        size = page.stat().st_size
        t0 = time.perf_counter()
        got = headless.dump_dom(page, "t=5000&bench=200", budget_ms=20000, timeout=180.0)
        t_load = time.perf_counter() - t0
        bench = json.loads(got.output("bench"))
        print(
            f"trial of 10,000 time units: ran in {t_run:.1f} s; {bench['intruders']} intruders, "
            f"{bench['segments']} intruder segments, {bench['defender_legs']} defender legs"
        )
        print(
            f"replay page: {size / 1e6:.2f} MB, written in {t_write:.2f} s; headless load + 200 redraws {t_load:.1f} s"
        )
        print(f"redraw: {bench['ms_per_draw']:.2f} ms per frame (target: well under 16.7 ms)")
        print(f"console messages: {len(got.console)}")


if __name__ == "__main__":
    main()
