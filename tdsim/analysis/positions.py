"""Exact positions of every body at any instant, from the recorded paths of one trial.

A trial's ``defender_path`` and ``intruder_path`` tables hold constant-velocity segments that
join end to end, so a body's position at time t is ``(x_start + vx (t - t_start), y_start +
vy (t - t_start))`` on the segment that holds t: no time step, no reconstruction.

Rules (the replay page's script follows the same ones, so both give the same doubles):

* the segment that holds t is the last one (in ``seg`` order) with ``t_start <= t``; at a
  joint the later segment wins, and both agree there up to rounding;
* a defender exists over the whole trial: before its first segment it stands at the first
  start point, after its last one at the last end point;
* an intruder is in play from the start of its first segment (its arrival) to the end of its
  last (its capture, breach or escape, or the horizon), both ends included.

Intruder paths are read from the recorded ``intruder_path`` table only; a run that did not
record it raises `PathsError` naming the scenario's ``record`` key to add.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from itertools import pairwise
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from tdsim.analysis.summaries import GAME_COLUMNS, load
from tdsim.model.params import GameParams

__all__ = ["Paths", "PathsError", "Positions", "load_paths", "positions"]

PATH_TABLES = ("defender_path", "intruder_path")


class PathsError(ValueError):
    """A run's tables cannot give exact positions (table not recorded, cell or trial unknown)."""


@dataclass(frozen=True)
class Positions:
    """Where every body is at time ``t``.

    ``defenders[k]`` is defender k's (x, y); ``intruders`` maps the id of each intruder in
    play at ``t`` to its (x, y).
    """

    t: float
    defenders: list[tuple[float, float]]
    intruders: dict[int, tuple[float, float]]

    def state(self) -> dict[str, Any]:
        """The JSON shape the replay page writes into ``<output id="state">``."""
        return {
            "t": self.t,
            "defenders": [[x, y] for x, y in self.defenders],
            "intruders": {str(k): [x, y] for k, (x, y) in sorted(self.intruders.items())},
        }


_FLOAT_COLUMNS = ("t_start", "t_end", "x_start", "y_start", "x_end", "y_end", "vx", "vy")


@dataclass(frozen=True)
class _Segments:
    """One body's segments as arrays, in ``seg`` order."""

    t_start: np.ndarray
    t_end: np.ndarray
    x_start: np.ndarray
    y_start: np.ndarray
    x_end: np.ndarray
    y_end: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    mode: list[str]

    @classmethod
    def split(cls, df: pd.DataFrame, body: str) -> dict[int, _Segments]:
        """Each body's segments (``body``: the column naming the body), in one pass over the table."""
        df = df.sort_values([body, "seg"], kind="stable")
        ids = df[body].to_numpy(dtype=np.int64)
        cols = {c: df[c].to_numpy(dtype=float) for c in _FLOAT_COLUMNS}
        modes = df["mode"].astype(str).tolist()
        cuts = [0, *(np.flatnonzero(np.diff(ids)) + 1).tolist(), len(ids)]
        return {
            int(ids[a]): cls(**{c: v[a:b] for c, v in cols.items()}, mode=modes[a:b])
            for a, b in pairwise(cuts)
            if b > a
        }

    def index(self, t: float) -> int:
        """The segment that holds t (the last with t_start <= t; the first before it)."""
        return max(0, int(np.searchsorted(self.t_start, t, side="right")) - 1)

    def at(self, t: float) -> tuple[float, float]:
        """Position at t on the segment that holds it, clamped to the path's time span."""
        if t >= self.t_end[-1]:
            k, t = len(self.t_start) - 1, float(self.t_end[-1])
        else:
            k = self.index(t)
            t = max(t, float(self.t_start[k]))
        dt = t - float(self.t_start[k])
        return (float(self.x_start[k]) + float(self.vx[k]) * dt, float(self.y_start[k]) + float(self.vy[k]) * dt)

    def polyline(self, t0: float, t1: float) -> np.ndarray:
        """The exact path flown over [t0, t1] as an (n, 2) array: the ends and every joint between."""
        t0, t1 = max(t0, float(self.t_start[0])), min(t1, float(self.t_end[-1]))
        if t1 < t0:
            return np.empty((0, 2))
        k0, k1 = self.index(t0), self.index(t1)
        pts = [self.at(t0)]
        pts += [(float(self.x_start[k]), float(self.y_start[k])) for k in range(k0 + 1, k1 + 1)]
        pts.append(self.at(t1))
        return np.asarray(pts, dtype=float)

    @property
    def t_first(self) -> float:
        return float(self.t_start[0])

    @property
    def t_last(self) -> float:
        return float(self.t_end[-1])


@dataclass
class Paths:
    """The recorded paths of one trial of one cell, with what is known about each intruder.

    ``trial_row`` is the trials table's row (game parameters, horizon, counts); ``intruders``
    the intruders table's rows of this trial; ``events`` the event log, or None when not
    recorded.
    """

    out: Path
    cell: str
    trial: int
    trial_row: dict[str, Any]
    defenders: list[_Segments]
    intruder_segments: dict[int, _Segments]
    intruders: pd.DataFrame
    events: pd.DataFrame | None
    segment_tables: dict[str, pd.DataFrame] = field(repr=False, default_factory=dict)

    @property
    def params(self) -> GameParams:
        return GameParams(**{c: float(self.trial_row[c]) for c in GAME_COLUMNS}, check_assumption=False)

    @property
    def horizon(self) -> float:
        return float(self.trial_row["horizon"])

    def at(self, t: float) -> Positions:
        """Every body's exact position at time t (see the module's rules)."""
        t = float(t)
        if not math.isfinite(t):
            raise PathsError(f"t={t!r}: must be a finite time")
        intr = {i: s.at(t) for i, s in self.intruder_segments.items() if s.t_first <= t <= s.t_last}
        return Positions(t, [d.at(t) for d in self.defenders], intr)

    def event_times(self) -> np.ndarray:
        """Sorted distinct instants where something happens: arrivals, fates, every segment change
        of any body, and the logged events when recorded."""
        ts: list[np.ndarray] = [self.intruders["t_arrival"].to_numpy(float), self.intruders["t_end"].to_numpy(float)]
        for s in [*self.defenders, *self.intruder_segments.values()]:
            ts.append(s.t_start)
        if self.events is not None:
            ts.append(self.events["t"].to_numpy(float))
        allt = np.concatenate(ts)
        allt = allt[np.isfinite(allt) & (allt >= 0.0) & (allt <= self.horizon)]
        return np.unique(allt)

    def counts(self, t: float) -> dict[str, int]:
        """Intruders arrived by t and the fates reached by t (``in_play``: arrived, no fate yet)."""
        df = self.intruders
        arrived = df["t_arrival"].to_numpy(float) <= t
        ended = (df["t_end"].to_numpy(float) <= t) & (df["outcome"].to_numpy(str) != "active")
        out = {"arrived": int(arrived.sum())}
        for o in ("captured", "breached", "escaped"):
            out[o] = int((ended & (df["outcome"].to_numpy(str) == o)).sum())
        out["in_play"] = out["arrived"] - out["captured"] - out["breached"] - out["escaped"]
        return out


def _missing(out: Path, table: str) -> PathsError:
    return PathsError(
        f"results folder {str(out)!r} has no {table!r} table, which exact positions need: add "
        f"{table} to the scenario's `record:` list (record: [trials, intruders, defender_path, intruder_path, "
        "events]) and run it again"
    )


def _load_path_table(out: Path, table: str) -> pd.DataFrame:
    try:
        df = load(out, table)
    except FileNotFoundError as exc:
        if not out.is_dir():
            raise PathsError(str(exc)) from None
        raise _missing(out, table) from None
    return df  # load fills the columns older tables lack (defender_path.defender: 0)


def choose_cell(trials: pd.DataFrame, cell: str | None, have: set[str], out: Path) -> str:
    """The cell named by ``cell`` (a key or a unique prefix of one) among those with paths;
    None: the first such cell in the trials table's order."""
    cells = [c for c in dict.fromkeys(trials["cell"]) if c in have]
    if not cells:
        raise _missing(out, "defender_path")
    if cell is None:
        return cells[0]
    hits = [c for c in cells if c.startswith(cell)]
    if len(hits) == 1:
        return hits[0]
    labels = trials.drop_duplicates("cell").set_index("cell")
    listing = "; ".join(
        f"{c} ({labels.loc[c, 'strategy']}, w={labels.loc[c, 'weight']}, T={labels.loc[c, 'period']})" for c in cells
    )
    rule = "matches several cells" if hits else "matches no cell with recorded paths"
    raise PathsError(f"cell={cell!r}: {rule}; give a key or a unique prefix of one of: {listing}")


def load_paths(out: str | Path, cell: str | None = None, trial: int | None = None) -> Paths:
    """Read one trial's recorded paths (``cell`` None: the first cell; ``trial`` None: its lowest
    recorded trial). Raises `PathsError` naming what is missing or unknown."""
    root = Path(out)
    dp = _load_path_table(root, "defender_path")
    ip = _load_path_table(root, "intruder_path")
    trials = load(root, "trials")
    c = choose_cell(trials, cell, set(dp["cell"]) & set(ip["cell"]), root)
    dp, ip = dp[dp["cell"] == c], ip[ip["cell"] == c]
    have = sorted(set(dp["trial"]) & set(ip["trial"]))
    if trial is None:
        trial = int(have[0])
    elif trial not in have:
        raise PathsError(f"trial={trial!r}: cell {c} has paths for trials {have[0]}..{have[-1]} ({len(have)} of them)")
    dp, ip = dp[dp["trial"] == trial], ip[ip["trial"] == trial]
    row = trials[(trials["cell"] == c) & (trials["trial"] == trial)]
    intr = load(root, "intruders")
    intr = intr[(intr["cell"] == c) & (intr["trial"] == trial)].sort_values("intruder").reset_index(drop=True)
    try:
        ev = load(root, "events")
        events: pd.DataFrame | None = ev[(ev["cell"] == c) & (ev["trial"] == trial)].reset_index(drop=True)
    except FileNotFoundError:
        events = None
    by_defender = _Segments.split(dp, "defender")
    defenders = [by_defender[k] for k in sorted(by_defender)]
    segs = _Segments.split(ip, "intruder")
    return Paths(
        root,
        c,
        int(trial),
        {str(k): v for k, v in row.iloc[0].to_dict().items()},
        defenders,
        segs,
        intr,
        events,
        {"defender_path": dp.reset_index(drop=True), "intruder_path": ip.reset_index(drop=True)},
    )


def positions(out: str | Path, cell: str | None, trial: int | None, t: float) -> Positions:
    """Every body's exact position at time t in one trial of a run (see `load_paths`, `Paths.at`)."""
    return load_paths(out, cell, trial).at(t)
