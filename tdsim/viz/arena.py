"""The arena drawn under Figs. 2, 3 and 6: target disc, target-sensing region (TSR) annulus, capture circle."""

from __future__ import annotations

from typing import Any

from matplotlib.axes import Axes
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Wedge

from tdsim.model.params import GameParams
from tdsim.viz.style import CAPTURE_CIRCLE_COLOUR, TARGET_FACE, TSR_EDGE, TSR_FACE


def _draw_arena(ax: Axes, p: GameParams, *, capture_circle: bool = True) -> list[Any]:
    """Target disc, TSR annulus and boundary, capture circle; returns legend handles."""
    rt, rs = p.target_radius, p.spawn_radius
    ax.add_patch(
        Wedge(
            (0, 0),
            rs,
            0,
            360,
            width=rs - rt,
            facecolor=TSR_FACE,
            edgecolor="none",
            alpha=0.45,
            zorder=0,
        )
    )
    ax.add_patch(Circle((0, 0), rt, facecolor=TARGET_FACE, edgecolor="#3d8b3d", lw=1.0, alpha=0.8, zorder=1))
    ax.add_patch(Circle((0, 0), rs, facecolor="none", edgecolor=TSR_EDGE, lw=1.4, zorder=1))
    handles: list[Any] = [
        Line2D([], [], marker="o", ls="none", ms=9, mfc=TARGET_FACE, mec="#3d8b3d", label="target"),
        Line2D([], [], color=TSR_EDGE, lw=1.4, label="TSR boundary"),
    ]
    if capture_circle:
        ax.add_patch(
            Circle(
                (0, 0),
                p.capture_radius,
                facecolor="none",
                edgecolor=CAPTURE_CIRCLE_COLOUR,
                lw=2.0,
                zorder=2,
            )
        )
        handles.append(Line2D([], [], color=CAPTURE_CIRCLE_COLOUR, lw=2.0, label="capture circle"))
    ax.plot([0], [0], marker="+", color="0.3", ms=6, zorder=3)
    ax.set_aspect("equal")
    return handles
