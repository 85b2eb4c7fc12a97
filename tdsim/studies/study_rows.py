"""The evaluation rows of the defender study: one policy (or the chain bound) at one period.

A `Row` names a label (what the report calls it), the arrival process (periodic, or Poisson of
rate 1/T), the period, a scenario fragment for its cell (``defender`` and ``team`` YAML) and,
for policies built in Python (rollout, a learned policy), a picklable factory ``period ->
Strategy``. `evaluate_rows` plays every row's trials exactly as ``tdsim run`` plays a cell
(`tdsim.io.trial_specs.cell_spec`, ``trial_rng(seed, trial)``), so trial i of every row meets the same
arrivals and differences are paired by trial. The chain bound rows (``kind='bound'``) compute
`tdsim.model.capture_rate_bound.capture_chain_bound` on those same arrivals and horizon, or, with
``bound_window``, its sum over windows of arrival time (`windowed_chain_bound`, usually looser, cheaper).
Results go to a CSV, row by row, so a rerun resumes.

The hook for further policies: `run_study(..., policies={"learned": factory})` adds a row per
period with that factory (module-level function or ``functools.partial``, so that worker
processes can receive it). ``tdsim study`` passes `learned_factory`, the linear target-scoring
policy trained in the Gymnasium environment (`tdsim.strategies.linear_score`).
"""

from __future__ import annotations

import functools
import math
import os
import sys
import time
from collections.abc import Callable, Iterable
from concurrent.futures import as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd
from tqdm import tqdm

from tdsim.io.integrity import write_text_atomic
from tdsim.strategies.registry import Strategy

GAME = "{target_radius: 4, sensing_radius: 1, tsr_width: 5, speed_ratio: 0.75}"
KEYS = ["label", "process", "period", "trial", "horizon", "seed", "bound_window", "warning_time"]
BOUND_RULE = "arrival-windows"
"""The ``bound_rule`` of windowed bound rows. Written with each such row, so a resume reuses
only windows of this rule: commits 12e6e7f to 369403d summed windows of *contact* time under the
same ``bound_window`` (that could count an intruder twice), and wrote no rule."""

StrategyFactory = Callable[[float], Strategy]


@dataclass(frozen=True)
class Row:
    """One line of the study at one period (module docstring)."""

    label: str
    process: str  # 'periodic' or 'poisson' (rate 1 / period)
    period: float
    defender: str = "{strategy: earliest_breach}"
    team: str | None = None
    factory: StrategyFactory | None = field(default=None, compare=False)
    kind: str = "policy"  # 'policy', or 'bound' (the chain bound on the same arrivals)
    defenders: int = 1
    bound_window: float = 0.0  # bound rows: windows of arrival time summed (0: one chain over the horizon)
    warning_time: float = 0.0  # how long before its spawn each arrival is announced (added to ``defender``)


@functools.lru_cache(maxsize=1)
def warning_supported() -> bool:
    """Does this game have warning time (the ``defender: {warning_time: w}`` key)? The study's rows
    at w > 0 are played only where it does; their columns are there either way."""
    from tdsim.io.scenario import ScenarioError, parse_scenario

    text = (
        f"name: probe\ngame: {GAME}\narrivals: {{process: periodic, period: 2.0}}\n"
        "defender: {strategy: earliest_breach, warning_time: 1.0}\nrun: {horizon: 10.0, trials: 1}\n"
    )
    try:
        parse_scenario(text)
    except (ScenarioError, ValueError):
        return False
    return True


def with_warning(defender: str, warning_time: float) -> str:
    """A ``defender`` YAML fragment with ``warning_time`` added (unchanged at 0: the game without warning)."""
    if warning_time == 0.0:
        return defender
    body = defender.strip()
    if not (body.startswith("{") and body.endswith("}")):
        raise ValueError(f"defender={defender!r}: give a flow mapping {{...}}")
    return body[:-1].rstrip() + f", warning_time: {warning_time!r}}}"


def _bound_rule(kind: str, window: float) -> str:
    """What a row's number is: a policy's captures, one chain, or windows of `BOUND_RULE`."""
    if kind != "bound":
        return "policy"
    return BOUND_RULE if window > 0.0 else "one-chain"


def _arrivals_yaml(process: str, period: float) -> str:
    if process == "periodic":
        return f"{{process: periodic, period: {period!r}}}"
    if process == "poisson":
        return f"{{process: poisson, rate: {1.0 / period!r}}}"
    raise ValueError(f"process={process!r}: the study knows 'periodic' and 'poisson'")


def row_cell(row: Row, horizon: float, seed: int) -> Any:
    """The scenario cell of a row (parsed from a scenario text, so every key is validated)."""
    from tdsim.io.scenario import parse_scenario

    text = (
        f"name: study-{row.label}\ngame: {GAME}\narrivals: {_arrivals_yaml(row.process, row.period)}\n"
        f"defender: {with_warning(row.defender, row.warning_time)}\n" + (f"team: {row.team}\n" if row.team else "") + ""
        f"run: {{horizon: {horizon!r}, trials: 1, seed: {seed}}}\nrecord: [trials]\n"
    )
    plan = parse_scenario(text)
    if len(plan.cells) != 1:
        raise ValueError(f"row {row.label!r} at T={row.period:g}: expands to {len(plan.cells)} cells, expected 1")
    return plan.cells[0]


def _play(row: Row, trials: list[int], horizon: float, seed: int) -> list[dict[str, Any]]:
    """One worker task: the given trials of a row."""
    from tdsim.engine import run_trial
    from tdsim.io.trial_specs import cell_spec, trial_rng
    from tdsim.model.capture_rate_bound import capture_chain_bound, team_bound, windowed_chain_bound

    def chain_bound(params: Any, arrivals: Any, start: Any = (0.0, 0.0)) -> Any:
        if row.bound_window > 0.0:
            return windowed_chain_bound(params, arrivals, horizon, row.bound_window, start=start)
        return capture_chain_bound(params, arrivals, horizon, start=start)

    cell = row_cell(row, horizon, seed)
    out = []
    for trial in trials:
        t0 = time.perf_counter()
        if row.kind == "bound":
            arrivals = cell.arrivals.schedule(horizon, trial_rng(seed, trial))
            b = chain_bound(cell.params, arrivals)
            n, caught, labels = b.arrivals, b.captures, b.labels
            if row.defenders > 1 and row.defenders * b.captures < n:
                # team members start anywhere: the chain from a free start (at least b.captures)
                free = chain_bound(cell.params, arrivals, start=None)
                caught, labels = team_bound(free, row.defenders), labels + free.labels
            elif row.defenders > 1:
                caught = n  # m chains from a free start are at least m * b.captures >= n
            extra = {"labels": labels}
        else:
            strategy = row.factory(row.period) if row.factory is not None else None
            res = run_trial(cell_spec(cell, f"study-{row.label}", trial, horizon, strategy), trial_rng(seed, trial))
            n, caught = int(res.summary["n_arrived"]), int(res.summary["n_captured"])
            extra = {"labels": 0}
        out.append(
            {
                "label": row.label,
                "process": row.process,
                "period": row.period,
                "trial": trial,
                "horizon": horizon,
                "seed": seed,
                "bound_window": row.bound_window,
                "warning_time": row.warning_time,
                "bound_rule": _bound_rule(row.kind, row.bound_window),
                "kind": row.kind,
                "n_arrived": n,
                "n_captured": caught,
                "capture_fraction": caught / n if n else math.nan,
                "seconds": time.perf_counter() - t0,
                **extra,
            }
        )
    return out


def evaluate_rows(
    path: Path,
    rows: Iterable[Row],
    trials: int | dict[str, int],
    horizon: float,
    seed: int,
    workers: int | None = None,
    log: Callable[[str], None] | None = None,
    progress: bool | None = None,
) -> pd.DataFrame:
    """Play every row's trials 0..trials-1 (``trials``: a number, or label -> number, default key
    ``'*'``), resuming what ``path`` already holds; returns the rows asked for. ``log`` receives
    what is done (default: stderr); a bar of tasks shows on a terminal (``progress``: True / False to force it)."""
    say = log or (lambda msg: print(msg, file=sys.stderr, flush=True))
    rows = list(rows)
    old = pd.read_csv(path) if path.exists() else pd.DataFrame(columns=[*KEYS, "kind", "bound_rule"])
    if "bound_window" not in old.columns:  # written before windowed bounds: every bound was one chain
        old["bound_window"] = 0.0
    if "warning_time" not in old.columns:  # written before warning time: every row had none
        old["warning_time"] = 0.0
    if "bound_rule" not in old.columns:  # written before the rule was recorded: known except for windows
        old["bound_rule"] = [
            "" if k == "bound" and w > 0.0 else _bound_rule(k, w)
            for k, w in zip(old["kind"], old["bound_window"], strict=True)
        ]
    stale = (old["kind"] == "bound") & (old["bound_window"] > 0.0) & (old["bound_rule"] != BOUND_RULE)
    if stale.any():
        say(f"study rows: {int(stale.sum())} windowed bound row(s) in {path} of another window rule: computed again")
        old = old[~stale]
    have = {tuple(r) for r in old[KEYS].itertuples(index=False)}
    records: list[dict[str, Any]] = old.to_dict("records")  # type: ignore[assignment]

    def n_of(row: Row) -> int:
        return trials if isinstance(trials, int) else trials.get(row.label, trials.get("*", 0))

    tasks: list[tuple[Row, list[int]]] = []
    for row in rows:
        key = (row.label, row.process, row.period)
        todo = [i for i in range(n_of(row)) if (*key, i, horizon, seed, row.bound_window, row.warning_time) not in have]
        # chunks of a few trials: the pool balances, and a stop loses little
        for k in range(0, len(todo), 4):
            tasks.append((row, todo[k : k + 4]))
    if tasks:
        n_workers = max(1, min(workers or os.cpu_count() or 1, len(tasks)))
        say(f"study rows: {len(tasks)} task(s) on {n_workers} worker(s) -> {path}")
        t0 = time.perf_counter()
        bar = tqdm(
            total=len(tasks),
            desc=path.stem,
            unit="task",
            disable=None if progress is None else not progress,
            dynamic_ncols=True,
            file=sys.stderr,
            leave=None,
        )
        if n_workers == 1:
            done: Iterable[list[dict[str, Any]]] = (_play(r, t, horizon, seed) for r, t in tasks)
            for part in done:
                records += part
                _write_atomically(pd.DataFrame(records), path)
                bar.update(1)
        else:
            # the runner's pool: warmed kernels, workers that end with the driver and answer a signal as it does
            from tdsim.io.runner import make_executor, run_in_worker

            pool = make_executor("process", n_workers, None, len(tasks))
            assert pool.executor is not None  # n_workers >= 2 and as many tasks
            aborted = True
            try:
                futures = [pool.executor.submit(run_in_worker, _play, r, t, horizon, seed) for r, t in tasks]
                for fut in as_completed(futures):
                    records += fut.result()
                    _write_atomically(pd.DataFrame(records), path)
                    bar.update(1)
                aborted = False
            finally:
                pool.close(aborted)  # on an interruption or a failure: no queued task is left to run
        bar.close()
        say(f"study rows: {len(tasks)} task(s) in {time.perf_counter() - t0:.0f} s")
    df = pd.DataFrame(records)
    if df.empty:
        return df
    wanted = {(r.label, r.process, r.period, r.bound_window, r.warning_time) for r in rows}
    keep = pd.Series(
        [
            (a, b, c, w, v) in wanted
            for a, b, c, w, v in zip(
                df["label"], df["process"], df["period"], df["bound_window"], df["warning_time"], strict=True
            )
        ],
        index=df.index,
    )
    df = df[keep & (df["horizon"] == horizon) & (df["seed"] == seed)]
    return df.sort_values(KEYS).reset_index(drop=True)


def _write_atomically(table: pd.DataFrame, path: Path) -> None:
    """Replace ``path`` by ``table`` as CSV in one step: a stop mid-write leaves the old file whole."""
    write_text_atomic(path, table.to_csv(index=False, lineterminator="\n"))  # "\n" on every OS


def rollout_factory(
    period: float,
    samples: int = 4,
    lookahead: float = 20.0,
    seed: int = 0,
    end: str = "fates",
    warning_time: float = 0.0,
) -> Strategy:
    """The study's rollout policy at a period, its forward model waiting as the game with
    ``warning_time`` does (picklable with ``functools.partial``)."""
    from tdsim.model.params import PAPER_PARAMS
    from tdsim.strategies import Rollout

    return Rollout(
        PAPER_PARAMS, period, samples=samples, lookahead=lookahead, seed=seed, end=end, warning_time=warning_time
    )


LEARNED_GAME = "paper-replan-capture"
"""The weights file's key of the study's game (the paper's, ``replan: capture``, the default)."""


def learned_factory(period: float) -> Strategy:
    """The study's learned policy at a period: `LinearScore` with the weights trained for the
    study's game at that period (``tdsim/strategies/learned_weights.json``), or Earliest Breach's
    weights where none were trained (then it plays Earliest Breach, choice for choice)."""
    from tdsim.model.params import PAPER_PARAMS
    from tdsim.strategies.linear_score import trained_policy

    return trained_policy(LEARNED_GAME, period, PAPER_PARAMS)


def learned_periods() -> list[float]:
    """The periods with trained weights for the study's game (sorted)."""
    from tdsim.strategies.linear_score import load_weights

    games = load_weights()["games"]
    return sorted(float(t) for t in games.get(LEARNED_GAME, {}).get("periods", {}))
