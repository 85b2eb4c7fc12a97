"""The command line's app and what every command shares: the ``--version`` option, one-line failures,
interruptions ending with the resume message, the ``--workers`` check and scenario loading."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated

import typer

app = typer.Typer(add_completion=False, no_args_is_help=True, help="tdsim: exact event-driven target-defense simulator")


def _version() -> str:
    """The installed distribution's version (its metadata), or the package's own when it is not installed."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("tdsim")
    except PackageNotFoundError:
        from tdsim import __version__

        return __version__


def _print_version(value: bool) -> None:
    if value:
        typer.echo(f"tdsim {_version()}")
        raise typer.Exit()


@app.callback()
def _options(
    version: Annotated[
        bool, typer.Option("--version", callback=_print_version, is_eager=True, help="print the version and exit")
    ] = False,
) -> None:
    """tdsim: exact event-driven target-defense simulator"""


def _fail(msg: str, code: int = 2) -> None:
    typer.echo(f"error: {msg}", err=True)
    raise typer.Exit(code)


@contextmanager
def _interruptible(out: Path) -> Iterator[None]:
    """SIGINT or SIGTERM anywhere in the block (in a run, between runs, in a worker) ends the command with the
    resume message and exit 128 + the signal's number (130, 143), as `run` does."""
    from tdsim.io.runner import RunInterrupted, signals_interrupt

    resume = f"completed chunks in {out}/ are kept: rerun the same command to resume"
    try:
        with signals_interrupt():
            yield
    except RunInterrupted as exc:
        _fail(f"interrupted by {exc}; {resume}", 128 + exc.signum)
    except KeyboardInterrupt:
        _fail(f"interrupted; {resume}", 130)


def _check_workers(workers: int | None) -> None:
    if workers is not None and workers < 1:
        _fail(f"--workers={workers}: must be >= 1")


def _load(  # type: ignore[no-untyped-def]
    path: Path,
    trials: int | None = None,
    horizon: float | None = None,
    seed: int | None = None,
    trust_code: bool = True,
):
    from tdsim.io.scenario import ScenarioError, load_scenario

    try:
        return load_scenario(
            path, {"run.trials": trials, "run.horizon": horizon, "run.seed": seed}, trust_code=trust_code
        )
    except ScenarioError as exc:
        _fail(str(exc))
