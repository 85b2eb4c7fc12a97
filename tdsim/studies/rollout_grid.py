"""Rollout against its samples M, window H and window end: capture fraction, the paired difference
against Earliest Breach on the same trials, and the time per decision (``tdsim rollout-grid``,
``make rollout-grid``).

Trial i of every row of a period meets the arrivals of ``trial_rng(2023, i)`` (the study's
evaluation seed) on the paper's game at period T, played as the study plays a row (its scenario
cell, `tdsim.studies.study_rows.row_cell`), so the differences are paired by trial: the same
arrival streams for Earliest Breach and every rollout. With warning time (``warnings``, in
multiples of T, where the game has the ``defender: {warning_time: w}`` key) each row is also
played with the arrivals announced w ahead, against Earliest Breach at the same warning time.
The time per decision is measured inside ``choose`` (the decider alone, not the game), so it is a
wall-clock figure of this machine.
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import pandas as pd

from tdsim.analysis.summaries import Z95
from tdsim.engine import run_trial
from tdsim.engine.decisions import Announcement, DecisionContext
from tdsim.io.trial_specs import cell_spec, trial_rng
from tdsim.model import jit
from tdsim.model.arrivals import Arrival
from tdsim.model.params import PAPER_PARAMS
from tdsim.strategies import Rollout, make_strategy
from tdsim.strategies.rollout import ENDS
from tdsim.studies.study_rows import Row, row_cell, warning_supported

SEED = 2023


@dataclass(frozen=True)
class GridSize:
    """One sweep: the periods, trials x horizon per row, and the rollout settings crossed."""

    periods: tuple[float, ...]
    trials: int
    horizon: float
    samples: tuple[int, ...]
    lookaheads: tuple[float, ...]
    ends: tuple[str, ...] = ("fates",)
    warnings: tuple[float, ...] = (0.0,)
    """warning times in multiples of T (0: the game without warning)"""
    told: tuple[float, ...] = ()
    """rollout told the true arrivals this far ahead (multiples of T > 0; `Telling`), without warning"""

    def __post_init__(self) -> None:
        if self.trials < 1:
            raise ValueError(f"trials={self.trials}: must be >= 1")
        if not (math.isfinite(self.horizon) and self.horizon > 0):
            raise ValueError(f"horizon={self.horizon!r}: must be finite and > 0")
        if not self.periods or any(not (math.isfinite(t) and t > 0) for t in self.periods):
            raise ValueError(f"periods={list(self.periods)!r}: give one or more finite periods > 0")
        if not self.samples or any(isinstance(m, bool) or not isinstance(m, int) or m < 1 for m in self.samples):
            raise ValueError(f"samples={list(self.samples)!r}: give one or more integers >= 1")
        if not self.lookaheads or any(not (math.isfinite(h) and h >= 0) for h in self.lookaheads):
            raise ValueError(f"lookaheads={list(self.lookaheads)!r}: give one or more finite numbers >= 0")
        bad = [e for e in self.ends if e not in ENDS]
        if bad or not self.ends:
            raise ValueError(f"ends={list(self.ends)!r}: give one or more of {', '.join(ENDS)}")
        if not self.warnings or any(not (math.isfinite(w) and w >= 0) for w in self.warnings):
            raise ValueError(f"warnings={list(self.warnings)!r}: give one or more finite multiples of T >= 0")
        if any(not (math.isfinite(w) and w > 0) for w in self.told):
            raise ValueError(f"told={list(self.told)!r}: give finite multiples of T > 0")


QUICK = GridSize(
    periods=(2.0,), trials=2, horizon=30.0, samples=(1, 2), lookaheads=(10.0,), ends=("fates", "captures"), told=(5.0,)
)
"""Seconds: what the tests run."""
FULL = GridSize(
    periods=(2.0, 4.0, 8.0),
    trials=20,
    horizon=300.0,
    samples=(4, 32),
    lookaheads=(10.0, 20.0, 40.0),
    ends=("fates", "lost", "captures"),
    warnings=(0.0, 2.0),
    told=(10.0,),
)
"""``make rollout-grid``: 28 min of wall time (9.5 min of CPU) on this shared machine for warning 0
alone; the warned half doubles it."""


@dataclass
class Timed:
    """A decider that times its inner decider's choices."""

    inner: Any
    seconds: float = 0.0
    decisions: int = 0
    name: str = field(default="timed")
    pure = True

    def choose(self, ctx: DecisionContext) -> int | None:
        t0 = time.perf_counter()
        out: int | None = self.inner.choose(ctx)
        self.seconds += time.perf_counter() - t0
        self.decisions += 1
        return out


@dataclass
class Telling:
    """A decider told the trial's true arrivals of the next ``window`` time units, as announcements
    in its context, while the game itself has no warning time (the engine's idle move sees
    nothing): what exact knowledge of the next arrivals is worth to the decider alone."""

    inner: Any
    arrivals: Sequence[Arrival]
    window: float
    name: str = field(default="telling")
    pure = True

    def choose(self, ctx: DecisionContext) -> int | None:
        now = ctx.time
        ctx.announced = tuple(
            Announcement(a.t, a.theta, PAPER_PARAMS.speed_ratio if a.speed_ratio is None else a.speed_ratio)
            for a in self.arrivals
            if now < a.t <= now + self.window
        )
        out: int | None = self.inner.choose(ctx)
        return out


def play(
    decider: Any, period: float, horizon: float, trial: int, warning: float = 0.0, told: float = 0.0
) -> tuple[float, Timed]:
    """Trial ``trial`` of the paper's game at ``period`` (warning time ``warning`` x T) with ``decider``
    (told the true arrivals ``told`` x T ahead, `Telling`, when ``told`` > 0): its capture fraction
    and timer."""
    row = Row("rollout-grid", "periodic", period, warning_time=warning * period)
    cell = row_cell(row, horizon, SEED)
    if told > 0:
        decider = Telling(decider, cell.arrivals.schedule(horizon, trial_rng(SEED, trial)), told * period)
    timed = Timed(decider)
    spec = cell_spec(cell, "rollout-grid", trial, horizon, timed)
    res = run_trial(spec, trial_rng(SEED, trial))
    return float(res.summary["capture_fraction"]), timed


def _row(policy: str, runs: list[tuple[float, Timed]], base: list[float] | None, **keys: Any) -> dict[str, Any]:
    fractions = [f for f, _ in runs]
    n = len(fractions)
    if base is None:
        mean, ci = math.nan, math.nan
    else:
        diffs = [f - e for f, e in zip(fractions, base, strict=True)]
        mean = sum(diffs) / n
        sd = math.sqrt(sum((d - mean) ** 2 for d in diffs) / (n - 1)) if n > 1 else math.nan
        ci = Z95 * sd / math.sqrt(n) if n > 1 else math.nan
    seconds, decisions = sum(t.seconds for _, t in runs), sum(t.decisions for _, t in runs)
    return {
        **keys,
        "policy": policy,
        "trials": n,
        "capture_fraction": sum(fractions) / n,
        "minus_eb": mean,
        "ci95": ci,
        "beats_eb": bool(mean - ci > 0) if base is not None and n > 1 else False,
        "ms_per_decision": 1e3 * seconds / max(1, decisions),
        "decisions": decisions,
    }


def rollout_grid(
    period: float = 2.0,
    trials: int = 4,
    horizon: float = 300.0,
    grid: Sequence[tuple[int, float] | tuple[int, float, str]] = ((4, 20.0),),
    warning: float = 0.0,
    told: Sequence[float] = (),
) -> pd.DataFrame:
    """One row per policy at one period (Earliest Breach, then each (M, H[, end]) of ``grid``, end
    default "fates"), all at warning time ``warning`` x T: capture fraction, the mean paired
    difference against Earliest Breach with its normal 95% half-width, whether its interval lies
    above 0 (``beats_eb``), ms per decision. Each value of ``told`` (multiples of T > 0) adds the
    grid's rollouts again, told the true arrivals that far ahead (`Telling`)."""
    if trials < 1:
        raise ValueError(f"trials={trials}: must be >= 1")
    if warning > 0 and not warning_supported():
        raise ValueError(f"warning={warning:g}: this game has no warning time (defender: warning_time)")
    jit.warm()  # compile or load the kernels first: the first decision would otherwise carry it
    keys = {"period": period, "warning": warning}
    base = [play(make_strategy("earliest_breach"), period, horizon, i, warning) for i in range(trials)]
    eb = [f for f, _ in base]
    rows = [_row("Earliest Breach", base, None, **keys, samples=math.nan, lookahead=math.nan, end="", told=0.0)]
    for ahead in [0.0, *told]:
        for entry in grid:
            samples, lookahead = int(entry[0]), float(entry[1])
            end = str(entry[2]) if len(entry) > 2 else "fates"
            decider = Rollout(PAPER_PARAMS, period, samples, lookahead, end=end, warning_time=warning * period)
            runs = [play(decider, period, horizon, i, warning, ahead) for i in range(trials)]
            name = f"rollout M = {samples}, H = {lookahead:g}, end {end}" + (f", told {ahead:g} T" if ahead else "")
            rows.append(_row(name, runs, eb, **keys, samples=samples, lookahead=lookahead, end=end, told=ahead))
    return pd.DataFrame(rows)


def sweep(size: GridSize, skip_unsupported: bool = False) -> pd.DataFrame:
    """`rollout_grid` at every period and warning time of ``size``, M x H x end crossed. Warning
    times > 0 where the game has none: left out with ``skip_unsupported``, else refused (before
    any work)."""
    warnings = [w for w in size.warnings if w == 0 or warning_supported()]
    if len(warnings) < len(size.warnings) and not skip_unsupported:
        raise ValueError(
            f"warnings={list(size.warnings)!r}: this game has no warning time (defender: warning_time); give 0"
        )
    grid = list(itertools.product(size.samples, size.lookaheads, size.ends))
    tables = [
        rollout_grid(t, size.trials, size.horizon, grid, w, size.told if w == 0 else ())
        for t in size.periods
        for w in warnings
    ]
    return pd.concat(tables, ignore_index=True)


def grid_markdown(table: pd.DataFrame, trials: int, horizon: float) -> str:
    """The table as printed by ``tdsim rollout-grid``: a block per period and warning time, then the
    rows whose paired interval lies above 0."""
    lines: list[str] = []
    for (t, w), g in table.groupby(["period", "warning"], sort=False):
        lines += [
            f"T = {t:g}, warning {w:g} T, {trials} trials x horizon {horizon:g}",
            "| policy | capture fraction | minus EB (paired) | ms per decision |",
            "|---|---|---|---|",
        ]
        for r in g.to_dict("records"):
            paired = "" if math.isnan(r["minus_eb"]) else f"{r['minus_eb']:+.4f} ± {r['ci95']:.4f}"
            lines.append(f"| {r['policy']} | {r['capture_fraction']:.4f} | {paired} | {r['ms_per_decision']:.2f} |")
        lines.append("")
    wins = table[table["beats_eb"]]
    if wins.empty:
        lines.append("Beats Earliest Breach (paired 95% interval above 0): nowhere.")
    else:
        lines.append("Beats Earliest Breach (paired 95% interval above 0):")
        lines += [
            f"- T = {r['period']:g}, warning {r['warning']:g} T: {r['policy']} ({r['minus_eb']:+.4f} ± {r['ci95']:.4f})"
            for r in wins.to_dict("records")
        ]
    return "\n".join(lines) + "\n"
