"""Through the command line: two runs into one folder, the driver killed alone, signals,
unwritable output, `tdsim verify`. Every failure is an `error:` line and a non-zero exit."""

from __future__ import annotations

import errno
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest

TDSIM = [sys.executable, "-m", "tdsim"]

SLOW = """\
name: slow
arrivals: {process: periodic, period: 1}
defender: {strategy: earliest_breach}
run: {horizon: 400, trials: 16, seed: 3, chunk: 1}
record: [trials]
"""
QUICK = """\
name: quick
arrivals: {process: periodic, period: [2, 3]}
defender: {strategy: [earliest_breach, nearest_agent]}
run: {horizon: 40, trials: 2, seed: 1, chunk: 1}
record: [trials, intruders]
"""


def tdsim(*args: str | Path, timeout: float = 300) -> subprocess.CompletedProcess[str]:
    return subprocess.run([*TDSIM, *map(str, args)], capture_output=True, text=True, timeout=timeout, check=False)


def cli(*args: str | Path) -> Any:
    """The command line in this process (a subprocess costs seconds of imports)."""
    from typer.testing import CliRunner

    from tdsim.cli import app

    return CliRunner().invoke(app, [str(a) for a in args])


def _start(scn: Path, out: Path, workers: int = 2) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [*TDSIM, "run", str(scn), "--out", str(out), "--workers", str(workers), "--no-progress"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def _wait_for_first_chunk(proc: subprocess.Popen[str], out: Path) -> None:
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        if (out / "trials").is_dir() and any((out / "trials").glob("*.parquet")):
            return
        time.sleep(0.005)
    raise AssertionError(f"no chunk appeared (run ended with {proc.poll()})")


def _children(pid: int) -> list[int]:
    kids = []
    for task in Path(f"/proc/{pid}/task").iterdir():
        text = (task / "children").read_text().split()
        kids.extend(int(k) for k in text)
    return kids


def _alive(pid: int) -> bool:
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except FileNotFoundError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] != "Z"  # a zombie has ended


@pytest.fixture
def slow(tmp_path: Path) -> Path:
    scn = tmp_path / "slow.yaml"
    scn.write_text(SLOW)
    return scn


def test_a_second_run_into_a_busy_folder_fails_at_once_naming_the_holder(tmp_path: Path) -> None:
    from tdsim.io.integrity import FolderLock

    scn = tmp_path / "q.yaml"
    scn.write_text(QUICK)
    out = tmp_path / "out"
    assert cli("run", scn, "--out", out, "--workers", "1", "--no-progress").exit_code == 0
    in_progress = out / "trials" / ".somebody-writing.parquet.123.tmp"
    in_progress.write_text("a write in progress")
    before = sorted(p.name for p in (out / "trials").iterdir())
    with FolderLock(out):  # this test process is "the first run"
        for extra in ([], ["--overwrite"]):
            t0 = time.monotonic()
            r = cli("run", scn, "--out", out, "--workers", "1", "--no-progress", *extra)
            assert r.exit_code == 1
            assert f"error: output folder {str(out)!r} is in use by another tdsim run (pid {os.getpid()})" in r.stderr
            assert time.monotonic() - t0 < 10
        r = cli("verify", out)
        assert f"note: a tdsim run (pid {os.getpid()}) is writing this folder now" in r.stdout
    assert sorted(p.name for p in (out / "trials").iterdir()) == before and in_progress.exists()
    r = cli("verify", out)
    assert r.exit_code == 0 and "8 of 8 task(s) complete and intact" in r.stdout, r.stdout + r.stderr


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM])
def test_killing_only_the_driver_ends_its_workers(slow: Path, tmp_path: Path, sig: signal.Signals) -> None:
    out = tmp_path / "out"
    proc = _start(slow, out)
    _wait_for_first_chunk(proc, out)
    workers = _children(proc.pid)
    assert workers, "the pool has no worker processes"
    os.kill(proc.pid, sig)  # the driver alone, not its process group
    _, err = proc.communicate(timeout=60)
    if sig == signal.SIGTERM:
        assert proc.returncode == 143
        assert "error: interrupted by SIGTERM" in err and "rerun the same command to resume" in err
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline and any(_alive(w) for w in workers):
        time.sleep(0.05)
    assert not [w for w in workers if _alive(w)], "pool workers outlived their driver"


def test_output_path_that_is_a_file(tmp_path: Path) -> None:
    scn = tmp_path / "q.yaml"
    scn.write_text(QUICK)
    (tmp_path / "afile").write_text("x")
    r = cli("run", scn, "--out", tmp_path / "afile", "--workers", "1", "--no-progress")
    assert r.exit_code == 1 and isinstance(r.exception, SystemExit)
    assert "is a file, not a folder" in r.stderr and r.stderr.startswith("error:")
    r = cli("run", scn, "--out", tmp_path / "afile" / "below", "--workers", "1", "--no-progress")
    assert r.exit_code == 1 and "error: cannot write to output folder" in r.stderr


def test_read_only_output_is_an_error_line(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # as root, permissions do not stop writes: make the Parquet writer fail the way a read-only mount does
    from typer.testing import CliRunner

    from tdsim.cli import app
    from tdsim.io import records

    def refuse(*args: object, **kwargs: object) -> None:
        raise OSError(errno.EROFS, "Read-only file system")

    monkeypatch.setattr(records.pq, "write_table", refuse)
    scn = tmp_path / "q.yaml"
    scn.write_text(QUICK)
    r = CliRunner().invoke(app, ["run", str(scn), "--out", str(tmp_path / "out"), "--workers", "1", "--no-progress"])
    assert r.exit_code == 1
    assert "error: task" in r.stderr and "Read-only file system" in r.stderr and "rerun to resume" in r.stderr


def test_unreachable_dask_scheduler(tmp_path: Path) -> None:
    pytest.importorskip("dask.distributed")
    scn = tmp_path / "q.yaml"
    scn.write_text(QUICK)
    args = ["--executor", "dask", "--scheduler", "tcp://127.0.0.1:9", "--no-progress"]
    r = cli("run", scn, "--out", tmp_path / "out", *args)
    assert r.exit_code == 1 and isinstance(r.exception, SystemExit)
    assert "error: cannot reach the Dask scheduler at 'tcp://127.0.0.1:9'" in r.stderr


def test_verify_command(tmp_path: Path) -> None:
    scn = tmp_path / "q.yaml"
    scn.write_text(QUICK)
    out = tmp_path / "out"
    assert cli("run", scn, "--out", out, "--workers", "1", "--no-progress").exit_code == 0
    r = cli("verify", out)
    assert r.exit_code == 0 and "8 of 8 task(s) complete and intact" in r.stdout
    victim = sorted((out / "intruders").glob("*.parquet"))[0]
    victim.write_bytes(victim.read_bytes()[:100])
    r = cli("verify", out)
    assert r.exit_code == 1
    assert f"problem: intruders/{victim.name}: 100 bytes" in r.stdout
    assert "error:" in r.stderr and "rerun the same `tdsim run`" in r.stderr
    r = cli("verify", tmp_path)
    assert r.exit_code == 1 and "error:" in r.stderr and "not a tdsim results folder" in r.stderr
    # a rerun repairs the damaged task and says so
    r = cli("run", scn, "--out", out, "--workers", "1", "--no-progress")
    assert r.exit_code == 0 and f"intruders/{victim.name}" in r.stderr and "re-running" in r.stderr
    assert "ran 1 trial(s)" in r.stdout
