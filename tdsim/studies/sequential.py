"""The sequential-arrivals paper's figures (Pourghorban, Dorothy, Shishika, Von Moll, Maity, CDC 2022):
its Fig. 5 (percentage captured against the number of intruders N, simulated and eq. 13) and its
Figs. 6-7 (the percentage over two parameters: eq. 13 at N = 200 and eq. 14 on a fine grid, the
simulation on a coarse one; blank where an assumption fails).

Every function returns a pandas table; `tdsim.studies.paper` writes them as CSV and
`tdsim.viz.sequential` draws the figures from those files alone. The paper's defender (engage if
capturable, else return to the centre) is Earliest Breach with ``idle_stop: center``; trial i draws
its angles from `trial_specs.trial_rng(seed, i)`, so every grid point and both planners meet the same
angles (common random numbers).
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from tdsim.analysis.summaries import sample_half_width
from tdsim.engine import EngineOptions, TrialSpec, run_trial
from tdsim.io.scenario import load_scenario
from tdsim.io.trial_specs import cell_spec, trial_rng
from tdsim.model import sequential as seq
from tdsim.model.arrivals import SequentialArrivals
from tdsim.model.params import GameParams, ParameterError
from tdsim.strategies import make_strategy

FIG5_SCENARIO = Path(__file__).resolve().parents[2] / "scenarios" / "sequential-fig5.yaml"
FIG5_COUNTS = (5, 20, 50, 200)
MAP_COUNT = 200
"""N of the maps' eq. 13 and of their simulated trials (Fig. 5's 200 arrivals)."""
SEED = 2022


# --------------------------------------------------------------------------------------
# Fig. 5: the simulated percentage for N = 5, 20, 50, 200 against eq. 13
# --------------------------------------------------------------------------------------


def fig5_comparison(
    trials: int = 100, counts: Sequence[int] = FIG5_COUNTS, scenario: Path = FIG5_SCENARIO
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Play `scenarios/sequential-fig5.yaml` (both planners, ``trials`` trials of max(counts) arrivals).

    The first N intruders of a trial are the N-intruder trial (the angles are drawn up front and
    a game never looks ahead). Returns (by_count, chain): by_count has one row per planner and N
    (simulated mean percentage, its 95% interval, eq. 13, and for N the paired difference safe -
    eq8 when both planners ran); chain has one row per planner with what the two-state chain
    assumes, read off the games (P(capture | previous captured) against p*, and after a breach).
    """
    n_max = max(counts)
    plan = load_scenario(scenario, {"run.trials": trials, "arrivals.count": n_max})
    sc = plan.scenario
    params = plan.cells[0].params
    p = seq.capture_probability(params)
    captured: dict[str, np.ndarray] = {}
    rows, chain = [], []
    for cell in plan.cells:
        planner = cell.options.planner
        t0 = time.perf_counter()
        outcomes: list[list[str]] = []
        deviations = 0
        for i in range(trials):
            res = run_trial(cell_spec(cell, sc.name, i, sc.run.horizon), trial_rng(sc.run.seed, i))
            out = list(res.tables["intruders"]["outcome"])
            if len(out) != n_max or "active" in out:
                raise RuntimeError(f"{sc.name} trial {i}: {len(out)} intruders ended, expected {n_max}")
            outcomes.append(out)
            deviations += int(res.summary["plan_deviations"])
        c = np.array([[o == "captured" for o in out] for out in outcomes], dtype=float)
        captured[planner] = c
        after_capture = c[:, 1:][c[:, :-1] == 1]
        after_other = c[:, 1:][c[:, :-1] == 0]
        chain.append(
            {
                "planner": planner,
                "trials": trials,
                "arrivals": n_max,
                "p_star": p,
                "capture_after_capture": float(after_capture.mean()),
                "n_after_capture": int(after_capture.size),
                "capture_after_breach": float(after_other.mean()) if after_other.size else math.nan,
                "n_after_breach": int(after_other.size),
                "escapes": sum(out.count("escaped") for out in outcomes),
                "plan_deviations": deviations,
                "wall_seconds": time.perf_counter() - t0,
            }
        )
        for n in counts:
            x = 100.0 * c[:, :n].mean(axis=1)
            rows.append(
                {
                    "planner": planner,
                    "n": n,
                    "trials": trials,
                    "simulated": float(x.mean()),
                    "ci95": sample_half_width(x),
                    "eq13": seq.expected_percentage(p, n),
                    "p_star": p,
                }
            )
    by_count = pd.DataFrame(rows)
    if {"safe", "eq8"} <= captured.keys():
        for n in counts:
            d = 100.0 * (captured["safe"][:, :n].mean(axis=1) - captured["eq8"][:, :n].mean(axis=1))
            by_count.loc[by_count["n"] == n, "safe_minus_eq8"] = float(d.mean())
            by_count.loc[by_count["n"] == n, "safe_minus_eq8_ci95"] = sample_half_width(d)
    by_count.attrs["eq14"] = seq.expected_percentage_infinite(p)
    return by_count, pd.DataFrame(chain)


# --------------------------------------------------------------------------------------
# Figs. 6 and 7: maps over two parameters
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class MapSpec:
    """A map of the percentage captured over two `GameParams` fields, the other two fixed."""

    name: str
    x: str
    x_range: tuple[float, float]
    y: str
    y_range: tuple[float, float]
    fixed: dict[str, float] = field(default_factory=dict)

    def params(self, x: float, y: float) -> GameParams:
        """The game at (x, y); raises ParameterError where the periodic paper's Assumption (2) fails."""
        values = {**self.fixed, self.x: float(x), self.y: float(y)}
        return GameParams(values["target_radius"], values["sensing_radius"], values["tsr_width"], values["speed_ratio"])

    def axis(self, which: str, n: int) -> np.ndarray:
        lo, hi = self.x_range if which == "x" else self.y_range
        return np.linspace(lo, hi, n)


FIG6 = MapSpec(
    "fig6", "sensing_radius", (0.25, 2.5), "tsr_width", (4.0, 14.0), {"target_radius": 5.0, "speed_ratio": 0.75}
)
"""Fig. 6: over (rho_A, rho_T) at nu = 0.75; r_T = 5 as in Fig. 5. The ranges and r_T are our choice
(the paper's text is not on this machine); above these rho_T the percentage is 100 (p* = 1)."""
FIG7 = MapSpec(
    "fig7", "speed_ratio", (0.7, 0.95), "sensing_radius", (0.25, 2.5), {"target_radius": 5.0, "tsr_width": 12.0}
)
"""Fig. 7: over (nu, rho_A) at rho_T = 12; r_T = 5."""
MAPS = (FIG6, FIG7)


def _assumption(spec: MapSpec, x: float, y: float) -> tuple[GameParams | None, str]:
    """The game and which assumption fails: 'holds', '2a'/'2b' (the paper's Assumption 2) or 'chain'."""
    try:
        params = spec.params(x, y)
    except ParameterError as err:
        return None, "2a" if "(2a)" in str(err) else "2b"
    return params, "holds" if seq.sequential_assumption(params)["holds"] else "chain"


def closed_form_map(spec: MapSpec, n_x: int = 41, n_y: int = 41, count: int = MAP_COUNT) -> pd.DataFrame:
    """eq. 13 at N = ``count`` and eq. 14 on an n_x x n_y grid; NaN where an assumption fails.

    Columns: map, x, y (the two fields' values, named in x_name/y_name), the fixed fields, p_star, assumption
    ('holds', '2a', '2b' or 'chain'), eq13, eq14.
    """
    rows = []
    for y in spec.axis("y", n_y):
        for x in spec.axis("x", n_x):
            params, why = _assumption(spec, x, y)
            p = seq.capture_probability(params) if params is not None else math.nan
            ok = why == "holds"
            rows.append(
                {
                    "map": spec.name,
                    "x_name": spec.x,
                    "y_name": spec.y,
                    **spec.fixed,
                    "x": float(x),
                    "y": float(y),
                    "p_star": p,
                    "assumption": why,
                    "eq13": seq.expected_percentage(p, count) if ok else math.nan,
                    "eq14": seq.expected_percentage_infinite(p) if ok else math.nan,
                    "count": count,
                }
            )
    return pd.DataFrame(rows)


def _play_sequential(params: GameParams, count: int, trials: int, seed: int) -> np.ndarray:
    """Percentage captured of each trial of ``count`` sequential intruders, the paper's defender."""
    # a game lasts at most an unopposed run plus a chase and a return: the horizon only bounds the trial
    horizon = count * 4.0 * (params.breach_time + params.spawn_radius / (1.0 - params.speed_ratio))
    opts = EngineOptions(idle_stop="center")
    out = np.empty(trials)
    for i in range(trials):
        spec = TrialSpec(params, SequentialArrivals(count), make_strategy("earliest_breach"), horizon, opts)
        it = run_trial(spec, trial_rng(seed, i)).tables["intruders"]["outcome"]
        if len(it) != count or "active" in list(it):
            raise RuntimeError(f"{params}: trial {i} ended {len(it)} of {count} intruders before the horizon")
        out[i] = 100.0 * sum(o == "captured" for o in it) / count
    return out


def simulated_map(
    spec: MapSpec, n_x: int = 6, n_y: int = 6, trials: int = 20, count: int = MAP_COUNT, seed: int = SEED
) -> pd.DataFrame:
    """The simulated percentage on a coarse n_x x n_y grid (only where every assumption holds).

    Columns as `closed_form_map` plus simulated, ci95, trials and the cell's wall_seconds;
    eq13 is at the simulated N = ``count``.
    """
    rows = []
    for y in spec.axis("y", n_y):
        for x in spec.axis("x", n_x):
            params, why = _assumption(spec, x, y)
            row: dict[str, object] = {
                "map": spec.name,
                "x_name": spec.x,
                "y_name": spec.y,
                **spec.fixed,
                "x": float(x),
                "y": float(y),
                "assumption": why,
                "count": count,
                "trials": trials,
            }
            if params is None or why != "holds":
                row.update(p_star=math.nan, eq13=math.nan, simulated=math.nan, ci95=math.nan, wall_seconds=0.0)
            else:
                p = seq.capture_probability(params)
                t0 = time.perf_counter()
                pct = _play_sequential(params, count, trials, seed)
                row.update(
                    p_star=p,
                    eq13=seq.expected_percentage(p, count),
                    simulated=float(pct.mean()),
                    ci95=sample_half_width(pct),
                    wall_seconds=time.perf_counter() - t0,
                )
            rows.append(row)
    return pd.DataFrame(rows)


def isoline_slopes(closed: pd.DataFrame, levels: Sequence[float] = (75.0, 80.0, 85.0, 90.0, 95.0)) -> pd.DataFrame:
    """Slope dy/dx of the eq. 14 iso-lines of a closed-form map (Fig. 6: d rho_T / d rho_A).

    For each level and each x column where eq. 14 crosses it, the crossing y is interpolated
    linearly between grid rows (eq. 14 is monotone in y along a column on these maps, checked);
    the slope is the least-squares line through the crossings. Levels crossed in fewer than
    three columns are left out.
    """
    grid = closed.pivot(index="y", columns="x", values="eq14").sort_index()
    ys = grid.index.to_numpy(dtype=float)
    rows = []
    for level in levels:
        xs, yc = [], []
        for x in grid.columns:
            col = grid[x].to_numpy(dtype=float)
            ok = ~np.isnan(col)
            if ok.sum() < 2:
                continue
            v, yy = col[ok], ys[ok]
            if np.all(np.diff(v) <= 1e-9):  # decreasing in y (Fig. 7's rho_A): read the column backwards
                v, yy = v[::-1], yy[::-1]
            if not np.all(np.diff(v) >= -1e-9):
                raise ValueError(f"eq14 is not monotone in y at x = {x}: the crossing is not unique")
            if v[0] <= level <= v[-1] and v[-1] > v[0]:
                xs.append(float(x))
                yc.append(float(np.interp(level, v, yy)))
        if len(xs) >= 3:
            slope, intercept = np.polyfit(xs, yc, 1)
            resid = np.asarray(yc) - (slope * np.asarray(xs) + intercept)
            rows.append(
                {
                    "level": level,
                    "slope": float(slope),
                    "intercept": float(intercept),
                    "columns": len(xs),
                    "x_min": min(xs),
                    "x_max": max(xs),
                    "max_residual": float(np.abs(resid).max()),
                }
            )
    return pd.DataFrame(rows)
