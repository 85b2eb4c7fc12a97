"""Regenerate the paper's numerical section (``tdsim paper``, ``make paper``).

Runs the shipped scenarios (Figs. 4-6, the planner ablation and the replan and interval
hypotheses) into ``OUT/<scenario>/``, then the stages of `tdsim.studies.paper_stages` (the
sequential-arrivals paper's Figs. 5-7, the capture-time and breach-run measurements, the Omega_cap
comparison) into ``OUT/<stage>/``, writes the lower-bound table and draws every figure from
the result tables into ``OUT/figures/`` and the report's tables into ``OUT/tables.md``.
``quick=True`` cuts trials and horizons
for a check in minutes; the full run uses the papers' 100 trials x 1e4.
Interrupted runs resume where they stopped.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import TYPE_CHECKING

from tdsim.studies.progress import Reporter

if TYPE_CHECKING:
    from tdsim.io.scenario import Plan

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"

FULL: dict[str, dict[str, float]] = {
    "paper-robot": {},
    "paper-fig4": {},
    "paper-fig5": {},
    "paper-planner-ablation": {},
    "paper-replan-hypothesis": {},
    "paper-interval-hypothesis": {},
}
QUICK: dict[str, dict[str, float]] = {
    "paper-robot": {},
    "paper-fig4": {"run.trials": 10, "run.horizon": 5000.0},
    "paper-fig5": {"run.trials": 6, "run.horizon": 1500.0},
    "paper-planner-ablation": {"run.trials": 4, "run.horizon": 1000.0},
    "paper-replan-hypothesis": {"run.trials": 3, "run.horizon": 1000.0},
    "paper-interval-hypothesis": {"run.trials": 2, "run.horizon": 500.0},
}


def reproduce(
    out: Path,
    quick: bool = False,
    workers: int | None = None,
    scenarios_dir: Path | None = None,
    overrides: dict[str, dict[str, float]] | None = None,
    allow_code_change: bool = False,
    stages: dict[str, dict[str, float]] | None = None,
    figures: bool = True,
    verbose: bool = False,
    progress: bool | None = None,
) -> dict[str, float]:
    """Run everything; returns the wall time of each step in seconds.

    ``overrides`` replaces the scenario set (name -> dotted overrides, as `FULL`/`QUICK`);
    ``stages`` replaces the stage set (name -> size, as `paper_stages.FULL`/`QUICK`).
    ``figures=False`` skips redrawing the scenarios' and the geometry figures (a stage draws its
    own when it runs).
    Writes per scenario ``OUT/<name>/`` and its ``summary.txt``, then ``bound-*.csv``,
    ``figures/``, ``tables.md`` (`tdsim.analysis.report`) and ``wall_times.txt``.
    Says one line per step on stderr, with a progress bar on a terminal (``progress``: True / False to
    force it); ``verbose`` adds each scenario's per-cell table and every figure file.
    """
    from tdsim.io.scenario import load_scenario
    from tdsim.studies import paper_stages

    src = scenarios_dir or SCENARIOS
    plan_set = overrides if overrides is not None else (QUICK if quick else FULL)
    stage_set = stages if stages is not None else (paper_stages.QUICK if quick else paper_stages.FULL)
    for name in stage_set:
        if name not in paper_stages.RUNNERS:
            raise ValueError(f"stage {name!r}: unknown; stages: {', '.join(paper_stages.RUNNERS)}")
    out.mkdir(parents=True, exist_ok=True)
    times: dict[str, float] = {}
    counts: dict[str, tuple[int, int]] = {}
    plans = {}
    # validate everything before running anything
    for name, over in plan_set.items():
        path = src / f"{name}.yaml"
        plans[name] = load_scenario(path, over)
    from tdsim.io.runner import warm_kernels

    warm_kernels()  # before the bars: the notice of a first compile gets a line of its own
    t_all = time.perf_counter()
    with Reporter("paper", len(plans) + len(stage_set) + 1, verbose, progress) as report:
        _run_everything(out, plans, stage_set, workers, allow_code_change, figures, report, times, counts)
        times["total"] = time.perf_counter() - t_all
        record = _wall_times(out / "wall_times.txt", times, counts)
        (out / "wall_times.txt").write_text(record)
        from tdsim.analysis.report import reproduction_tables

        (out / "tables.md").write_text(reproduction_tables(out) + "\n" + paper_stages.markdown(out))
        report.detail(record.rstrip("\n"))
        report.done(f"tables {out / 'tables.md'}; wall times {out / 'wall_times.txt'} ({times['total']:.0f} s in all)")
    return times


def _run_everything(
    out: Path,
    plans: dict[str, Plan],
    stage_set: dict[str, dict[str, float]],
    workers: int | None,
    allow_code_change: bool,
    figures: bool,
    report: Reporter,
    times: dict[str, float],
    counts: dict[str, tuple[int, int]],
) -> None:
    """The scenarios, the stages, the bound table and the figures (`reproduce`'s steps but the last)."""
    from tdsim.analysis.summaries import cell_summary, format_summary, load
    from tdsim.io.runner import execute
    from tdsim.studies import paper_stages

    for name, plan in plans.items():
        t0 = time.perf_counter()
        report.start(name)
        stats = execute(plan, out / name, workers=workers, allow_code_change=allow_code_change)
        times[name] = time.perf_counter() - t0
        counts[name] = (int(stats["trials_run"]), int(stats["trials_skipped"]))
        summary = format_summary(cell_summary(load(out / name, "trials")))
        (out / name / "summary.txt").write_text(summary + "\n")
        report.done(
            f"{name}: {len(plan.cells)} cell(s) x {plan.scenario.run.trials} trial(s), horizon "
            f"{plan.scenario.run.horizon:g}: {times[name]:.1f} s ({counts[name][0]} trial(s) run, "
            f"{counts[name][1]} resumed); table {out / name / 'summary.txt'}"
        )
        report.detail(summary)
    for name, size in stage_set.items():
        report.start(name)
        secs, played, resumed = paper_stages.run_stage(name, size, out)
        times[name] = secs
        counts[name] = (played, int(resumed))
        detail = ", ".join(f"{k} {v:g}" for k, v in size.items())
        report.done(f"{name} ({detail}): resumed" if resumed else f"{name} ({detail}): {secs:.1f} s")
    report.start("tables and figures")
    t0 = time.perf_counter()
    try:
        from tdsim.model.bounds import bound_table
        from tdsim.model.params import PAPER_PARAMS

        periods = [float(t) for t in range(1, 16)]
        for reading in ("full", "literal"):
            bound_table(PAPER_PARAMS, periods, reading=reading).to_csv(out / f"bound-{reading}.csv", index=False)
    except ImportError:  # pragma: no cover - bounds are part of the package
        report.say("tdsim.model.bounds not available: no bound table")
    if figures:
        drawn = _draw_figures(out, list(plans), report)
        report.say(f"figures: {drawn} file(s) in {out / 'figures'}")
    else:
        report.say("figures not redrawn (figures=False)")
    times["tables_and_figures"] = time.perf_counter() - t0


def _draw_figures(out: Path, scenarios: list[str], report: Reporter) -> int:
    """Every scenario's figures (`viz.plot_run`) and the geometry figures, into ``out/figures``; returns
    how many files were written."""
    try:
        from tdsim.model.params import PAPER_PARAMS
        from tdsim.viz import fig_geometry, plot_run
    except ImportError:  # pragma: no cover
        report.say("tdsim.viz not available: no figures")
        return 0
    figs = out / "figures"
    files = [f for name in scenarios for f in plot_run(out / name, figs / name)]
    files += fig_geometry(PAPER_PARAMS, figs / "geometry")
    for f in files:
        report.detail(f"figure {f}")
    return len(files)


def _wall_times(path: Path, times: dict[str, float], counts: dict[str, tuple[int, int]]) -> str:
    """The wall-time record: one line per step, with the trials it ran and resumed.

    A step that resumed everything keeps its earlier line (the time of the run that did the
    work), so redrawing figures after a complete run does not erase what the run cost;
    ``total`` is kept too when no step ran anything.
    """
    old: dict[str, str] = {}
    if path.exists():
        for line in path.read_text().splitlines():
            if ":" in line:
                old[line.split(":", 1)[0]] = line
    lines = []
    for name, secs in times.items():
        ran, resumed = counts.get(name, (0, 0))
        if name in counts and ran == 0 and name in old:
            lines.append(old[name])
        elif name in counts:
            lines.append(f"{name}: {secs:.1f} s ({ran} trial(s) run, {resumed} resumed)")
        elif name == "total" and not any(r for r, _ in counts.values()) and name in old:
            lines.append(old[name])
        else:
            lines.append(f"{name}: {secs:.1f} s")
    return "".join(line + "\n" for line in lines)
