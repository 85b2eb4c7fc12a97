"""A frame of the arena for ``render_mode="rgb_array"``: matplotlib's Agg canvas, no pyplot.

Draws the game's state at the current time: the target disc, the spawn circle (outer edge of
the TSR), each intruder with its sensing disc (grey once out of its radial run), each defender
(the one deciding in red) with a line to its target.
"""

from __future__ import annotations

import math

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Circle
from numpy.typing import NDArray

from tdsim.engine import Game
from tdsim.engine.bodies import RADIAL


def draw_frame(game: Game, now: float, deciding: int | None = None, pixels: int = 480) -> NDArray[np.uint8]:
    """An RGB frame (pixels x pixels x 3, uint8) of ``game`` at time ``now``."""
    p = game.p
    r_spawn = p.spawn_radius
    dpi = 100
    fig = Figure(figsize=(pixels / dpi, pixels / dpi), dpi=dpi)
    canvas = FigureCanvasAgg(fig)
    ax = fig.add_axes((0.0, 0.0, 1.0, 1.0))
    lim = 1.1 * (r_spawn + p.sensing_radius)
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_aspect("equal")
    ax.axis("off")
    ax.add_patch(Circle((0.0, 0.0), p.target_radius, color="#f4c7c3", zorder=1))
    ax.add_patch(Circle((0.0, 0.0), r_spawn, fill=False, color="#888888", linestyle="--", zorder=1))
    for it in game.alive.values():
        x, y = it.pos(now)
        colour = "#1f77b4" if it.state == RADIAL else "#7f7f7f"
        ax.add_patch(Circle((x, y), it.p.sensing_radius, fill=False, color=colour, alpha=0.4, zorder=2))
        ax.plot([x], [y], "o", color=colour, markersize=4, zorder=3)
    for d in game.defenders:
        xd, yd = d.pos(now)
        colour = "#d62728" if d.id == deciding else "#2ca02c"
        if d.target >= 0 and d.target in game.alive:
            tx, ty = game.alive[d.target].pos(now)
            ax.plot([xd, tx], [yd, ty], "-", color=colour, linewidth=0.8, zorder=3)
        ax.plot([xd], [yd], "s", color=colour, markersize=6, zorder=4)
    ax.text(-lim * 0.95, lim * 0.88, f"t = {now:.2f}" if math.isfinite(now) else "t = ?", fontsize=9)
    canvas.draw()
    frame = np.asarray(canvas.buffer_rgba())[:, :, :3].copy()
    return frame
