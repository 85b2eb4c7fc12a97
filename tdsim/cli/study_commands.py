"""The study commands of the command line: `tdsim paper`, `study`, `teams`, `teams-report`,
`teams-breaches`, `rollout-grid` and `teams-intersect` (registered on `tdsim.cli.app`)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Any

import typer

from tdsim.cli.base import _check_workers, _fail, _interruptible, _load, app

VerboseOption = Annotated[bool, typer.Option("--verbose", help="also print every run's per-cell table")]
ProgressOption = Annotated[
    bool | None, typer.Option("--progress/--no-progress", help="progress bars (default: on a terminal)")
]


@app.command()
def paper(
    out: Annotated[Path, typer.Option(help="output folder")] = Path("results/paper"),
    quick: Annotated[bool, typer.Option(help="reduced trials and horizon for a check in minutes")] = False,
    workers: Annotated[int | None, typer.Option(help="worker processes (default: all cores)")] = None,
    allow_code_change: Annotated[
        bool, typer.Option("--allow-code-change", help="resume folders written by other code (other tdsim or plug-in)")
    ] = False,
    stage: Annotated[
        list[str] | None,
        typer.Option(
            "--stage",
            help="run only this stage and print its tables (repeatable): sequential-fig5, sequential-maps, "
            "capture-time-fig5, breach-run, omega-cap",
        ),
    ] = None,
    stage_size: Annotated[
        list[str] | None,
        typer.Option(
            "--stage-size",
            help="with --stage: KEY=VALUE replacing a size of the stage (repeatable), e.g. trials=20, horizon=2000",
        ),
    ] = None,
    verbose: VerboseOption = False,
    progress: ProgressOption = None,
) -> None:
    """Regenerate every table and figure of the paper's section VI (resumes an interrupted run)."""
    if stage_size and not stage:
        _fail("--stage-size: give the stage too (--stage NAME)")
    if stage:
        from tdsim.studies.paper_stages import RUNNERS, run_stages

        unknown = [s for s in stage if s not in RUNNERS]
        if unknown:
            _fail(f"--stage {unknown[0]!r}: unknown; stages: {', '.join(RUNNERS)}")
        size: dict[str, float] = {}
        for item in stage_size or []:
            key, sep, value = item.partition("=")
            try:
                number = float(value)
            except ValueError:
                number = math.nan
            if not sep or not key or not (math.isfinite(number) and number > 0):
                _fail(f"--stage-size={item!r}: give KEY=VALUE with a finite value > 0, e.g. trials=20")
            size[key.strip()] = number
        try:
            with _interruptible(out):
                tables = run_stages(out, stage, quick=quick, size=size)
        except ValueError as exc:
            _fail(str(exc))
        typer.echo(tables, nl=False)
        return
    from tdsim.studies.paper import reproduce

    _check_workers(workers)
    with _interruptible(out):
        reproduce(
            out, quick=quick, workers=workers, allow_code_change=allow_code_change, verbose=verbose, progress=progress
        )


@app.command()
def study(
    out: Annotated[Path, typer.Option(help="output folder")] = Path("results/study"),
    quick: Annotated[bool, typer.Option(help="reduced trials, horizons and searches for a check in minutes")] = False,
    size: Annotated[
        str | None, typer.Option(help="quick, medium or full (default: full, or quick with --quick)")
    ] = None,
    workers: Annotated[int | None, typer.Option(help="worker processes (default: all cores)")] = None,
    allow_code_change: Annotated[
        bool, typer.Option("--allow-code-change", help="resume folders written by other code (other tdsim or plug-in)")
    ] = False,
    verbose: Annotated[bool, typer.Option("--verbose", help="also print a line per task and per instance")] = False,
    progress: ProgressOption = None,
) -> None:
    """Better policies and yardsticks; writes OUT/STUDY.md (resumes an interrupted run)."""
    from tdsim.studies.study import SIZES, run_study

    _check_workers(workers)
    if size is not None and size not in SIZES:
        raise typer.BadParameter(f"--size {size!r}: give one of {', '.join(SIZES)}")
    if size is not None and quick and size != "quick":
        raise typer.BadParameter(f"--quick and --size {size!r} disagree: give one of them")
    from tdsim.studies.study_rows import StrategyFactory, learned_factory

    # the linear policy trained in the environment
    learned: dict[str, StrategyFactory] = {"learned": learned_factory}
    with _interruptible(out):
        path = run_study(
            out,
            quick=quick,
            workers=workers,
            allow_code_change=allow_code_change,
            size=size,
            policies=learned,
            verbose=verbose,
            progress=progress,
        )
    typer.echo(str(path))


@app.command()
def teams(
    out: Annotated[Path, typer.Option(help="output folder")] = Path("results/teams"),
    quick: Annotated[bool, typer.Option(help="reduced trials and horizons for a check in minutes")] = False,
    workers: Annotated[int | None, typer.Option(help="worker processes (default: all cores)")] = None,
    allow_code_change: Annotated[
        bool, typer.Option("--allow-code-change", help="resume folders written by other code (other tdsim or plug-in)")
    ] = False,
    verbose: VerboseOption = False,
    progress: ProgressOption = None,
) -> None:
    """The team study (team sizes x assignment x T, worst-case arrivals with and without luring
    intruders, fast-intruder shares), then its report OUT/TEAMS.md and figures (resumes an
    interrupted run)."""
    from tdsim.studies.teams import run_teams

    _check_workers(workers)
    with _interruptible(out):
        path = run_teams(
            out, quick=quick, workers=workers, allow_code_change=allow_code_change, verbose=verbose, progress=progress
        )
    typer.echo(str(path))


@app.command("teams-report")
def teams_report(
    results: Annotated[Path, typer.Argument(help="a `tdsim teams` output folder, or one team run's folder")],
) -> None:
    """Write OUT/TEAMS.md and OUT/figures/team_*.png|pdf from the tables of a team study (runs nothing)."""
    from tdsim.studies.teams import write_teams_report

    try:
        path = write_teams_report(results)
    except (FileNotFoundError, ValueError) as exc:
        _fail(str(exc))
    typer.echo(str(path))


@app.command("teams-breaches")
def teams_breaches(
    results: Annotated[Path | None, typer.Argument(help="a `tdsim teams` folder (its team-periodic run)")] = None,
    run: Annotated[Path | None, typer.Option(help="a team run's folder instead of RESULTS/team-periodic")] = None,
    scenario: Annotated[Path | None, typer.Option(help="the run's scenario (default: team-periodic.yaml)")] = None,
    trials: Annotated[int | None, typer.Option(help="the run's trials, if not the scenario file's")] = None,
    horizon: Annotated[float | None, typer.Option(help="the run's horizon, if not the scenario file's")] = None,
    radial: Annotated[bool, typer.Option(help="the run's idle rule is the radial run (team.idle: guaranteed)")] = False,
) -> None:
    """Why covered teams still lose intruders: replay each breach of a cell the ring argument covers and
    name the defender whose contact started its breach run and the one that planned to engage it."""
    from tdsim.studies.team_breaches import SCENARIO, breach_summary, classify

    if run is None and results is None:
        _fail("give a `tdsim teams` folder or --run DIR")
    folder = run if run is not None else results / "team-periodic"  # type: ignore[operator]
    if not (folder / "trials").is_dir():
        _fail(f"{str(folder)!r}: not a tdsim results folder (no trials table)")
    try:
        table = classify(folder, trials, horizon, scenario or SCENARIO, radial)
    except (RuntimeError, ValueError) as exc:
        _fail(str(exc), 1)
    typer.echo(breach_summary(table), nl=False)


def _numbers(option: str, text: str, kind: type = float) -> tuple[Any, ...]:
    """A comma-separated list of numbers of an option, or a one-line failure naming it."""
    try:
        return tuple(kind(x) for x in text.split(","))
    except ValueError:
        _fail(f"{option}={text!r}: give comma-separated numbers, e.g. {'4,16' if kind is int else '10,20'}")
        raise  # unreachable: _fail exits


GRID_OPTIONS = {
    "samples": "--samples",
    "lookaheads": "--lookahead",
    "ends": "--end",
    "warnings": "--warning",
    "told": "--told",
}
"""The `GridSize` field each rollout-grid option fills (its errors name the field)."""


def _grid_failure(message: str) -> str:
    """A `GridSize` error as the command's user typed it: the option's name for the field's."""
    field, sep, rest = message.partition("=")
    return f"{GRID_OPTIONS[field]}={rest}" if sep and field in GRID_OPTIONS else message


@app.command("rollout-grid")
def rollout_grid(
    period: Annotated[str, typer.Option(help="comma-separated periods T of the paper's game")] = "2",
    trials: Annotated[int, typer.Option(help="trials per row (the same trials for every row)")] = 4,
    horizon: Annotated[float, typer.Option(help="game duration")] = 300.0,
    samples: Annotated[str, typer.Option(help="comma-separated sample counts M")] = "4,16",
    lookahead: Annotated[str, typer.Option(help="comma-separated windows H")] = "10,20",
    end: Annotated[str, typer.Option(help="comma-separated window ends: fates, lost, captures")] = "fates",
    warning: Annotated[str, typer.Option(help="comma-separated warning times, multiples of T (0: none)")] = "0",
    told: Annotated[
        str, typer.Option(help="comma-separated multiples of T: rollout also told the true arrivals that far ahead")
    ] = "",
    quick: Annotated[
        bool, typer.Option(help="a sweep of seconds (what the tests run); the options are ignored")
    ] = False,
    full: Annotated[bool, typer.Option(help="the full sweep (make rollout-grid); the options are ignored")] = False,
) -> None:
    """Rollout against its samples M, window H and window end: capture fraction, the paired
    difference to Earliest Breach on the same trials (95% interval), the milliseconds per decision,
    and where the interval lies above 0."""
    from tdsim.studies.rollout_grid import FULL, QUICK, GridSize, grid_markdown, sweep

    if quick and full:
        _fail("--quick and --full: give one of them")
    if quick or full:
        size = QUICK if quick else FULL
    else:
        if trials < 1:
            _fail(f"--trials={trials}: must be >= 1")
        periods = _numbers("--period", period)
        if any(not (math.isfinite(t) and t > 0) for t in periods) or not (math.isfinite(horizon) and horizon > 0):
            _fail(f"--period={period} --horizon={horizon:g}: both must be finite and > 0")
        try:
            size = GridSize(
                periods,
                trials,
                horizon,
                _numbers("--samples", samples, int),
                _numbers("--lookahead", lookahead),
                tuple(e.strip() for e in end.split(",")),
                _numbers("--warning", warning),
                _numbers("--told", told) if told else (),
            )
        except ValueError as exc:
            _fail(_grid_failure(str(exc)))
    try:
        table = sweep(size, skip_unsupported=quick or full)
    except ValueError as exc:
        _fail(str(exc))
    typer.echo(grid_markdown(table, size.trials, size.horizon), nl=False)


@app.command("teams-intersect")
def teams_intersect(
    trials: Annotated[int, typer.Option(help="trials per cell (each played under both contact rules)")] = 4,
    horizon: Annotated[float, typer.Option(help="game duration")] = 300.0,
    periods: Annotated[str, typer.Option(help="comma-separated periods T of the scenario's cells")] = "1,2,4,8",
    scenario: Annotated[Path | None, typer.Option(help="a team scenario (default: team-periodic.yaml)")] = None,
) -> None:
    """How often `contact: intersect` changes a fate: each team cell played under the pair rule and the
    intersection of discs, paired by trial, with the contacts the intersection decided."""
    from tdsim.io.scenario import ScenarioError
    from tdsim.studies.intersect_fates import SCENARIO, fates_text, intersect_fates

    if trials < 1:
        _fail(f"--trials={trials}: must be >= 1")
    try:
        chosen = tuple(float(x) for x in periods.split(","))
    except ValueError:
        _fail(f"--periods={periods!r}: give comma-separated numbers, e.g. 1,2,4,8")
    path = scenario or SCENARIO
    try:
        table = intersect_fates(trials, horizon, chosen, path)
        seed = _load(path).scenario.run.seed
    except ScenarioError as exc:
        _fail(str(exc))
    typer.echo(fates_text(table, path, trials, horizon, seed), nl=False)
