"""Running a scenario: chunks of trials on an executor, atomic Parquet files, resume.

Work is cut into tasks of ``chunk`` consecutive trials of one cell. Tasks over the
same trials whose cells differ only in a pure strategy (the weights of one period,
say) run together as a batch, in lockstep (`tdsim.engine.run_lockstep`): their
games share every event and solve until their choices differ, and every record
is what the task alone would give. A task
writes one file per recorded table, named from (cell key, trial range) only,
under a hidden name renamed into place, then its chunk record (`tdsim.io.integrity`:
each file's sha256, bytes and rows), whose presence marks the task complete.
Rerunning verifies every complete task's files against its record and re-runs the
tasks whose files are missing, truncated or corrupted, saying so; it skips intact
tasks and rewrites incomplete ones (a rename replaces, never duplicates). Chunk sizes
depend on the scenario only, never on the number of workers, so the same seed
gives the same files whatever the executor.

A run holds the folder's lock (`integrity.FolderLock`) from start to end, resolves the
output path to an absolute one before any task leaves the driver, refuses to resume a
folder written by other code unless ``allow_code_change``, and ends its worker processes
when it dies (each worker asks the kernel for SIGKILL on its parent's death).
"""

from __future__ import annotations

import functools
import hashlib
import json
import math
import os
import re
import sys
import time
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, Future, ThreadPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tdsim import __version__
from tdsim.engine import run_lockstep
from tdsim.io import integrity, repair
from tdsim.io.integrity import CHUNKS, FORMAT, LOCK, MANIFEST, FolderBusy, FolderLock
from tdsim.io.records import TABLES, merge_columns, run_metadata, to_arrow, write_atomic
from tdsim.io.scenario import Cell, Plan
from tdsim.io.trial_specs import cell_spec, cell_strategy, trial_columns, trial_rng
from tdsim.io.workers import (
    Pool,
    RunError,
    RunInterrupted,
    make_executor,
    run_in_worker,
    signals_interrupt,
    warm_kernels,
)

TARGET_ARRIVALS_PER_CHUNK = 50_000
NO_WORKER_SECONDS = 60.0
"""A Dask run fails when the cluster has had no worker for this long."""

__all__ = [
    "LOCK", "MANIFEST", "RunError", "RunInterrupted", "execute", "pending", "prepare_output", "repair_folder", "tasks",
]  # fmt: skip
__all__ += ["run_in_worker", "signals_interrupt", "warm_kernels"]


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
    if not getattr(cell_strategy(cell), "pure", False):
        return None
    return (cell.params, cell.arrivals, cell.period, cell.options, cell.team, repr(sorted(cell.labels.items())))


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


def run_batch(
    batch: Batch, plan_name: str, seed: int, horizon: float, tables: tuple[str, ...], out: str, metadata: dict[str, str]
) -> list[dict[str, list[Any]]]:
    """Run a batch's trials and write each task's files; returns each task's ``trials`` columns."""
    members = batch.tasks
    start, stop = members[0].start, members[0].stop
    if any((t.start, t.stop) != (start, stop) for t in members):
        raise ValueError("a batch's tasks must cover the same trials")
    strategies = [cell_strategy(t.cell) for t in members]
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
    if not root.is_absolute():  # a worker's working directory is not the driver's
        raise ValueError(f"out={out!r}: run_batch needs an absolute path")
    done = []
    for task, part in zip(members, parts, strict=True):
        merged = {t: merge_columns(part[t]) for t in tables}
        entries = {}
        for t in tables:
            tab = to_arrow(t, merged[t], metadata)
            path = root / t / f"{task.stem}.parquet"
            write_atomic(tab, path)
            entries[t] = integrity.file_entry(root, path, tab.num_rows)
        # the record is written last: its presence marks the task complete
        integrity.write_record(root, task.stem, entries)
        done.append(merged["trials"])
    return done


def _manifest(plan: Plan, code: dict[str, Any]) -> dict[str, Any]:
    return {
        "format": FORMAT,
        "scenario": plan.scenario.name,
        "digest": hashlib.sha1(plan.text.encode()).hexdigest(),
        "tdsim": __version__,
        "code": code,
        "cells": [c.key for c in plan.cells],
        "trials": plan.scenario.run.trials,
        "tables": list(plan.scenario.record),
        "tasks": [t.stem for t in tasks(plan)],
        "scenario_text": plan.text,
    }


_CHUNK_NAME = re.compile(r"^(?P<cell>[0-9a-f]{12})-t\d{7}-\d{7}\.parquet$")


def _read_manifest(out: Path) -> dict[str, Any] | None:
    """The folder's manifest; None when there is none; RunError when it does not parse."""
    path = out / MANIFEST
    if not path.exists():
        return None
    try:
        man = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise RunError(
            f"{path}: the manifest cannot be read ({exc}); the folder cannot be checked: "
            "use another --out, or pass --overwrite to discard the results recorded in it"
        ) from None
    if not isinstance(man, dict):
        raise RunError(f"{path}: the manifest is not a JSON object; use another --out or pass --overwrite")
    return man


def _written_by_tdsim(out: Path, man: dict[str, Any] | None, cells: list[str]) -> list[Path]:
    """The files tdsim recorded writing into ``out``: chunk records, the files they list, and
    chunk-named files of the manifest's cells (tasks a kill interrupted before their record)."""
    found: list[Path] = []
    real = out.resolve()
    chunks = out / CHUNKS
    if chunks.is_dir():
        for rec_path in chunks.glob("*.json"):
            rec = integrity.read_record(out, rec_path.stem)
            for entry in (rec or {}).get("files", {}).values():
                p = (out / str(entry.get("path", ""))).resolve()
                if p.parent.parent == real and p.parent.name in TABLES:  # never outside the table folders
                    found.append(p)
            found.append(rec_path)
    keys = set(cells) | set((man or {}).get("cells", []))
    for t in TABLES:
        folder = out / t
        if folder.is_dir():
            for p in folder.iterdir():
                m = _CHUNK_NAME.match(p.name) or _CHUNK_NAME.match(p.name.lstrip(".").split(".parquet")[0] + ".parquet")
                if m and m["cell"] in keys:
                    found.append(p)
    return found


def _remove_run(out: Path, plan: Plan) -> None:
    """``--overwrite``: remove only what tdsim's manifest and chunk records say it wrote."""
    try:
        man = _read_manifest(out)
    except RunError:
        man = None  # unreadable: fall back to the chunk records and this scenario's cells
    for p in _written_by_tdsim(out, man, [c.key for c in plan.cells]):
        p.unlink(missing_ok=True)
    for folder in [*(out / t for t in TABLES), out / CHUNKS]:
        if folder.is_dir() and not any(folder.iterdir()):
            folder.rmdir()
    (out / MANIFEST).unlink(missing_ok=True)


def _foreign_files(out: Path, plan: Plan) -> list[str]:
    """Visible files in the table folders that this run would not write."""
    stems = {t.stem for t in tasks(plan)}
    odd = []
    for t in TABLES:
        folder = out / t
        if folder.is_dir():
            for p in sorted(folder.iterdir()):
                if p.name.startswith((".", "_")):
                    continue
                if p.suffix != ".parquet" or p.stem not in stems or t not in plan.scenario.record:
                    odd.append(f"{t}/{p.name}")
    return odd


def _remove_stale_temporaries(out: Path) -> None:
    # leftovers of writes that a kill interrupted (hidden, so no reader ever saw them); only
    # called with the lock held, so no live run of this folder is writing them
    for folder in [*(out / t for t in TABLES), out / CHUNKS, out]:
        if folder.is_dir():
            for stale in folder.glob(".*.tmp"):
                stale.unlink(missing_ok=True)


def prepare_output(
    plan: Plan, out: Path, overwrite: bool = False, allow_code_change: bool = False, *, repair_only: bool = False
) -> list[str]:
    """Check (or create) the output folder; the caller holds its lock. Refuses to mix two runs,
    or the results of two versions of the code unless ``allow_code_change``. A missing or damaged
    manifest is rebuilt from the scenario and the chunk records (`tdsim.io.repair`); returns what
    was repaired, for the run to report.

    ``repair_only``: nothing will run (`repair_folder`): plug-ins are not imported, and the
    manifest keeps the code it records, so that the next run decides about a code change."""
    notes: list[str] = []
    have = None
    if overwrite:
        if (out / MANIFEST).exists() or (out / CHUNKS).exists():
            _remove_run(out, plan)
    else:
        have, damage = repair.manifest_damage(out)
        if damage is not None:
            try:
                have = repair.rebuilt_manifest(
                    out, plan, [t.stem for t in tasks(plan)], damage, lambda code: _manifest(plan, code)
                )
            except repair.FolderMismatch as exc:
                raise RunError(str(exc)) from None
            notes.append(f"{damage}: rebuilt it from the scenario and {len(repair.record_stems(out))} chunk record(s)")
    _remove_stale_temporaries(out)
    code = integrity.code_fingerprint(__version__, () if repair_only else plan.plugins)
    want = _manifest(plan, code)
    if have is not None:
        if have.get("format") != FORMAT and not (out / CHUNKS).is_dir():
            raise RunError(
                f"output folder {str(out)!r} was written by tdsim {have.get('tdsim')} without chunk hashes, "
                "so its files cannot be checked; use another --out, or pass --overwrite to discard them"
            )
        if have.get("digest") != want["digest"] or have.get("cells") != want["cells"]:
            if repair.recorded_text(out, have) != plan.text:
                raise RunError(repair.other_scenario(out, plan, have))
            notes.append("the manifest's digest disagreed with the scenario its files record: rebuilt it")
        damaged = repair.derived_fields_damage(have, want)
        if damaged and not notes:
            notes.append(f"the manifest's {', '.join(damaged)} disagreed with its scenario: rebuilt them from it")
        have_code = have.get("code") if isinstance(have.get("code"), dict) else None
        changes = integrity.code_changes(have_code, code)
        if repair_only and have_code is not None:
            want["code"], changes = have_code, []
        if changes and not allow_code_change:
            raise RunError(
                f"output folder {str(out)!r} was written by other code ({'; '.join(changes)}); resuming would "
                "mix results of both versions: use another --out, pass --overwrite to start again, or "
                "pass --allow-code-change to resume anyway"
            )
        old_history = have.get("code_history")
        history: list[Any] = old_history if isinstance(old_history, list) else []
        if changes or notes:
            want["code_history"] = [*history, have_code]
        elif history:
            want["code_history"] = history
        if changes or notes or damaged:
            integrity.write_text_atomic(out / MANIFEST, json.dumps(want))
        foreign = _foreign_files(out, plan)
        if foreign:
            raise RunError(
                f"output folder {str(out)!r} holds files this run did not write: {', '.join(foreign[:5])}"
                f"{' ...' if len(foreign) > 5 else ''}; move them away (or use another --out)"
            )
        return notes
    if any((out / t).is_dir() and any((out / t).iterdir()) for t in TABLES) or (out / CHUNKS).exists():
        raise RunError(
            f"output folder {str(out)!r} holds results without a manifest; tdsim removes only what it "
            "recorded writing, so nothing was removed: use another --out, or move those folders away"
        )
    integrity.write_text_atomic(out / MANIFEST, json.dumps(want))
    return notes


def repair_folder(plan: Plan, out: Path) -> list[str]:
    """Rebuild a folder's missing or damaged manifest from ``plan`` (the folder's lock held); returns
    what was repaired. Damaged chunks are left for the next `tdsim run`, which re-runs them."""
    out = Path(os.path.abspath(out))
    try:
        with FolderLock(out):
            return prepare_output(plan, out, repair_only=True)
    except FolderBusy as exc:
        raise RunError(str(exc)) from None


def _check_task(out: Path, task: Task, tables: tuple[str, ...]) -> list[str] | None:
    """None: the task has no record (not done); []: done and intact; else what is wrong."""
    rec = integrity.read_record(out, task.stem)
    if rec is None:
        if integrity.record_path(out, task.stem).exists():
            return [integrity.record_problem(out, task.stem) or f"{CHUNKS}/{task.stem}.json: unreadable"]
        return None
    problems = integrity.check_record(out, rec, tables)
    entry = rec["files"].get("trials")
    rows = entry.get("rows") if isinstance(entry, dict) else None
    if not problems and rows != task.stop - task.start:
        problems.append(f"trials/{task.stem}.parquet: {rows} rows recorded, the task has {task.stop - task.start}")
    return problems


def pending(plan: Plan, out: Path) -> tuple[list[Task], int, list[str]]:
    """Tasks to run, the number of trials already complete and intact, and the problems found
    with tasks that were recorded complete (those tasks are among the ones to run)."""
    out = Path(out)
    tables = tuple(plan.scenario.record)
    all_tasks = tasks(plan)
    # hashing is I/O and C code that releases the GIL: a few threads overlap it
    with ThreadPoolExecutor(max_workers=4) as pool:
        checks = list(pool.map(lambda t: _check_task(out, t, tables), all_tasks))
    todo, done, problems = [], 0, []
    for t, check in zip(all_tasks, checks, strict=True):
        if check == []:
            done += t.stop - t.start
            continue
        todo.append(t)
        if check:
            problems.extend(check)
            integrity.record_path(out, t.stem).unlink(missing_ok=True)
    return todo, done, problems


def _unwritable(out: Path, exc: OSError) -> RunError:
    return RunError(f"cannot write to output folder {str(out)!r} ({exc.strerror or exc}); pass another --out")


def _failed(b: Batch, exc: BaseException) -> RunError:
    stems = ", ".join(t.stem for t in b.tasks[:3])
    what = "a worker process died" if isinstance(exc, BrokenProcessPool) else f"{type(exc).__name__}: {exc}"
    return RunError(f"task {stems} failed ({what}); completed chunks are kept: fix the cause and rerun to resume")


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
    allow_code_change: bool = False,
    no_worker_seconds: float = NO_WORKER_SECONDS,
    report: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Run every pending task of the plan into ``out``; returns run statistics.

    ``lockstep`` (default: the scenario's ``run.lockstep``) batches tasks that differ only in
    a pure strategy (`batches`); results are the same either way, only the time differs.
    ``report`` receives messages about tasks found damaged and re-run (default: stderr).
    Raises RunError (with what failed and what to do) and RunInterrupted on SIGINT/SIGTERM.
    """
    from tqdm import tqdm

    say = report or (lambda msg: print(f"tdsim: {msg}", file=sys.stderr))
    out = Path(os.path.abspath(out))  # before any task is sent: workers have their own working directory
    if out.exists() and not out.is_dir():
        raise RunError(f"output folder {str(out)!r} is a file, not a folder; pass another --out")
    try:
        out.mkdir(parents=True, exist_ok=True)
        lock = FolderLock(out)
        lock.acquire()
    except FolderBusy as exc:
        raise RunError(str(exc)) from None
    except OSError as exc:
        raise _unwritable(out, exc) from None
    try:
        with signals_interrupt():
            return _execute_locked(
                plan, out, workers, executor, scheduler, overwrite, progress, lockstep, allow_code_change,
                no_worker_seconds, say, tqdm,
            )  # fmt: skip
    finally:
        lock.release()


def _execute_locked(
    plan: Plan,
    out: Path,
    workers: int | None,
    executor: str,
    scheduler: str | None,
    overwrite: bool,
    progress: bool | None,
    lockstep: bool | None,
    allow_code_change: bool,
    no_worker_seconds: float,
    say: Callable[[str], None],
    tqdm: Any,
) -> dict[str, Any]:
    try:
        for note in prepare_output(plan, out, overwrite, allow_code_change):
            say(note)
    except OSError as exc:
        raise _unwritable(out, exc) from None
    todo, done, problems = pending(plan, out)
    if problems:
        say(
            f"re-running {len({p.split(':')[0] for p in problems})} damaged file(s) of completed tasks "
            "(missing, truncated or corrupted):\n  " + "\n  ".join(problems)
        )
    sc = plan.scenario
    work = batches(todo, sc.run.lockstep if lockstep is None else lockstep)
    metadata = run_metadata(plan.text, __version__)
    tables = tuple(sc.record)
    total = plan.n_trials
    # compile (or load) the kernels before the bar and the clock: the notice of a first compile is not drawn
    # over by the bar, and the run's wall time is its trials'
    compile_seconds = warm_kernels() if work else 0.0
    t0 = time.perf_counter()
    bar = tqdm(
        total=total,
        initial=done,
        unit="trial",
        disable=(None if progress is None else not progress),
        dynamic_ncols=True,
        desc=sc.name,
        file=sys.stderr,
        leave=None,  # kept when it is the only bar; gone when it runs under a study's bar of steps
    )
    args = (sc.name, sc.run.seed, sc.run.horizon, tables, str(out), metadata)
    ran = 0
    pool = make_executor(executor, workers, scheduler, len(work)) if work else Pool(None)
    aborted = True
    try:
        if pool.executor is None:
            for b in work:
                try:
                    run_batch(b, *args)
                except (KeyboardInterrupt, RunError):
                    raise
                except Exception as exc:
                    raise _failed(b, exc) from exc
                bar.update(b.n_trials)
                ran += b.n_trials
        else:
            futs: dict[Future[Any], Batch] = {
                pool.executor.submit(run_in_worker, functools.partial(run_batch, b, *args)): b for b in work
            }
            waiting = set(futs)
            no_workers_since: float | None = None
            while waiting:
                finished, waiting = wait(waiting, timeout=2.0, return_when=FIRST_COMPLETED)
                for f in finished:
                    b = futs[f]
                    try:
                        f.result()
                    except Exception as exc:
                        raise _failed(b, exc) from exc
                    bar.update(b.n_trials)
                    ran += b.n_trials
                alive = pool.workers_alive() if not finished else None
                if alive == 0:
                    no_workers_since = no_workers_since or time.monotonic()
                    if time.monotonic() - no_workers_since > no_worker_seconds:
                        raise RunError(
                            f"the Dask cluster has had no worker for {no_worker_seconds:g} s; "
                            "start workers (`dask worker ADDRESS`) and rerun to resume"
                        )
                elif alive:
                    no_workers_since = None
        aborted = False
    finally:
        pool.close(aborted)
        bar.close()
    return {
        "trials_run": ran,
        "trials_skipped": done,
        "wall_seconds": time.perf_counter() - t0,
        "compile_seconds": compile_seconds,
        "tasks": len(todo),
        "batches": len(work),
        "workers": pool.workers,
        "repaired": problems,
        "out": str(out),
    }
