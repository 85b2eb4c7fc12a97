"""What a user meets in the first hour: `tdsim --version`, a signal to the whole process group (as a
terminal's Ctrl-C sends it) ends every run with the resume message and 130 / 143, compile time never
counted in ``wall_seconds``, ``WORKERS=N`` in every make target that runs work, the LICENSE."""

from __future__ import annotations

import os
import pickle
import re
import shutil
import signal
import subprocess
import sys
import time
import tomllib
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from tdsim.model import jit

ROOT = Path(__file__).resolve().parents[2]
TDSIM = [sys.executable, "-m", "tdsim"]

SLOW = """\
name: slow
arrivals: {process: periodic, period: 1}
defender: {strategy: earliest_breach}
run: {horizon: 400, trials: 16, seed: 3, chunk: 1}
record: [trials]
"""


def test_version_is_the_distributions() -> None:
    from importlib.metadata import version

    from typer.testing import CliRunner

    from tdsim.cli import app

    r = CliRunner().invoke(app, ["--version"])
    assert r.exit_code == 0 and r.stdout == f"tdsim {version('tdsim')}\n"


def test_run_interrupted_is_rebuilt_from_its_arguments() -> None:
    """Pickling (a worker's exception) and SimPy (re-raising a process's exception) rebuild an exception
    as ``type(exc)(*exc.args)``: the signal's number must survive that."""
    from tdsim.io.runner import RunInterrupted

    for sig in (signal.SIGINT, signal.SIGTERM):
        exc = RunInterrupted(sig)
        for again in (pickle.loads(pickle.dumps(exc)), type(exc)(*exc.args)):
            assert isinstance(again, RunInterrupted) and again.signum == sig and str(again) == sig.name


def _started(scn: Path, out: Path, workers: int) -> subprocess.Popen[str]:
    """A run in its own session (process group), as a shell starts a command in a terminal."""
    return subprocess.Popen(
        [*TDSIM, "run", str(scn), "--out", str(out), "--workers", str(workers), "--no-progress"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )


@pytest.mark.skipif(sys.platform == "win32", reason="process groups and POSIX signals")
@pytest.mark.parametrize("workers", [1, 2])
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_signal_to_the_process_group_ends_with_the_resume_message(
    tmp_path: Path, workers: int, sig: signal.Signals
) -> None:
    scn = tmp_path / "slow.yaml"
    scn.write_text(SLOW)
    out = tmp_path / "out"
    proc = _started(scn, out, workers)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:  # mid-run: after the first chunk
        if (out / "trials").is_dir() and any((out / "trials").glob("*.parquet")):
            break
        time.sleep(0.005)
    assert proc.poll() is None, "the run ended before its first chunk was seen"
    os.killpg(proc.pid, sig)  # driver and workers at once, as a terminal does
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 128 + sig, err
    lines = err.strip().splitlines()
    assert lines[-1] == (
        f"error: interrupted by {sig.name}; completed chunks in {out}/ are kept: rerun the same command to resume"
    ), err
    assert "Traceback" not in err and "failed" not in err, err


@pytest.mark.skipif(sys.platform == "win32", reason="process groups and POSIX signals")
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_while_the_kernels_compile(tmp_path: Path, sig: signal.Signals) -> None:
    """The first run's compile (about 25 s) is where a new user presses Ctrl-C: the run ends at once with the
    resume message (a signal inside numba's compiler would leave it broken, with a traceback)."""
    scn = tmp_path / "slow.yaml"
    scn.write_text(SLOW)
    out = tmp_path / "out"
    root = str(ROOT)
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cold-cache")}
    env["PYTHONPATH"] = os.pathsep.join(p for p in (root, os.environ.get("PYTHONPATH")) if p)
    proc = subprocess.Popen(
        [*TDSIM, "run", str(scn), "--out", str(out), "--workers", "2", "--no-progress"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
        env=env,
    )
    assert proc.stderr is not None
    notice = proc.stderr.readline()
    assert notice.startswith("tdsim: compiling the solver kernels, once per machine"), notice
    time.sleep(1.0)  # well inside the compile
    os.killpg(proc.pid, sig)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 128 + sig, err
    assert err.strip().splitlines()[-1].startswith(f"error: interrupted by {sig.name}; completed chunks in"), err
    assert "Traceback" not in err and "Exception ignored" not in err, err


def test_interrupted_study_commands_end_with_the_resume_message(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    """`paper`, `study` and `teams` answer an interruption as `run` does (typer alone exits 130 silently,
    also for SIGTERM)."""
    from typer.testing import CliRunner

    from tdsim import cli
    from tdsim.io.runner import RunInterrupted
    from tdsim.studies import paper, study, teams

    def interrupted(*args: Any, **kwargs: Any) -> None:
        raise RunInterrupted(signal.SIGTERM)

    monkeypatch.setattr(paper, "reproduce", interrupted)
    monkeypatch.setattr(study, "run_study", interrupted)
    monkeypatch.setattr(teams, "run_teams", interrupted)
    for command in ("paper", "study", "teams"):
        r = CliRunner().invoke(cli.app, [command, "--out", str(tmp_path / command)])
        assert r.exit_code == 143, (command, r.output)
        assert f"error: interrupted by SIGTERM; completed chunks in {tmp_path / command}/ are kept" in r.stderr


class _Clock:
    """A fake ``time`` module for the engine: each reading advances a microsecond; `jump` adds more."""

    def __init__(self) -> None:
        self.now = 0.0

    def perf_counter(self) -> float:
        self.now += 1e-6
        return self.now

    def jump(self, seconds: float) -> None:
        self.now += seconds


def test_compile_time_is_not_charged_to_wall_seconds(monkeypatch: pytest.MonkeyPatch) -> None:
    """A compile of 100 s (a fake warm-up that moves the engine's clock) falls before every trial's clock
    starts: run_trial, lockstep and the driver all build the game (and warm) before timing it."""
    from tdsim.engine import Driver, TrialSpec, game, lockstep, run_lockstep, run_trial
    from tdsim.engine import driver as driver_module
    from tdsim.model.arrivals import PeriodicArrivals
    from tdsim.model.params import PAPER_PARAMS
    from tdsim.strategies import make_strategy

    clock = _Clock()
    for module in (game, lockstep, driver_module):
        monkeypatch.setattr(module, "_time", clock)

    def slow_warm() -> float:
        clock.jump(100.0)
        jit._warm_state["seconds"] = 100.0
        return 100.0

    def spec(strategy: str) -> TrialSpec:
        return TrialSpec(PAPER_PARAMS, PeriodicArrivals(2.0), make_strategy(strategy), 30.0)

    monkeypatch.setattr(jit, "warm", slow_warm)
    runs = {
        "run_trial": lambda: [run_trial(spec("earliest_breach"), np.random.default_rng(1))],
        "lockstep": lambda: run_lockstep(
            [spec("earliest_breach"), spec("nearest_agent")], lambda: np.random.default_rng(1)
        ),
        "driver": lambda: [Driver(spec("earliest_breach"), np.random.default_rng(1)).result()],
    }
    with jit.solver_path(True):
        for how, play in runs.items():
            monkeypatch.setattr(jit, "_warm_state", {"seconds": None})  # as a fresh process
            before = clock.now
            results = play()
            assert clock.now - before > 100.0, f"{how}: the warm-up did not run"
            for res in results:
                assert 0.0 < res.summary["wall_seconds"] < 1.0, (how, res.summary["wall_seconds"])


def test_the_python_path_compiles_nothing(monkeypatch: pytest.MonkeyPatch) -> None:
    calls: list[str] = []
    monkeypatch.setattr(jit, "warm", lambda: calls.append("warm") or 0.0)
    monkeypatch.setattr(jit, "_warm_state", {"seconds": None})
    with jit.solver_path(False):
        jit.warm_if_compiled()
    with jit.solver_path(True):
        jit.warm_if_compiled()
    assert calls == ["warm"]


def test_warm_command(tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from tdsim.cli import app

    r = CliRunner().invoke(app, ["warm"])  # this session's kernels are warm already
    assert r.exit_code == 0 and r.stdout == f"solver kernels already compiled ({jit.CACHE_DIRECTORY})\n", r.stdout


def test_warm_command_says_what_compiling_took(monkeypatch: pytest.MonkeyPatch) -> None:
    from typer.testing import CliRunner

    from tdsim.cli import app
    from tdsim.io import runner

    monkeypatch.setattr(runner, "warm_kernels", lambda: 12.34)
    with jit.solver_path(True):
        r = CliRunner().invoke(app, ["warm"])
    assert r.exit_code == 0 and r.stdout == f"solver kernels compiled in 12.3 s ({jit.CACHE_DIRECTORY})\n", r.stdout
    with jit.solver_path(False):
        r = CliRunner().invoke(app, ["warm"])
    assert r.exit_code == 0 and "nothing to compile" in r.stdout


# -- make ---------------------------------------------------------------------------------


def _make_dry_run(*args: str) -> str:
    """``make -n`` with the venv stamp seen as fresh (nothing is built, nothing runs)."""
    stamp = ["-o", ".venv/.installed", "-o", "venv"]
    res = subprocess.run(
        ["make", "-n", *stamp, *args], cwd=ROOT, capture_output=True, text=True, check=True, timeout=60
    )
    return res.stdout


WORK_TARGETS = ("demo", "paper", "paper-quick", "study", "study-medium", "study-quick", "teams", "teams-quick")


@pytest.mark.skipif(shutil.which("make") is None, reason="no make")
@pytest.mark.parametrize("target", WORK_TARGETS)
def test_make_targets_pass_workers(target: str) -> None:
    text = _make_dry_run(target, "WORKERS=3")
    commands = [line for line in text.splitlines() if re.search(r"tdsim (run|paper|study|teams)\b", line)]
    assert commands, text
    for line in commands:
        assert "--workers 3" in line, line


@pytest.mark.skipif(shutil.which("make") is None, reason="no make")
def test_make_test_passes_workers_to_pytest() -> None:
    assert "pytest -q -n 3" in _make_dry_run("test", "WORKERS=3")
    assert "pytest -q -n auto" in _make_dry_run("test")


def test_every_command_a_make_target_runs_takes_workers() -> None:
    from typer.testing import CliRunner

    from tdsim.cli import app

    for command in ("run", "paper", "study", "teams"):
        r = CliRunner().invoke(app, [command, "--help"], env={"COLUMNS": "200"})
        assert "--workers" in r.stdout, (command, r.stdout)


@pytest.mark.skipif(shutil.which("make") is None, reason="no make")
def test_make_workers_default_is_every_core_and_demo_warms() -> None:
    """Without WORKERS no --workers is passed: tdsim's default, every core."""
    text = _make_dry_run("demo")
    assert "--workers" not in text, text
    lines = text.splitlines()
    warm = [i for i, line in enumerate(lines) if re.search(r"tdsim warm\b", line)]
    run = [i for i, line in enumerate(lines) if re.search(r"tdsim run\b", line)]
    assert warm and run and warm[0] < run[0], text


@pytest.mark.skipif(shutil.which("make") is None, reason="no make")
def test_make_rejects_a_bad_worker_count() -> None:
    res = subprocess.run(
        ["make", "-n", "-o", ".venv/.installed", "-o", "venv", "demo", "WORKERS=zero"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=False,
        timeout=60,
    )
    assert res.returncode != 0 and "WORKERS=zero: must be a whole number >= 1" in res.stderr, res.stderr


# -- the licence ------------------------------------------------------------------------------


def test_license_file_matches_pyproject() -> None:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert project["license"] == "MIT"
    assert project["license-files"] == ["LICENSE"]
    text = (ROOT / "LICENSE").read_text()
    assert text.startswith("MIT License\n")
    assert "Permission is hereby granted, free of charge" in text and 'THE SOFTWARE IS PROVIDED "AS IS"' in text


# -- quiet by default ---------------------------------------------------------------------------


def test_theta_max_with_one_reachable_sample_warns_nothing() -> None:
    """The bounded search around the one reachable sample has an unreachable end (objective +inf): scipy
    falls back to a golden-section step and used to print a RuntimeWarning; the value is unchanged."""
    import warnings

    from tdsim.model import geometry as geo
    from tdsim.model.params import PAPER_PARAMS

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        got = geo.max_angular_separation(PAPER_PARAMS, 7.428571428571421, 6.63724073638042, 513)
    assert got == 0.08764937870910981  # as before the warning was silenced (a game of the interval hypothesis)


def test_reporter_is_quiet_unless_verbose(capsys: pytest.CaptureFixture[str]) -> None:
    from tdsim.studies.progress import Reporter

    for verbose in (False, True):
        with Reporter("steps", 2, verbose=verbose, progress=False) as report:
            report.start("one")
            report.done("one: done")
            report.detail("a per-cell table")
            report.done()
        err = capsys.readouterr().err
        assert err == ("one: done\na per-cell table\n" if verbose else "one: done\n"), err


def test_a_run_warms_before_its_clock_and_says_what_compiling_cost(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    from typer.testing import CliRunner

    from tdsim.cli import app

    scn = tmp_path / "tiny.yaml"
    scn.write_text(
        "name: tiny\narrivals: {process: periodic, period: 2}\ndefender: {strategy: earliest_breach}\n"
        "run: {horizon: 20, trials: 1, seed: 1}\nrecord: [trials]\n"
    )
    calls: list[str] = []

    def fake_warm() -> float:
        calls.append("warm")
        jit._warm_state.update(seconds=7.0, compiled=1.0)
        return 7.0

    monkeypatch.setattr(jit, "warm", fake_warm)
    monkeypatch.setattr(jit, "_warm_state", {"seconds": None, "compiled": None})
    with jit.solver_path(True):
        args = ["run", str(scn), "--out", str(tmp_path / "out"), "--workers", "1", "--no-progress"]
        r = CliRunner().invoke(app, args)
    assert r.exit_code == 0, r.output
    assert calls == ["warm"]  # once: the games built later find the kernels warm
    assert "(0 already complete, after 7.0 s compiling the solver kernels); results in" in r.stdout, r.stdout


@pytest.mark.parametrize("command", ["paper", "study", "teams"])
def test_study_commands_refuse_a_bad_worker_count(command: str, tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from tdsim.cli import app

    r = CliRunner().invoke(app, [command, "--out", str(tmp_path / "out"), "--workers", "0"])
    assert r.exit_code == 2 and "error: --workers=0: must be >= 1" in r.stderr
    assert not (tmp_path / "out").exists()  # before any work


def test_loading_a_warm_cache_is_not_called_compiling(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from tdsim.cli import app

    scn = tmp_path / "tiny.yaml"
    scn.write_text(
        "name: tiny\narrivals: {process: periodic, period: 2}\ndefender: {strategy: earliest_breach}\n"
        "run: {horizon: 20, trials: 1, seed: 1}\nrecord: [trials]\n"
    )

    def loading_warm() -> float:
        jit._warm_state.update(seconds=0.9, compiled=0.0)
        return 0.9

    monkeypatch.setattr(jit, "warm", loading_warm)
    monkeypatch.setattr(jit, "_warm_state", {"seconds": None, "compiled": None})
    with jit.solver_path(True):
        r = CliRunner().invoke(app, ["run", str(scn), "--out", str(tmp_path / "out"), "--workers", "1"])
    assert r.exit_code == 0 and "(0 already complete); results in" in r.stdout, r.stdout
