"""The trial's records: the event log, flown paths, and the result tables built from `schema`.

Rows are appended as the game runs (only for the tables the options ask for); ``tables``
assembles columns in the one schema's order (`tdsim.engine.schema`).
"""

from __future__ import annotations

from typing import Any

from tdsim.engine.bodies import DONE, Defender, Intruder
from tdsim.engine.schema import column_names
from tdsim.engine.specification import OUTCOMES, outcome_counts
from tdsim.model.engagement import Leg
from tdsim.model.geometry import Point


class Recorder:
    """Collects one trial's rows. ``events`` is None unless the event log is recorded."""

    __slots__ = ("events", "n_events", "record_intruder_path", "record_path")

    def __init__(self, record_events: bool, record_path: bool, record_intruder_path: bool) -> None:
        self.events: dict[str, list[Any]] | None = {k: [] for k in column_names("events")} if record_events else None
        self.n_events = 0
        self.record_path = record_path
        self.record_intruder_path = record_intruder_path

    def log(self, t: float, kind: str, intruder: int, defender: int, xy: Point) -> None:
        self.n_events += 1
        ev = self.events
        if ev is not None:
            ev["t"].append(t)
            ev["kind"].append(kind)
            ev["intruder"].append(intruder)
            ev["defender"].append(defender)
            ev["x"].append(xy[0])
            ev["y"].append(xy[1])

    @staticmethod
    def close_flown(d: Defender, now: float) -> None:
        """Append the part of ``d``'s current legs flown before ``now`` to its path record."""
        for leg, (m, tg) in zip(d.legs, d.leg_modes, strict=True):
            if leg.t0 >= now:
                break
            if leg.t1 > leg.t0:
                t1 = min(leg.t1, now)
                x1, y1 = leg.position(t1)
                d.flown.append((Leg(leg.t0, t1, leg.x0, leg.y0, x1, y1, leg.vx, leg.vy), m, tg))
        last = d.legs[-1]
        if now > last.t1:
            d.flown.append((Leg(last.t1, now, last.x1, last.y1, last.x1, last.y1), "hold", -1))

    def tables(
        self,
        horizon: float,
        intruders: list[Intruder],
        defenders: list[Defender],
        counters: dict[str, Any],
        labels: dict[str, Any],
        table_only: dict[str, Any] | None = None,
    ) -> tuple[dict[str, dict[str, list[Any]]], dict[str, Any]]:
        """(tables, the trials row) at the horizon; active intruders are closed there.

        ``table_only``: trials columns written after the labels but kept out of the summary.
        """
        counts = dict.fromkeys(OUTCOMES, 0)
        intr: dict[str, list[Any]] = {k: [] for k in column_names("intruders")}
        ipath: dict[str, list[Any]] = {k: [] for k in column_names("intruder_path")}
        for it in intruders:
            if it.state != DONE:
                it.x_end, it.y_end = it.pos(horizon)
                it.t_end = horizon
                it.outcome = "active"
            counts[it.outcome] += 1
            intr["intruder"].append(it.id)
            intr["t_arrival"].append(it.t_arrival)
            intr["theta_arrival"].append(it.theta)
            intr["outcome"].append(it.outcome)
            intr["t_end"].append(it.t_end)
            intr["x_end"].append(it.x_end)
            intr["y_end"].append(it.y_end)
            intr["t_sensed"].append(it.t_sensed)
            intr["t_engaged"].append(it.t_engaged)
            intr["captured_by"].append(it.captured_by)
            intr["speed_ratio"].append(it.p.speed_ratio)
            intr["sensing_radius"].append(it.p.sensing_radius)
            if it.path is not None:
                segs = it.path if it.state == DONE else [*it.path, it.segment_to(horizon)]
                for k, seg in enumerate(segs):
                    _append_row(ipath, (it.id, k, *seg))
        n = len(intruders)
        trial = {"horizon": horizon, **outcome_counts(counts, n), **counters}
        out: dict[str, dict[str, list[Any]]] = {}
        row = {**(table_only or {}), **trial}  # schema order: labels, table-only columns, then the counts
        out["trials"] = _with_labels(labels, {k: [v] for k, v in row.items()}, 1)
        out["intruders"] = _with_labels(labels, intr, n)
        if self.record_path:
            path: dict[str, list[Any]] = {k: [] for k in column_names("defender_path")}
            for d in defenders:
                for i, (leg, m, tg) in enumerate(d.flown):
                    vx, vy = leg.velocity
                    _append_row(path, (d.id, i, leg.t0, leg.t1, leg.x0, leg.y0, leg.x1, leg.y1, vx, vy, m, tg))
            out["defender_path"] = _with_labels(labels, path, len(path["seg"]))
        if self.record_intruder_path:
            out["intruder_path"] = _with_labels(labels, ipath, len(ipath["seg"]))
        if self.events is not None:
            out["events"] = _with_labels(labels, self.events, len(self.events["t"]))
        return out, trial


def _with_labels(labels: dict[str, Any], cols: dict[str, list[Any]], n: int) -> dict[str, list[Any]]:
    out = {k: [v] * n for k, v in labels.items()}
    out.update(cols)
    return out


def _append_row(columns: dict[str, list[Any]], values: tuple[Any, ...]) -> None:
    """Append one row to columnar lists whose keys are in the row's (the schema's) order."""
    for column, v in zip(columns.values(), values, strict=True):
        column.append(v)
