"""Running a scenario: chunks of trials on an executor, atomic Parquet files, resume.

Work is cut into tasks of ``chunk`` consecutive trials of one cell. Tasks over the
same trials whose cells differ only in a pure strategy (the weights of one period,
say) run together as a batch, in lockstep (`tdsim.engine.run_lockstep`): their
games share every event and solve until their choices differ, and every record
is what the task alone would give. A task
writes one file per recorded table, named from (cell key, trial range) only,
under a hidden name renamed into place; the ``trials`` file is written last, so
its presence marks the task complete. Rerunning skips complete tasks and
rewrites incomplete ones (a rename replaces, never duplicates). Chunk sizes
depend on the scenario only, never on the number of workers, so the same seed
gives the same files whatever the executor.
"""

from __future__ import annotations

import functools
import hashlib
import json
import math
import os
import shutil
import sys
import time
from collections.abc import Callable
from concurrent.futures import Executor, Future, ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from tdsim import __version__
from tdsim.engine import Strategy, TrialSpec, run_lockstep
from tdsim.io.records import TABLES, merge_columns, run_metadata, to_arrow, write_atomic
from tdsim.io.scenario import Cell, Plan
from tdsim.strategies import make_strategy, strategy_weight

MANIFEST = "_tdsim_run.json"
TARGET_ARRIVALS_PER_CHUNK = 50_000


class RunError(RuntimeError):
    """A run cannot start (e.g. its output folder holds a different run)."""


@dataclass(frozen=True)
class Task:
    cell: Cell
    start: int
    stop: int

    @property
    def stem(self) -> str:
        return f"{self.cell.key}-t{self.start:07d}-{self.stop:07d}"


@dataclass(frozen=True)
class Batch:
    """Tasks over the same trials that are run together (in lockstep when there are several)."""

    tasks: tuple[Task, ...]

    @property
    def n_trials(self) -> int:
        return sum(t.stop - t.start for t in self.tasks)


def _cohort(cell: Cell) -> tuple[Any, ...] | None:
    """What a cell shares with the cells it can run in lockstep with (None: runs alone)."""
    if not getattr(make_strategy(cell.strategy, cell.weight), "pure", False):
        return None
    return (cell.params, cell.arrivals, cell.period, cell.options, repr(sorted(cell.labels.items())))


def batches(todo: list[Task], lockstep: bool = True) -> list[Batch]:
    """Group tasks into batches: with ``lockstep``, tasks of one trial range whose cells differ
    only in a pure strategy form one batch; every other task is a batch of its own."""
    if not lockstep:
        return [Batch((t,)) for t in todo]
    groups: dict[tuple[Any, ...], list[Task]] = {}
    out: list[Batch | list[Task]] = []
    for t in todo:
        co = _cohort(t.cell)
        if co is None:
            out.append(Batch((t,)))
            continue
        key = (t.start, t.stop, *co)
        if key not in groups:
            groups[key] = []
            out.append(groups[key])  # keep the order of first appearance
        groups[key].append(t)
    return [b if isinstance(b, Batch) else Batch(tuple(b)) for b in out]


def chunk_size(plan: Plan, cell: Cell) -> int:
    """Trials per task: the scenario's run.chunk, else about 50k arrivals per task."""
    run = plan.scenario.run
    if run.chunk is not None:
        return min(run.chunk, run.trials)
    per_trial = max(1.0, run.horizon / cell.period)
    return max(1, min(run.trials, math.ceil(TARGET_ARRIVALS_PER_CHUNK / per_trial)))


def tasks(plan: Plan) -> list[Task]:
    out: list[Task] = []
    n = plan.scenario.run.trials
    for cell in plan.cells:
        c = chunk_size(plan, cell)
        out.extend(Task(cell, s, min(n, s + c)) for s in range(0, n, c))
    return out


def trial_rng(seed: int, trial: int) -> np.random.Generator:
    """Trial i's stream: the i-th child of SeedSequence(seed) (``spawn_key=(i,)``)."""
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(trial,)))


def cell_spec(cell: Cell, plan_name: str, trial: int, horizon: float, strategy: Strategy | None = None) -> TrialSpec:
    """Trial ``trial`` of a cell as `tdsim run` plays it (play it with ``trial_rng(seed, trial)``).

    ``strategy``: the decider (default: the cell's strategy); the labels name it.
    """
    if strategy is None:
        strategy = make_strategy(cell.strategy, cell.weight)
    labels = {
        "scenario": plan_name,
        "cell": cell.key,
        "strategy": strategy.name,
        "weight": strategy_weight(strategy),
        "period": cell.period,
        "trial": trial,
    }
    return TrialSpec(cell.params, cell.arrivals, strategy, horizon, cell.options, labels)


def trial_columns(cell: Cell, seed: int) -> dict[str, list[Any]]:
    """The columns `tdsim run` adds to a trial's ``trials`` row: seed, planner, replan, arrivals, game."""
    return {
        "seed": [seed],
        "planner": [cell.options.planner],
        "replan": [cell.options.replan],
        "arrivals": [cell.arrivals_label],
        **{name: [v] for name, v in cell.params.as_dict().items()},
    }


def run_batch(
    batch: Batch, plan_name: str, seed: int, horizon: float, tables: tuple[str, ...], out: str, metadata: dict[str, str]
) -> list[dict[str, list[Any]]]:
    """Run a batch's trials and write each task's files; returns each task's ``trials`` columns."""
    members = batch.tasks
    start, stop = members[0].start, members[0].stop
    if any((t.start, t.stop) != (start, stop) for t in members):
        raise ValueError("a batch's tasks must cover the same trials")
    strategies = [make_strategy(t.cell.strategy, t.cell.weight) for t in members]
    parts: list[dict[str, list[dict[str, list[Any]]]]] = [{t: [] for t in tables} for _ in members]
    for trial in range(start, stop):
        specs = [
            cell_spec(task.cell, plan_name, trial, horizon, strategy)
            for task, strategy in zip(members, strategies, strict=True)
        ]
        # one spec: run_lockstep plays it alone, exactly as run_trial does
        results = run_lockstep(specs, functools.partial(trial_rng, seed, trial))
        for k, (task, res) in enumerate(zip(members, results, strict=True)):
            res.tables["trials"].update(trial_columns(task.cell, seed))
            for t in tables:
                parts[k][t].append(res.tables[t])
    root = Path(out)
    done = []
    for task, part in zip(members, parts, strict=True):
        merged = {t: merge_columns(part[t]) for t in tables}
        # every other table first, trials last: its file marks the task complete
        for t in [*(x for x in tables if x != "trials"), "trials"]:
            write_atomic(to_arrow(t, merged[t], metadata), root / t / f"{task.stem}.parquet")
        done.append(merged["trials"])
    return done


def _manifest(plan: Plan) -> dict[str, Any]:
    return {
        "scenario": plan.scenario.name,
        "digest": hashlib.sha1(plan.text.encode()).hexdigest(),
        "tdsim": __version__,
        "cells": [c.key for c in plan.cells],
        "trials": plan.scenario.run.trials,
    }


def prepare_output(plan: Plan, out: Path, overwrite: bool = False) -> None:
    """Create (or check) the output folder. Refuses to mix two different runs."""
    man_path = out / MANIFEST
    want = _manifest(plan)
    if overwrite and out.exists():
        for t in TABLES:
            shutil.rmtree(out / t, ignore_errors=True)
        man_path.unlink(missing_ok=True)
    for t in TABLES:
        # leftovers of writes that a kill interrupted (hidden, so no reader ever saw them)
        for stale in (out / t).glob(".*.tmp") if (out / t).exists() else ():
            stale.unlink(missing_ok=True)
    if man_path.exists():
        have = json.loads(man_path.read_text())
        if have.get("digest") != want["digest"] or have.get("cells") != want["cells"]:
            raise RunError(
                f"output folder {str(out)!r} holds results of a different scenario or settings "
                f"({have.get('scenario')!r}); use another --out or pass --overwrite"
            )
        return
    if out.exists() and any((out / t).exists() for t in TABLES):
        raise RunError(f"output folder {str(out)!r} holds results without a manifest; use another --out or --overwrite")
    out.mkdir(parents=True, exist_ok=True)
    tmp = out / f".{MANIFEST}.tmp"
    tmp.write_text(json.dumps(want, indent=1))
    os.replace(tmp, man_path)


def pending(plan: Plan, out: Path) -> tuple[list[Task], int]:
    """Tasks whose trials file is missing, and the number of trials already complete."""
    todo, done = [], 0
    for t in tasks(plan):
        if (out / "trials" / f"{t.stem}.parquet").exists():
            done += t.stop - t.start
        else:
            todo.append(t)
    return todo, done


def make_executor(kind: str, workers: int | None, scheduler: str | None) -> tuple[Executor | None, Callable[[], None]]:
    """An executor (None means: run in this process) and its shutdown function."""
    if kind == "process":
        n = workers or os.cpu_count() or 1
        if n <= 1:
            return None, lambda: None
        ex = ProcessPoolExecutor(max_workers=n)
        return ex, lambda: ex.shutdown(wait=True, cancel_futures=True)
    if kind == "dask":
        try:
            from dask.distributed import Client, LocalCluster
        except ImportError as exc:  # pragma: no cover - depends on the extra
            raise RunError("--executor dask needs the optional extra: pip install 'tdsim[dask]'") from exc
        address = scheduler or os.environ.get("DASK_SCHEDULER_ADDRESS")
        if address:
            client = Client(address)
            cluster = None
        else:
            cluster = LocalCluster(
                n_workers=workers or os.cpu_count() or 1, threads_per_worker=1, processes=True, dashboard_address=None
            )
            client = Client(cluster)
        ex = client.get_executor()

        def close() -> None:
            client.close()
            if cluster is not None:
                cluster.close()

        return ex, close
    raise RunError(f"executor={kind!r}: must be 'process' or 'dask'")


def execute(
    plan: Plan,
    out: Path,
    *,
    workers: int | None = None,
    executor: str = "process",
    scheduler: str | None = None,
    overwrite: bool = False,
    progress: bool | None = None,
    lockstep: bool | None = None,
) -> dict[str, Any]:
    """Run every pending task of the plan into ``out``; returns run statistics.

    ``lockstep`` (default: the scenario's ``run.lockstep``) batches tasks that differ only in
    a pure strategy (`batches`); results are the same either way, only the time differs.
    """
    from tqdm import tqdm

    prepare_output(plan, out, overwrite)
    todo, done = pending(plan, out)
    sc = plan.scenario
    work = batches(todo, sc.run.lockstep if lockstep is None else lockstep)
    metadata = run_metadata(plan.text, __version__)
    tables = tuple(sc.record)
    total = plan.n_trials
    t0 = time.perf_counter()
    bar = tqdm(
        total=total,
        initial=done,
        unit="trial",
        disable=(None if progress is None else not progress),
        dynamic_ncols=True,
        desc=sc.name,
        file=sys.stderr,
    )
    args = (sc.name, sc.run.seed, sc.run.horizon, tables, str(out), metadata)
    ran = 0
    try:
        ex, close = make_executor(executor, workers, scheduler) if todo else (None, lambda: None)
        try:
            if ex is None:
                for b in work:
                    run_batch(b, *args)
                    bar.update(b.n_trials)
                    ran += b.n_trials
            else:
                futs: dict[Future[Any], Batch] = {ex.submit(run_batch, b, *args): b for b in work}
                for f in as_completed(futs):
                    f.result()
                    b = futs[f]
                    bar.update(b.n_trials)
                    ran += b.n_trials
        finally:
            close()
    finally:
        bar.close()
    return {
        "trials_run": ran,
        "trials_skipped": done,
        "wall_seconds": time.perf_counter() - t0,
        "tasks": len(todo),
        "batches": len(work),
    }
