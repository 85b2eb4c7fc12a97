"""A small hand-made game written as result tables, for the position, animation and replay tests.

Paper parameters (r_T = 4, rho_A = 1, rho_T = 5, nu = 0.75), horizon 20, one defender:

* intruder 0 (t = 0, angle 0): radial to (4.5, 0) at t = 6, where the defender at (4.5, 1) engages
  it; capture run at 0.75 toward 100 degrees, captured at t = 8 where the defender's chase ends.
* intruder 1 (t = 2, angle 90 degrees): radial all the way, breaches at t = 2 + 5/0.75 at (0, 4).
* intruder 2 (t = 4, angle 180 degrees): radial to t = 7, then a breach run to the target's edge.
* intruder 3 (t = 6, angle -90 degrees): radial to t = 8, then an escape run to the TSR boundary.
* intruder 4 (t = 16, angle 45 degrees): radial, split by a contact at t = 18 (resumed radial run),
  active at the horizon.
* intruder 5 (t = 18, angle 135 degrees): radial, active at the horizon.

The events table logs each body's position at each event as the engine does (arrival, sensed
and fates at the intruder, engaged and epochs at the defender, plan at the planned point).
Times and points are exact by construction: each segment's end is its start plus velocity
times duration, computed once, and the next segment starts there.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from tdsim.engine.schema import COLUMNS
from tdsim.io.records import to_arrow, write_atomic

NU = 0.75
RT, RHO_A, RHO_T = 4.0, 1.0, 5.0
RS = RT + RHO_T
HORIZON = 20.0
CELL = "synthetic0cell"
LABELS: dict[str, Any] = {
    "scenario": "synthetic",
    "cell": CELL,
    "strategy": "weighted_distance",
    "weight": 0.25,
    "period": 2.0,
    "trial": 0,
}


class _Body:
    """Builds joined constant-velocity segments."""

    def __init__(self, t: float, x: float, y: float) -> None:
        self.t, self.x, self.y = t, x, y
        self.rows: list[dict[str, Any]] = []

    def go(self, t1: float, vx: float, vy: float, mode: str, other: int) -> tuple[float, float]:
        dt = t1 - self.t
        x1, y1 = self.x + vx * dt, self.y + vy * dt
        self.rows.append(
            {
                "seg": len(self.rows),
                "t_start": self.t,
                "t_end": t1,
                "x_start": self.x,
                "y_start": self.y,
                "x_end": x1,
                "y_end": y1,
                "vx": vx,
                "vy": vy,
                "mode": mode,
                "other": other,
            }
        )
        self.t, self.x, self.y = t1, x1, y1
        return x1, y1

    def toward(self, t1: float, x: float, y: float, mode: str, other: int) -> tuple[float, float]:
        dt = t1 - self.t
        return self.go(t1, (x - self.x) / dt, (y - self.y) / dt, mode, other)

    def radial(self, t1: float, theta: float, mode: str = "radial") -> tuple[float, float]:
        return self.go(t1, -NU * math.cos(theta), -NU * math.sin(theta), mode, -1)

    def at_speed(self, x: float, y: float, mode: str, other: int) -> tuple[float, float]:
        """A run at the intruder's speed to (x, y); its duration follows from the distance."""
        d = math.hypot(x - self.x, y - self.y)
        t1 = self.t + d / NU
        return self.go(t1, NU * (x - self.x) / d, NU * (y - self.y) / d, mode, other)


def game() -> dict[str, dict[str, list[Any]]]:
    """The tables' own columns (labels excluded) of the hand-made game."""
    events: list[tuple[float, str, int, int, float, float]] = []
    intruders: list[dict[str, Any]] = []
    ipath: list[dict[str, Any]] = []

    def spawn(i: int, t: float, theta: float) -> _Body:
        b = _Body(t, RS * math.cos(theta), RS * math.sin(theta))
        events.append((t, "arrival", i, -1, b.x, b.y))
        return b

    def done(i: int, b: _Body, t_arr: float, theta: float, outcome: str, sensed: float, engaged: float) -> None:
        for r in b.rows:
            ipath.append({"intruder": i, **{k: v for k, v in r.items() if k != "other"}, "defender": r["other"]})
        if outcome != "active":
            events.append((b.t, outcome, i, 0 if outcome == "captured" else -1, b.x, b.y))
        intruders.append(
            {
                "intruder": i,
                "t_arrival": t_arr,
                "theta_arrival": theta,
                "outcome": outcome,
                "t_end": b.t,
                "x_end": b.x,
                "y_end": b.y,
                "t_sensed": sensed,
                "t_engaged": engaged,
                "captured_by": 0 if outcome == "captured" else -1,
                "speed_ratio": NU,
                "sensing_radius": RHO_A,
            }
        )

    d = _Body(0.0, 0.0, 0.0)
    events.append((0.0, "epoch", -1, 0, 0.0, 0.0))
    d.toward(4.0, 2.5, 1.0, "idle", -1)
    events.append((4.0, "epoch", 0, 0, d.x, d.y))
    events.append((4.0, "plan", 0, 0, 4.5, 1.0))
    d.go(6.0, 1.0, 0.0, "engage", 0)
    # intruder 0: radial to (4.5, 0), then its capture run toward 100 degrees; the defender chases
    a = spawn(0, 0.0, 0.0)
    a.radial(6.0, 0.0)
    events.append((6.0, "sensed", 0, 0, a.x, a.y))
    events.append((6.0, "engaged", 0, 0, d.x, d.y))
    th = math.radians(100.0)
    cx, cy = a.go(8.0, NU * math.cos(th), NU * math.sin(th), "capture_run", 0)
    d.toward(8.0, cx, cy, "chase", 0)
    done(0, a, 0.0, 0.0, "captured", 6.0, 6.0)
    events.append((8.0, "epoch", -1, 0, d.x, d.y))
    d.go(HORIZON, 0.0, 0.0, "hold", -1)
    # intruder 1: radial breach
    b1 = spawn(1, 2.0, math.pi / 2)
    b1.radial(2.0 + RHO_T / NU, math.pi / 2)
    done(1, b1, 2.0, math.pi / 2, "breached", math.nan, math.nan)
    # intruder 2: radial, then a breach run to the target's edge at 200 degrees
    b2 = spawn(2, 4.0, math.pi)
    b2.radial(7.0, math.pi)
    events.append((7.0, "sensed", 2, 0, b2.x, b2.y))
    e = math.radians(200.0)
    b2.at_speed(RT * math.cos(e), RT * math.sin(e), "breach_run", 0)
    done(2, b2, 4.0, math.pi, "breached", 7.0, math.nan)
    # intruder 3: radial, then an escape run to the TSR boundary
    b3 = spawn(3, 6.0, -math.pi / 2)
    b3.radial(8.0, -math.pi / 2)
    events.append((8.0, "sensed", 3, 0, b3.x, b3.y))
    b3.at_speed(3.0, -math.sqrt(RS**2 - 9.0), "escape_run", 0)
    done(3, b3, 6.0, -math.pi / 2, "escaped", 8.0, math.nan)
    # intruder 4: radial, a contact at t = 18 splits it (resumed radial run), active at the horizon
    b4 = spawn(4, 16.0, math.pi / 4)
    b4.radial(18.0, math.pi / 4)
    events.append((18.0, "sensed", 4, 0, b4.x, b4.y))
    b4.radial(HORIZON, math.pi / 4)
    done(4, b4, 16.0, math.pi / 4, "active", 18.0, math.nan)
    b5 = spawn(5, 18.0, 3 * math.pi / 4)
    b5.radial(HORIZON, 3 * math.pi / 4)
    done(5, b5, 18.0, 3 * math.pi / 4, "active", math.nan, math.nan)

    events.sort(key=lambda e: e[0])
    dpath = [{"defender": 0, **{k: v for k, v in r.items() if k != "other"}, "target": r["other"]} for r in d.rows]
    outcomes = [r["outcome"] for r in intruders]
    trial = {
        "seed": 1,
        "planner": "safe",
        "replan": "capture",
        "arrivals": "periodic(T=2)",
        "target_radius": RT,
        "sensing_radius": RHO_A,
        "tsr_width": RHO_T,
        "speed_ratio": NU,
        "team_size": 1,
        "assignment": "independent",
        "contact": "pair",
        "horizon": HORIZON,
        "n_arrived": len(intruders),
        "n_captured": outcomes.count("captured"),
        "n_breached": outcomes.count("breached"),
        "n_escaped": outcomes.count("escaped"),
        "n_active": outcomes.count("active"),
        "capture_fraction": outcomes.count("captured") / len(intruders),
        "plan_deviations": 0,
        "events": len(events),
        "epochs": 3,
        "solves": 1,
        "wall_seconds": 0.0,
    }
    ev_cols = ("t", "kind", "intruder", "defender", "x", "y")
    return {
        "trials": {k: [v] for k, v in trial.items()},
        "intruders": _columns("intruders", sorted(intruders, key=lambda r: r["intruder"])),
        "defender_path": _columns("defender_path", dpath),
        "intruder_path": _columns("intruder_path", ipath),
        "events": {c: [e[i] for e in events] for i, c in enumerate(ev_cols)},
    }


def _columns(table: str, rows: list[dict[str, Any]]) -> dict[str, list[Any]]:
    return {name: [r[name] for r in rows] for name, _ in COLUMNS[table]}


def write(out: Path, tables: dict[str, dict[str, list[Any]]] | None = None, skip: tuple[str, ...] = ()) -> Path:
    """Write the game (or ``tables``, same shape) as a run's output folder; ``skip`` leaves tables out."""
    for name, cols in (tables or game()).items():
        if name in skip:
            continue
        n = len(next(iter(cols.values())))
        full = {**{k: [v] * n for k, v in LABELS.items()}, **cols}
        write_atomic(to_arrow(name, full), out / name / "part-0.parquet")
    return out
