"""Command line: ``tdsim run | validate | bound | plot | paper | replay | animate``."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated

import typer

app = typer.Typer(add_completion=False, no_args_is_help=True, help="tdsim: exact event-driven target-defense simulator")


def _fail(msg: str, code: int = 2) -> None:
    typer.echo(f"error: {msg}", err=True)
    raise typer.Exit(code)


def _load(path: Path, trials: int | None = None, horizon: float | None = None, seed: int | None = None):  # type: ignore[no-untyped-def]
    from tdsim.io.scenario import ScenarioError, load_scenario

    try:
        return load_scenario(path, {"run.trials": trials, "run.horizon": horizon, "run.seed": seed})
    except ScenarioError as exc:
        _fail(str(exc))


@app.command()
def validate(scenario: Annotated[Path, typer.Argument(help="scenario YAML file")]) -> None:
    """Check a scenario file without running it."""
    plan = _load(scenario)
    sc = plan.scenario
    typer.echo(
        f"{scenario}: ok: scenario {sc.name!r}, {len(plan.cells)} cell(s) x {sc.run.trials} trial(s), "
        f"horizon {sc.run.horizon:g}, records {', '.join(sc.record)}"
    )


@app.command()
def run(
    scenario: Annotated[Path, typer.Argument(help="scenario YAML file")],
    out: Annotated[Path | None, typer.Option(help="output folder (default results/<name>/)")] = None,
    trials: Annotated[int | None, typer.Option(help="override run.trials")] = None,
    horizon: Annotated[float | None, typer.Option(help="override run.horizon")] = None,
    seed: Annotated[int | None, typer.Option(help="override run.seed")] = None,
    workers: Annotated[int | None, typer.Option(help="worker processes (default: all cores)")] = None,
    executor: Annotated[str, typer.Option(help="'process' (local pool) or 'dask'")] = "process",
    scheduler: Annotated[str | None, typer.Option(help="Dask scheduler address (or DASK_SCHEDULER_ADDRESS)")] = None,
    overwrite: Annotated[bool, typer.Option(help="discard results already in the output folder")] = False,
    progress: Annotated[
        bool | None, typer.Option("--progress/--no-progress", help="progress bar (default: on a terminal)")
    ] = None,
) -> None:
    """Run a scenario and print a per-strategy summary."""
    from tdsim.analysis.summaries import cell_summary, format_summary, load
    from tdsim.io.runner import RunError, execute

    if workers is not None and workers < 1:
        _fail(f"--workers={workers}: must be >= 1")
    if executor not in ("process", "dask"):
        _fail(f"--executor={executor!r}: must be 'process' or 'dask'")
    plan = _load(scenario, trials, horizon, seed)
    sc = plan.scenario
    dest = out if out is not None else Path("results") / sc.name
    try:
        stats = execute(
            plan, dest, workers=workers, executor=executor, scheduler=scheduler, overwrite=overwrite, progress=progress
        )
    except RunError as exc:
        _fail(str(exc))
    trials_df = load(dest, "trials")
    typer.echo(
        f"scenario {sc.name!r}: {len(plan.cells)} cell(s) x {sc.run.trials} trial(s), "
        f"horizon {sc.run.horizon:g}, seed {sc.run.seed}"
    )
    typer.echo(
        f"ran {stats['trials_run']} trial(s) in {stats['wall_seconds']:.2f} s "
        f"({stats['trials_skipped']} already complete); results in {dest}/"
    )
    typer.echo(format_summary(cell_summary(trials_df)))


@app.command()
def bound(
    periods: Annotated[str, typer.Option(help="periods: comma list or a:b range")] = "1:15",
    target_radius: float = 4.0,
    sensing_radius: float = 1.0,
    tsr_width: float = 5.0,
    speed_ratio: float = 0.75,
    reading: Annotated[
        str, typer.Option(help="arc probability: 'full' (theta_max/pi) or 'literal' (phi/(2 pi))")
    ] = "full",
) -> None:
    """Lemma 1/2 lower bound on the Earliest Breach capture fraction, per period."""
    from tdsim.model.bounds import bound_table
    from tdsim.model.params import GameParams, ParameterError

    try:
        params = GameParams(target_radius, sensing_radius, tsr_width, speed_ratio)
    except ParameterError as exc:
        _fail(str(exc))
    try:
        if ":" in periods:
            a, b = (float(x) for x in periods.split(":"))
            ts = [float(t) for t in range(int(a), int(b) + 1)]
        else:
            ts = [float(x) for x in periods.split(",") if x.strip()]
    except ValueError:
        _fail(f"--periods={periods!r}: give a comma list (1,2,5) or an integer range (1:15)")
    if any(t <= 0 for t in ts):
        _fail(f"--periods={periods!r}: every period must be > 0")
    if reading not in ("full", "literal"):
        _fail(f"--reading={reading!r}: must be 'full' or 'literal'")
    typer.echo(bound_table(params, ts, reading="full" if reading == "full" else "literal").to_string(index=False))


@app.command()
def plot(
    results: Annotated[Path, typer.Argument(help="a run's output folder")],
    out: Annotated[Path | None, typer.Option(help="figure folder (default <results>/figures)")] = None,
) -> None:
    """Draw the figures a run's tables support (PNG and PDF)."""
    from tdsim.viz.figures import plot_run

    if not (results / "trials").exists():
        _fail(f"{str(results)!r}: not a tdsim results folder (no trials table)")
    files = plot_run(results, out or results / "figures")
    for f in files:
        typer.echo(str(f))


@app.command()
def paper(
    out: Annotated[Path, typer.Option(help="output folder")] = Path("results/paper"),
    quick: Annotated[bool, typer.Option(help="reduced trials and horizon for a check in minutes")] = False,
    workers: Annotated[int | None, typer.Option(help="worker processes")] = None,
) -> None:
    """Regenerate every table and figure of the paper's section VI."""
    from tdsim.studies.paper import reproduce

    reproduce(out, quick=quick, workers=workers)


# -- see a game: the replay page and the animation (issue 13) --------------------------------------------


@app.command()
def replay(
    results: Annotated[Path, typer.Argument(help="a run's output folder (with defender_path and intruder_path)")],
    cell: Annotated[str | None, typer.Option(help="cell key or a unique prefix (default: the first cell)")] = None,
    trial: Annotated[int | None, typer.Option(help="trial number (default: the lowest recorded)")] = None,
    output: Annotated[Path, typer.Option("-o", "--output", help="HTML file to write")] = Path("replay.html"),
) -> None:
    """Write one trial as a self-contained HTML page that replays it exactly in the browser."""
    from tdsim.analysis.positions import PathsError
    from tdsim.viz.replay import write_replay

    try:
        dest = write_replay(results, output, cell, trial)
    except PathsError as exc:
        _fail(str(exc))
    typer.echo(f"replay written to {dest} (open {dest.resolve().as_uri()}; #t=12.5 opens it at t = 12.5)")


@app.command()
def animate(
    results: Annotated[Path, typer.Argument(help="a run's output folder (with defender_path and intruder_path)")],
    cell: Annotated[str | None, typer.Option(help="cell key or a unique prefix (default: the first cell)")] = None,
    trial: Annotated[int | None, typer.Option(help="trial number (default: the lowest recorded)")] = None,
    start: Annotated[float, typer.Option(help="game time of the first frame")] = 0.0,
    end: Annotated[
        float | None, typer.Option(help="game time of the last frame (default: start + 60 or the horizon)")
    ] = None,
    fps: Annotated[float, typer.Option(help="frames per second of video")] = 10.0,
    speed: Annotated[float, typer.Option(help="game time units per second of video")] = 2.0,
    output: Annotated[
        Path, typer.Option("-o", "--output", help="animation file: .gif (Pillow) or .mp4 (ffmpeg)")
    ] = Path("game.gif"),
    progress: Annotated[
        bool | None, typer.Option("--progress/--no-progress", help="progress bar (default: on a terminal)")
    ] = None,
) -> None:
    """Write an animation of one trial, each frame drawn at its exact instant."""
    from tdsim.analysis.positions import PathsError
    from tdsim.viz.animate import AnimateError
    from tdsim.viz.animate import animate as write_animation

    try:
        res = write_animation(
            results, output, cell=cell, trial=trial, start=start, end=end, fps=fps, speed=speed, progress=progress
        )
    except (PathsError, AnimateError) as exc:
        _fail(str(exc))
    typer.echo(f"{res['frames']} frames, t = {res['t_first']:g} .. {res['t_last']:g}, written to {res['file']}")


def main() -> None:
    try:
        app()
    except KeyboardInterrupt:  # pragma: no cover
        typer.echo("interrupted: completed chunks are kept; rerun the same command to resume", err=True)
        sys.exit(130)


if __name__ == "__main__":  # pragma: no cover
    main()
