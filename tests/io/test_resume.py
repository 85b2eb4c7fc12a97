"""Kill a real sweep part-way with a real signal, resume it, and get the same tables.

The kill comes at a deterministic point: as soon as the first ``trials`` chunk file exists
(not after a time, nor after a number of chunks that a loaded machine may not reach)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

TDSIM = [sys.executable, "-m", "tdsim"]

SCENARIO = """
name: resume-check
game: {target_radius: 4, sensing_radius: 1, tsr_width: 5, speed_ratio: 0.75}
arrivals: {process: periodic, period: [2, 3]}
defender: {strategy: [earliest_breach, nearest_agent]}
run: {horizon: 150, trials: 12, seed: 99, chunk: 1}
record: [trials, intruders]
"""


def _tables(out: Path) -> dict[str, pd.DataFrame]:
    res = {}
    for t in ("trials", "intruders"):
        df = pd.read_parquet(out / t)
        keys = ["cell", "trial"] + (["intruder"] if t == "intruders" else [])
        df = df.drop(columns=[c for c in ("wall_seconds",) if c in df]).sort_values(keys)
        res[t] = df.reset_index(drop=True)
    return res


def _run(scn: Path, out: Path, workers: int) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [*TDSIM, "run", str(scn), "--out", str(out), "--workers", str(workers), "--no-progress"],
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGINT])
def test_kill_and_resume_gives_identical_tables(tmp_path: Path, sig: signal.Signals) -> None:
    scn = tmp_path / "s.yaml"
    scn.write_text(SCENARIO)
    ref = tmp_path / "ref"
    r = _run(scn, ref, 2)
    assert r.returncode == 0, r.stderr
    want = _tables(ref)
    assert len(want["trials"]) == 4 * 12

    out = tmp_path / "killed"
    proc = subprocess.Popen(
        [*TDSIM, "run", str(scn), "--out", str(out), "--workers", "2", "--no-progress"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        start_new_session=True,
    )
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        if (out / "trials").is_dir() and any((out / "trials").glob("*.parquet")):
            break
        time.sleep(0.005)
    assert proc.poll() is None, "the run ended before its first chunk was seen"
    os.killpg(proc.pid, sig)  # the whole process group: driver and workers
    _, err = proc.communicate(timeout=60)
    if sig == signal.SIGINT:
        assert proc.returncode == 130
        assert b"rerun the same command to resume" in err
    complete = len(list((out / "_tdsim_chunks").glob("*.json")))
    assert complete < 48, "the kill came after the run had finished"

    r = _run(scn, out, 1)  # resume with another worker count
    assert r.returncode == 0, r.stderr
    assert f"ran {48 - complete} trial(s)" in r.stdout, r.stdout
    got = _tables(out)
    for t in want:
        pd.testing.assert_frame_equal(got[t], want[t])
    # no stray temporary files are visible to readers, and none are left over from this run
    assert not [p for p in (out / "trials").iterdir() if p.name.startswith(".") and p.suffix == ".parquet"]
