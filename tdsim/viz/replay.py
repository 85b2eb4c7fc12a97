"""The replay page: one self-contained HTML file that plays one trial in the browser.

The page (``replay_page.html``, package data) embeds the trial's recorded segments as JSON and
draws the game on a canvas by evaluating them exactly at the clock's time, with the rules of
`tdsim.analysis.positions` (same formula, same doubles: JSON numbers round-trip exactly). No
server, no network: it opens with ``file://``. ``#t=12.5`` in the URL opens it at that time.
At every drawn time it writes ``{"t": ..., "defenders": [[x, y], ...], "intruders": {"id":
[x, y], ...}}`` into ``<output id="state">``, what it drew into ``<output id="drawn">`` (``{"t": ...,
"intruders": {"id": {"glyph": "dot", "xy": [x, y], "px": [X, Y]}}, "fates": {"id": {"glyph":
"cross" | "ring" | "square", "fate": ..., "xy": ..., "px": ...}}}``: a live intruder is a filled
dot, a recent breach a ring, a capture a cross, an escape a square; ``px`` in canvas pixels;
with ``#probe=1`` also ``row``, the canvas' RGB pixels through the centre, 6 either side) and
any script error into ``<output id="errors">``.

The capturable set of the defender (a toggle) is the paper's straight-reach set, Eq. (6)-(8)
(`geometry.max_angular_separation`), tabulated here on a grid of defender and intruder radii
and interpolated linearly in the defender's radius by the page: a drawing aid, not an exact
boundary.
"""

from __future__ import annotations

import json
import math
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from tdsim.analysis.positions import Paths, load_paths
from tdsim.model import geometry as geo
from tdsim.model.params import GameParams

__all__ = ["capturable_grid", "replay_payload", "write_replay"]

INTRUDER_MODE_CODES = ("radial", "capture_run", "breach_run", "escape_run")
"""The page's codes for ``intruder_path.mode`` (by index; an unknown mode gets the next code)."""

_GRID_DEFENDER_RADII = 19
_GRID_INTRUDER_RADII = 28
_GRID_SAMPLES = 513


def capturable_grid(p: GameParams) -> dict[str, Any]:
    """theta_max(r_D, r_A) on a grid: ``rd`` (defender radii), ``ra`` (intruder radii) and
    ``theta[i][j]`` for rd[i], ra[j] (None where nothing is capturable)."""
    lo = p.surface_radial_range[0]
    rd = np.linspace(0.0, p.spawn_radius, _GRID_DEFENDER_RADII)
    ra = np.linspace(lo, p.spawn_radius, _GRID_INTRUDER_RADII)
    theta = [[geo.max_angular_separation(p, float(d), float(a), samples=_GRID_SAMPLES) for a in ra] for d in rd]
    return {"rd": rd.tolist(), "ra": ra.tolist(), "theta": theta}


def _num(v: Any) -> float | None:
    x = float(v)
    return x if math.isfinite(x) else None


def _columns(seg: Any, modes: dict[str, int]) -> dict[str, list[Any]]:
    return {
        "t0": seg.t_start.tolist(),
        "t1": seg.t_end.tolist(),
        "x0": seg.x_start.tolist(),
        "y0": seg.y_start.tolist(),
        "vx": seg.vx.tolist(),
        "vy": seg.vy.tolist(),
        "mode": [modes.setdefault(m, len(modes)) for m in seg.mode],
    }


def replay_payload(paths: Paths) -> dict[str, Any]:
    """What the page embeds: the game, the segments (columnar), the intruders' facts, the
    event times and the capturable-set grid."""
    p = paths.params
    row = paths.trial_row
    dmodes: dict[str, int] = {}
    defenders = [_columns(d, dmodes) for d in paths.defenders]
    imodes = {m: i for i, m in enumerate(INTRUDER_MODE_CODES)}
    segs: dict[str, list[Any]] = {k: [] for k in ("t0", "t1", "x0", "y0", "vx", "vy", "mode")}
    first, last = [], []
    ids = sorted(paths.intruder_segments)
    facts = paths.intruders.set_index("intruder").reindex(ids)
    for i in ids:
        cols = _columns(paths.intruder_segments[i], imodes)
        first.append(len(segs["t0"]))
        for k, v in cols.items():
            segs[k].extend(v)
        last.append(len(segs["t0"]) - 1)

    def fact(name: str) -> list[Any]:
        if name not in facts.columns:
            return [None] * len(ids)
        return [_num(v) for v in facts[name].to_numpy(dtype=float)]

    intruders = {
        "id": ids,
        "first": first,
        "last": last,
        "t_arrival": fact("t_arrival"),
        "t_end": fact("t_end"),
        "t_sensed": fact("t_sensed"),
        "t_engaged": fact("t_engaged"),
        "captured_by": fact("captured_by"),
        "outcome": [str(v) for v in facts["outcome"].tolist()],
    }
    weight = _num(row["weight"])
    return {
        "title": f"{row['scenario']} · cell {paths.cell} · trial {paths.trial}",
        "labels": {
            "scenario": str(row["scenario"]),
            "cell": paths.cell,
            "trial": paths.trial,
            "strategy": str(row["strategy"]),
            "weight": weight,
            "period": _num(row["period"]),
            "arrivals": str(row.get("arrivals", "")),
            "planner": str(row.get("planner", "")),
        },
        "game": {
            "target_radius": p.target_radius,
            "sensing_radius": p.sensing_radius,
            "tsr_width": p.tsr_width,
            "speed_ratio": p.speed_ratio,
            "spawn_radius": p.spawn_radius,
            "capture_radius": p.capture_radius,
            "guaranteed_radius": p.guaranteed_radius,
        },
        "horizon": paths.horizon,
        "defenders": defenders,
        "defender_modes": list(dmodes),
        "intruder_modes": list(imodes),
        "segments": segs,
        "intruders": intruders,
        "event_times": paths.event_times().tolist(),
        "capturable": capturable_grid(p),
    }


def _template() -> str:
    return resources.files("tdsim.viz").joinpath("replay_page.html").read_text(encoding="utf-8")


def render_page(payload: dict[str, Any]) -> str:
    """The page's HTML with the payload inlined (``</`` escaped so no string can end the script)."""
    data = json.dumps(payload, allow_nan=False, separators=(",", ":")).replace("</", "<\\/")
    title = str(payload["title"]).replace("&", "&amp;").replace("<", "&lt;")
    page = _template()
    if "/*TDSIM_DATA*/null" not in page:
        raise RuntimeError("replay_page.html lost its data placeholder /*TDSIM_DATA*/null")
    return page.replace("__TDSIM_TITLE__", title).replace("/*TDSIM_DATA*/null", data)


def write_replay(out: str | Path, dest: str | Path, cell: str | None = None, trial: int | None = None) -> Path:
    """Write the replay page of one trial (``cell``/``trial`` as in `load_paths`) to ``dest``."""
    paths = load_paths(out, cell, trial)
    target = Path(dest)
    target.parent.mkdir(parents=True, exist_ok=True)
    target.write_text(render_page(replay_payload(paths)), encoding="utf-8")
    return target
