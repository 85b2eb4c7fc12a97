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
    ) -> tuple[dict[str, dict[str, list[Any]]], dict[str, Any]]:
        """(tables, the trials row) at the horizon; active intruders are closed there."""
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
                for k, (t0, t1, x0, y0, x1, y1, vx, vy, mode, dfd) in enumerate(segs):
                    for col, v in zip(
                        ("intruder", "seg", "t_start", "t_end", "x_start", "y_start", "x_end", "y_end"),
                        (it.id, k, t0, t1, x0, y0, x1, y1),
                        strict=True,
                    ):
                        ipath[col].append(v)
                    ipath["vx"].append(vx)
                    ipath["vy"].append(vy)
                    ipath["mode"].append(mode)
                    ipath["defender"].append(dfd)
        n = len(intruders)
        trial = {"horizon": horizon, **outcome_counts(counts, n), **counters}
        out: dict[str, dict[str, list[Any]]] = {}
        out["trials"] = _with_labels(labels, {k: [v] for k, v in trial.items()}, 1)
        out["intruders"] = _with_labels(labels, intr, n)
        if self.record_path:
            path: dict[str, list[Any]] = {k: [] for k in column_names("defender_path")}
            for d in defenders:
                for i, (leg, m, tg) in enumerate(d.flown):
                    path["defender"].append(d.id)
                    path["seg"].append(i)
                    path["t_start"].append(leg.t0)
                    path["t_end"].append(leg.t1)
                    path["x_start"].append(leg.x0)
                    path["y_start"].append(leg.y0)
                    path["x_end"].append(leg.x1)
                    path["y_end"].append(leg.y1)
                    vx, vy = leg.velocity
                    path["vx"].append(vx)
                    path["vy"].append(vy)
                    path["mode"].append(m)
                    path["target"].append(tg)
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
