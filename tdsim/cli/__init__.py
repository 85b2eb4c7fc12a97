"""Command line: ``tdsim run | validate | verify | bound | plot | paper | study | teams | teams-report |
teams-breaches | teams-intersect | rollout-grid | replay | animate``.

Every failure ends with one ``error:`` line on stderr saying what failed and what to do, and
a non-zero exit: 2 for bad input, 1 for a failed run or check, 130 (SIGINT) or 143 (SIGTERM)
when interrupted, with how to resume.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

if TYPE_CHECKING:
    from tdsim.model.params import GameParams

from tdsim.cli.base import _fail, _load, app


@app.command()
def validate(
    scenario: Annotated[Path, typer.Argument(help="scenario YAML file")],
    trust_code: Annotated[
        bool,
        typer.Option(
            "--trust-code",
            help="import dotted-path plug-ins (strategies, capture points) to check them: runs their code",
        ),
    ] = False,
    show: Annotated[
        bool, typer.Option("--show", help="print every cell with every resolved value, defaults included")
    ] = False,
) -> None:
    """Check a scenario file without running it (plug-ins are listed, not imported,
    unless --trust-code)."""
    plan = _load(scenario, trust_code=trust_code)
    sc = plan.scenario
    if show:
        import yaml

        from tdsim.io.scenario import cell_settings

        for cell in plan.cells:
            typer.echo(f"# cell {cell.index} of {len(plan.cells)}, key {cell.key}")
            typer.echo(yaml.safe_dump(cell_settings(plan, cell), sort_keys=False, default_flow_style=None, width=120))
    typer.echo(
        f"{scenario}: ok: scenario {sc.name!r}, {len(plan.cells)} cell(s) x {sc.run.trials} trial(s), "
        f"horizon {sc.run.horizon:g}, records {', '.join(sc.record)}"
    )
    if plan.plugins:
        how = (
            "imported and checked"
            if trust_code
            else "NOT imported (their code runs at `tdsim run`: read them first, or pass --trust-code to check them)"
        )
        typer.echo(f"plug-ins (strategies, capture points) {how}: {', '.join(plan.plugins)}")


def _repair(out: Path) -> None:
    """`tdsim verify --repair`: rebuild a missing or damaged manifest from the recorded scenario."""
    from tdsim.io.repair import folder_scenario
    from tdsim.io.runner import RunError, repair_folder
    from tdsim.io.scenario import ScenarioError, parse_scenario

    recorded = folder_scenario(out)
    if recorded is None:
        _fail(
            f"{out}: no intact chunk file records the scenario, so the manifest cannot be rebuilt from the folder; "
            f"rerun `tdsim run SCENARIO --out {out}` with the scenario file",
            1,
        )
        return
    try:
        plan = parse_scenario(recorded[0], source=f"{out} (the scenario its files record)", trust_code=False)
        notes = repair_folder(plan, out)
    except (ScenarioError, RunError) as exc:
        _fail(str(exc), 1)
        return
    for note in notes:
        typer.echo(f"repaired: {note}")
    if not notes:
        typer.echo("nothing to repair: the manifest agrees with the scenario and the chunk records")


@app.command()
def verify(
    out: Annotated[Path, typer.Argument(help="a run's output folder")],
    repair: Annotated[
        bool,
        typer.Option(
            "--repair",
            help="rebuild a missing or damaged manifest from the scenario the chunk files record and the chunk "
            "records (runs no trial: the next `tdsim run` re-runs damaged tasks)",
        ),
    ] = False,
) -> None:
    """Check a results folder against its manifest and chunk hashes, without running anything."""
    import time

    from tdsim.io.integrity import CHUNKS, IntegrityError, verify_folder

    if repair:
        _repair(out)
    t0 = time.perf_counter()
    try:
        res = verify_folder(out)
    except IntegrityError as exc:
        if (out / CHUNKS).is_dir():
            _fail(f"{exc}; `tdsim verify --repair {out}` rebuilds it from the scenario and the chunk records", 1)
        _fail(f"{exc}; nothing to verify", 1)
    except OSError as exc:
        _fail(f"{str(out)!r}: cannot be read ({exc})", 1)
    seconds = time.perf_counter() - t0
    for note in res.notes:
        typer.echo(f"note: {note}")
    for p in res.problems:
        typer.echo(f"problem: {p}")
    typer.echo(
        f"{out}: {res.complete} of {res.tasks} task(s) complete and intact, {len(res.incomplete)} not yet run, "
        f"{len(res.problems)} problem(s); {res.bytes_hashed / 1e6:.1f} MB hashed in {seconds:.2f} s"
    )
    if res.problems:
        _fail(
            f"{out}: {len(res.problems)} file(s) disagree with the manifest; "
            "rerun the same `tdsim run` to re-run the damaged tasks",
            1,
        )
    if res.incomplete:
        typer.echo("incomplete: rerun the same `tdsim run` to finish it")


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
    overwrite: Annotated[
        bool, typer.Option(help="discard the results tdsim recorded in the output folder (nothing else)")
    ] = False,
    allow_code_change: Annotated[
        bool, typer.Option("--allow-code-change", help="resume a folder written by other code (other tdsim or plug-in)")
    ] = False,
    progress: Annotated[
        bool | None, typer.Option("--progress/--no-progress", help="progress bar (default: on a terminal)")
    ] = None,
) -> None:
    """Run a scenario and print a per-strategy summary."""
    from tdsim.analysis.summaries import cell_summary, format_summary, load
    from tdsim.io.integrity import IntegrityError
    from tdsim.io.runner import RunError, RunInterrupted, execute

    if workers is not None and workers < 1:
        _fail(f"--workers={workers}: must be >= 1")
    if executor not in ("process", "dask"):
        _fail(f"--executor={executor!r}: must be 'process' or 'dask'")
    plan = _load(scenario, trials, horizon, seed)
    sc = plan.scenario
    dest = out if out is not None else Path("results") / sc.name
    resume = f"completed chunks in {dest}/ are kept: rerun the same command to resume"
    try:
        stats = execute(
            plan,
            dest,
            workers=workers,
            executor=executor,
            scheduler=scheduler,
            overwrite=overwrite,
            progress=progress,
            allow_code_change=allow_code_change,
        )
        trials_df = load(dest, "trials")
    except RunInterrupted as exc:
        _fail(f"interrupted by {exc}; {resume}", 128 + exc.signum)
    except KeyboardInterrupt:
        _fail(f"interrupted; {resume}", 130)
    except (RunError, IntegrityError) as exc:
        _fail(str(exc), 1)
    except OSError as exc:
        _fail(f"{exc}; {resume} once the cause is fixed", 1)
    typer.echo(
        f"scenario {sc.name!r}: {len(plan.cells)} cell(s) x {sc.run.trials} trial(s), "
        f"horizon {sc.run.horizon:g}, seed {sc.run.seed}"
    )
    compiled = (
        f", after {stats['compile_seconds']:.1f} s compiling the solver kernels"
        if stats.get("compile_seconds", 0.0) >= 0.5
        else ""
    )
    typer.echo(
        f"ran {stats['trials_run']} trial(s) in {stats['wall_seconds']:.2f} s "
        f"({stats['trials_skipped']} already complete{compiled}); results in {dest}/"
    )
    typer.echo(format_summary(cell_summary(trials_df)))


MIN_BOUND_PERIOD = 0.01
"""Smallest period `tdsim bound` evaluates: the bound's sums grow as 1/T (T = 0.01 takes ~1 s)."""

MAX_BOUND_PERIODS = 1000


def _periods(text: str) -> list[float]:
    """``--periods``: a comma list of numbers, or a range a:b of integers a <= b."""
    how = "give a comma list of numbers (1,2.5,5) or a range of integers (1:15)"
    try:
        if ":" in text:
            a, b = (float(x) for x in text.split(":"))
            if not (a.is_integer() and b.is_integer()) or a > b:
                _fail(f"--periods={text!r}: a range a:b needs integers a <= b; {how}")
            if b - a + 1 > MAX_BOUND_PERIODS:
                _fail(f"--periods={text!r}: more than {MAX_BOUND_PERIODS} periods")
            ts = [float(t) for t in range(int(a), int(b) + 1)]
        else:
            ts = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        _fail(f"--periods={text!r}: {how}")
    if not ts:
        _fail(f"--periods={text!r}: no period given; {how}")
    if len(ts) > MAX_BOUND_PERIODS:
        _fail(f"--periods={text!r}: more than {MAX_BOUND_PERIODS} periods")
    for t in ts:
        if not math.isfinite(t) or t < MIN_BOUND_PERIOD:
            _fail(f"--periods={text!r}: period {t!r}: every period must be a finite number >= {MIN_BOUND_PERIOD}")
    return ts


def _sequential_bound(params: GameParams, counts: str) -> None:
    """`tdsim bound --process sequential`: the two-state chain's closed forms (tdsim.model.sequential)."""
    import pandas as pd

    from tdsim.model import sequential as seq

    try:
        ns = [int(x) for x in counts.split(",") if x.strip()]
    except ValueError:
        _fail(f"--counts={counts!r}: give a comma list of integers >= 1 (5,20,50,200)")
    if not ns or min(ns) < 1:
        _fail(f"--counts={counts!r}: give a comma list of integers >= 1 (5,20,50,200)")
    a = seq.sequential_assumption(params)
    rows = seq.sequential_table(params, [*ns, math.inf])
    typer.echo(pd.DataFrame(rows, columns=list(seq.SEQUENTIAL_COLUMNS)).to_string(index=False))
    if not a["holds"]:
        typer.echo(f"warning: the two-state chain does not describe this game ({a}); see tdsim.model.sequential")


@app.command()
def warm() -> None:
    """Compile the solver kernels now (once per machine and tdsim version), so that the first run starts at once."""
    from tdsim.io.runner import RunInterrupted, signals_interrupt, warm_kernels
    from tdsim.model import jit

    if not jit.compiled_enabled():
        typer.echo(f"{jit.ENV_VAR}=python: the pure-Python solver runs, nothing to compile")
        return
    try:
        with signals_interrupt():
            seconds = warm_kernels()
    except RunInterrupted as exc:
        _fail(f"interrupted by {exc}; run `tdsim warm` again to finish compiling", 128 + exc.signum)
    where = jit.CACHE_DIRECTORY or "no cache folder: every run compiles again"
    done = f"compiled in {seconds:.1f} s" if seconds else "already compiled"
    typer.echo(f"solver kernels {done} ({where})")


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
    process: Annotated[
        str, typer.Option(help="periodic (Lemmas 1-2, per period) or sequential (eq. 13 per count, eq. 14)")
    ] = "periodic",
    counts: Annotated[str, typer.Option(help="sequential: comma list of intruder counts N")] = "5,20,50,200",
) -> None:
    """Periodic: the Lemma 1/2 lower bound per period. Sequential: p*, eq. 13 per count N and eq. 14."""
    from tdsim.model.bounds import bound_table
    from tdsim.model.params import GameParams, ParameterError

    for flag, v in (
        ("--target-radius", target_radius),
        ("--sensing-radius", sensing_radius),
        ("--tsr-width", tsr_width),
        ("--speed-ratio", speed_ratio),
    ):
        if not math.isfinite(v):
            _fail(f"{flag}={v!r}: must be a finite number")
    try:
        params = GameParams(target_radius, sensing_radius, tsr_width, speed_ratio)
    except ParameterError as exc:
        _fail(str(exc))
    if process == "sequential":
        _sequential_bound(params, counts)
        return
    if process != "periodic":
        _fail(f"--process={process!r}: must be 'periodic' or 'sequential'")
    ts = _periods(periods)
    if reading not in ("full", "literal"):
        _fail(f"--reading={reading!r}: must be 'full' or 'literal'")
    typer.echo(bound_table(params, ts, reading="full" if reading == "full" else "literal").to_string(index=False))


@app.command()
def plot(
    results: Annotated[Path, typer.Argument(help="a run's output folder")],
    out: Annotated[Path | None, typer.Option(help="figure folder (default <results>/figures)")] = None,
    start: Annotated[
        float | None, typer.Option(help="trajectory figures: game time the window opens (default 0)")
    ] = None,
    end: Annotated[
        float | None,
        typer.Option(
            help="trajectory figures: game time the window closes (default: ten arrival periods after "
            "--start, at most the horizon)"
        ),
    ] = None,
) -> None:
    """Draw the figures a run's tables support (PNG and PDF)."""
    from tdsim.io.integrity import IntegrityError
    from tdsim.viz import plot_run
    from tdsim.viz.trajectories import WindowError

    if not (results / "trials").exists():
        _fail(f"{str(results)!r}: not a tdsim results folder (no trials table)")
    try:
        files = plot_run(results, out or results / "figures", start=start, end=end)
    except WindowError as exc:
        _fail(str(exc))
    except IntegrityError as exc:  # damaged, or partial while a run writes it
        _fail(str(exc), 1)
    if (start is not None or end is not None) and not any(f.stem.startswith("fig6_trajectories") for f in files):
        typer.echo(
            "note: --start/--end choose the trajectory figures' window; this run has none "
            "(they need the defender_path and intruders tables in the scenario's record list)",
            err=True,
        )
    for f in files:
        typer.echo(str(f))


# the study commands register themselves on the app here, which keeps the commands' order in --help
from tdsim.cli import study_commands  # noqa: E402, F401

# -- see a game: the replay page and the animation --------------------------------------------


@app.command()
def replay(
    results: Annotated[Path, typer.Argument(help="a run's output folder (with defender_path and intruder_path)")],
    cell: Annotated[str | None, typer.Option(help="cell key or a unique prefix (default: the first cell)")] = None,
    trial: Annotated[int | None, typer.Option(help="trial number (default: the lowest recorded)")] = None,
    output: Annotated[Path, typer.Option("-o", "--output", help="HTML file to write")] = Path("replay.html"),
) -> None:
    """Write one trial as a self-contained HTML page that replays it exactly in the browser."""
    from tdsim.analysis.positions import PathsError
    from tdsim.io.integrity import IntegrityError
    from tdsim.viz.replay import write_replay

    try:
        dest = write_replay(results, output, cell, trial)
    except PathsError as exc:
        _fail(str(exc))
    except IntegrityError as exc:
        _fail(str(exc), 1)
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
    from tdsim.io.integrity import IntegrityError
    from tdsim.viz.animate import AnimateError
    from tdsim.viz.animate import animate as write_animation

    try:
        res = write_animation(
            results, output, cell=cell, trial=trial, start=start, end=end, fps=fps, speed=speed, progress=progress
        )
    except (PathsError, AnimateError) as exc:
        _fail(str(exc))
    except IntegrityError as exc:
        _fail(str(exc), 1)
    typer.echo(f"{res['frames']} frames, t = {res['t_first']:g} .. {res['t_last']:g}, written to {res['file']}")


def main() -> None:
    try:
        app(standalone_mode=True)
    except KeyboardInterrupt:  # pragma: no cover - outside a run (a run reports it itself)
        typer.echo("error: interrupted; completed chunks are kept: rerun the same command to resume", err=True)
        sys.exit(130)


if __name__ == "__main__":  # pragma: no cover
    main()
