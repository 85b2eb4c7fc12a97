"""Animations of one trial (GIF with Pillow, MP4 through an ffmpeg), drawn exactly at each frame.

Each frame is the game at one instant, drawn from the recorded segments (`analysis.positions`'
rules): the target, the TSR, the capture circle, the guaranteed radius (Lemma 2), each body at
its exact position with its trail (the exact path flown over the last ``trail`` time units),
every intruder's sensing disc, fate markers (fading over the trail's span; a live intruder is a
dot, a breach a ring, a capture a cross, an escape a square), the clock, the counts and a legend
below the arena. `snapshot` draws the same picture at one instant as a PNG, so frame k of an
animation is ``snapshot`` at its time.

Frame k shows time ``start + k * speed / fps`` for k = 0 .. floor((end - start) fps / speed):
``speed`` is game time per second of video. Figures are bare `matplotlib.figure.Figure`
objects on the Agg canvas (pyplot is never touched).
"""

from __future__ import annotations

import math
import shutil
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle

from tdsim.analysis.positions import Paths, load_paths
from tdsim.viz.arena import _draw_arena
from tdsim.viz.style import DEFENDER_COLOUR

__all__ = ["AnimateError", "Scene", "animate", "find_ffmpeg", "frame_times", "snapshot"]

INTRUDER_COLOURS = (
    "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#bcbd22", "#17becf", "#000000", "#7f7f00",
)  # fmt: skip
"""By intruder id; no blue (the defender's colour) and no grey (the capture circle's), as on the replay page."""
FATE_MARKERS = {"captured": "x", "breached": "o", "escaped": "s"}
HOLLOW_FATES = frozenset({"breached"})
"""Fates drawn as an outline only: a breach is a ring, never the filled dot of a live intruder."""
GUARANTEED_COLOUR = "0.45"
GUARANTEED_STYLE = (0, (1.5, 2.5))
MAX_GIF_FRAMES = 3000
"""A GIF holds every frame in memory before it is written; longer windows go to MP4 or get shorter."""
SIZE_INCHES = (6.4, 7.8)
ARENA_BOX = (0.02, 0.155, 0.96, 0.795)
"""The arena's axes in figure fractions; the legend fills the strip below it."""
DPI = 100


class AnimateError(ValueError):
    """An animation request that cannot be met (options, file type, no ffmpeg for MP4)."""


def default_trail(paths: Paths) -> float:
    """Two radial crossings of the TSR: long enough to show where an intruder came from."""
    p = paths.params
    return 2.0 * p.tsr_width / p.speed_ratio


def frame_times(start: float, end: float, fps: float, speed: float) -> np.ndarray:
    """The instants of the frames: start + k speed / fps, k = 0 .. floor((end - start) fps / speed)."""
    for name, v in (("fps", fps), ("speed", speed)):
        if not (math.isfinite(v) and v > 0):
            raise AnimateError(f"--{name}={v!r}: must be a positive number")
    if not (math.isfinite(start) and math.isfinite(end) and end >= start):
        raise AnimateError(f"--start={start!r}, --end={end!r}: need finite times with start <= end")
    n = math.floor((end - start) * fps / speed * (1.0 + 1e-12)) + 1
    return start + np.arange(n) * (speed / fps)


class Scene:
    """The picture of one trial at one instant, redrawn in place for each frame."""

    def __init__(self, paths: Paths, *, trail: float | None = None) -> None:
        self.paths = paths
        self.trail = default_trail(paths) if trail is None else float(trail)
        self.fig = Figure(figsize=SIZE_INCHES, dpi=DPI)
        FigureCanvasAgg(self.fig)
        self.ax = self.fig.add_axes(ARENA_BOX)  # fixed: a layout engine would cost a pass per frame
        self._dynamic: list[Any] = []
        self._static()

    def _static(self) -> None:
        ax, p, row = self.ax, self.paths.params, self.paths.trial_row
        handles = _draw_arena(ax, p)  # the trajectory figure's target, TSR and capture circle
        if p.guaranteed_radius > 0:
            ax.add_patch(
                Circle(
                    (0, 0), p.guaranteed_radius, fill=False, ec=GUARANTEED_COLOUR, lw=1.2, ls=GUARANTEED_STYLE, zorder=2
                )
            )
            handles.append(
                Line2D(
                    [], [], color=GUARANTEED_COLOUR, lw=1.2, ls=GUARANTEED_STYLE, label="guaranteed radius (Lemma 2)"
                )
            )
        self._legend(handles)
        lim = 1.06 * p.spawn_radius
        ax.set_xlim(-lim, lim)
        ax.set_ylim(-lim, lim)
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
        w = row.get("weight")
        wtxt = "" if w is None or (isinstance(w, float) and math.isnan(w)) else f", w = {float(w):g}"
        ax.set_title(
            f"{row['scenario']}: {row['strategy']}{wtxt}, {row.get('arrivals', '')}, trial {self.paths.trial}",
            fontsize=10,
        )
        self.clock = ax.text(
            0.01, 0.99, "", transform=ax.transAxes, ha="left", va="top", fontsize=10, family="monospace"
        )
        self.tally = ax.text(0.01, 0.01, "", transform=ax.transAxes, ha="left", va="bottom", fontsize=8.5)

    def _legend(self, arena: list[Any]) -> None:
        grey = "0.35"
        bodies = [
            Line2D([], [], color=DEFENDER_COLOUR, lw=2.0, marker="o", mec="k", ms=7, label="defender (trail)"),
            Line2D([], [], color=grey, lw=1.2, marker="o", ms=5, label="intruder in play (trail)"),
            Line2D([], [], color=grey, lw=0.8, ls=(0, (4, 3)), label="its sensing disc"),
            Line2D([], [], color=grey, marker="x", mew=2.0, ms=7, ls="none", label="captured"),
            Line2D([], [], color=grey, marker="o", mfc="none", mew=1.8, ms=7, ls="none", label="breached"),
            Line2D([], [], color=grey, marker="s", ms=6, ls="none", label="escaped"),
        ]
        self.legend = self.fig.legend(
            handles=[*bodies, *arena],
            loc="lower center",
            bbox_to_anchor=(0.5, 0.005),
            ncols=3,
            fontsize=8.5,
            frameon=False,
            title=f"fates fade over {self.trail:.3g} time units",
            title_fontsize=8.5,
        )

    def draw(self, t: float, clock_decimals: int = 2) -> None:
        """Redraw every moving part at time t (exact positions and paths)."""
        for a in self._dynamic:
            a.remove()
        self._dynamic = []
        ax, paths, trail = self.ax, self.paths, self.trail
        rho = paths.params.sensing_radius
        pos = paths.at(t)
        lines, colours, dots, dot_colours = [], [], [], []
        fates: dict[str, tuple[list[tuple[float, float]], list[str], list[float]]] = {
            k: ([], [], []) for k in FATE_MARKERS
        }
        outcome = dict(zip(paths.intruders["intruder"].tolist(), paths.intruders["outcome"].tolist(), strict=True))
        for i, seg in paths.intruder_segments.items():
            colour = INTRUDER_COLOURS[i % len(INTRUDER_COLOURS)]
            if i in pos.intruders:
                lines.append(seg.polyline(t - trail, t))
                colours.append(colour)
                dots.append(pos.intruders[i])
                dot_colours.append(colour)
                self._dynamic.append(
                    ax.add_patch(Circle(pos.intruders[i], rho, fill=False, ec=colour, lw=0.8, ls=(0, (4, 3))))
                )
            elif seg.t_last < t <= seg.t_last + trail and outcome.get(i) in FATE_MARKERS:
                ends, cs, ages = fates[str(outcome[i])]
                ends.append(seg.at(seg.t_last))
                cs.append(colour)
                ages.append((t - seg.t_last) / trail)
        if lines:
            self._dynamic.append(ax.add_collection(LineCollection(lines, colors=colours, linewidths=1.2, alpha=0.8)))
            at = np.asarray(dots)
            self._dynamic.append(ax.scatter(at[:, 0], at[:, 1], s=22, c=dot_colours, zorder=5))
        for kind, (xy_list, cs, ages) in fates.items():
            if xy_list:
                xy = np.asarray(xy_list)
                alpha = 1.0 - 0.7 * np.asarray(ages)
                rgba = [(*_rgb(c), a) for c, a in zip(cs, alpha, strict=True)]
                mk = FATE_MARKERS[kind]
                if kind in HOLLOW_FATES:
                    dots_kw: dict[str, Any] = {"facecolors": "none", "edgecolors": rgba, "linewidths": 1.8}
                else:
                    dots_kw = {"c": rgba, "linewidths": 2.0 if mk == "x" else 0.8}
                self._dynamic.append(ax.scatter(xy[:, 0], xy[:, 1], s=42, marker=mk, zorder=6, **dots_kw))
        for d, seg in enumerate(paths.defenders):
            tr = seg.polyline(t - trail, t)
            (ln,) = ax.plot(tr[:, 0], tr[:, 1], color=DEFENDER_COLOUR, lw=2.0, alpha=0.9, zorder=7)
            x, y = pos.defenders[d]
            (pt,) = ax.plot([x], [y], "o", color=DEFENDER_COLOUR, mec="k", ms=8, zorder=8)
            self._dynamic += [ln, pt]
        c = paths.counts(t)
        self.clock.set_text(f"t = {t:.{clock_decimals}f}")
        self.tally.set_text(
            f"arrived {c['arrived']}   captured {c['captured']}   breached {c['breached']}   "
            f"escaped {c['escaped']}   in play {c['in_play']}"
        )

    def rgb(self) -> np.ndarray:
        """The drawn picture as an (h, w, 3) uint8 array."""
        canvas = self.fig.canvas
        assert isinstance(canvas, FigureCanvasAgg)
        canvas.draw()
        return np.asarray(canvas.buffer_rgba())[..., :3].copy()


def _rgb(colour: str) -> tuple[float, float, float]:
    from matplotlib.colors import to_rgb

    r, g, b = to_rgb(colour)
    return (r, g, b)


def clock_decimals(step: float) -> int:
    """Decimals that tell consecutive frames apart (at least 2)."""
    return max(2, math.ceil(-math.log10(step)) + 1) if step > 0 else 2


def snapshot(
    out: str | Path, dest: str | Path, t: float, cell: str | None = None, trial: int | None = None, **kw: Any
) -> Path:
    """The picture of one trial at time t as a PNG (the animation's frame at that time)."""
    scene = Scene(load_paths(out, cell, trial), **kw)
    scene.draw(t)
    target = Path(dest)
    target.parent.mkdir(parents=True, exist_ok=True)
    scene.fig.savefig(target, dpi=DPI, metadata={"Creator": "tdsim"})
    return target


def find_ffmpeg() -> str | None:
    """An ffmpeg executable: the imageio-ffmpeg wheel's (the ``video`` extra), else one on PATH."""
    try:
        import imageio_ffmpeg

        return str(imageio_ffmpeg.get_ffmpeg_exe())
    except (ImportError, RuntimeError):
        return shutil.which("ffmpeg")


def _frames(scene: Scene, times: np.ndarray, progress: bool | None) -> Iterator[np.ndarray]:
    from tqdm import tqdm

    dec = clock_decimals(float(times[1] - times[0]) if len(times) > 1 else 1.0)
    disable = None if progress is None else not progress  # None: on a terminal only
    with tqdm(
        total=len(times), unit="frame", desc="animate", disable=disable, file=sys.stderr, dynamic_ncols=True
    ) as bar:
        for t in times:
            scene.draw(float(t), dec)
            yield scene.rgb()
            bar.update(1)


def animate(
    out: str | Path,
    dest: str | Path,
    *,
    cell: str | None = None,
    trial: int | None = None,
    start: float = 0.0,
    end: float | None = None,
    fps: float = 10.0,
    speed: float = 2.0,
    trail: float | None = None,
    progress: bool | None = None,
) -> dict[str, Any]:
    """Write an animation of one trial to ``dest`` (``.gif``: Pillow; ``.mp4``: needs an ffmpeg).

    ``end`` None: 60 time units after ``start`` or the horizon, whichever comes first.
    Returns the file, the number of frames and the times of the first and last frame.
    """
    target = Path(dest)
    kind = target.suffix.lower()
    if kind not in (".gif", ".mp4"):
        raise AnimateError(f"-o {str(target)!r}: the file must end in .gif or .mp4")
    ffmpeg = find_ffmpeg() if kind == ".mp4" else None
    if kind == ".mp4" and ffmpeg is None:
        raise AnimateError(
            "an MP4 needs an ffmpeg: pip install 'tdsim[video]' (the imageio-ffmpeg wheel) or put ffmpeg on PATH; "
            "or write a .gif, which needs only Pillow"
        )
    paths = load_paths(out, cell, trial)
    h = paths.horizon
    stop = min(h, start + 60.0) if end is None else end
    if not (0.0 <= start <= h and stop <= h):
        raise AnimateError(f"--start={start:g}, --end={stop:g}: must lie in the trial's [0, {h:g}]")
    times = frame_times(start, stop, fps, speed)
    if kind == ".gif" and len(times) > MAX_GIF_FRAMES:
        raise AnimateError(
            f"{len(times)} frames (--start {start:g} --end {stop:g} --fps {fps:g} --speed {speed:g}): a GIF holds at "
            f"most {MAX_GIF_FRAMES}; shorten the window, lower --fps, raise --speed, or write an .mp4"
        )
    scene = Scene(paths, trail=trail)
    target.parent.mkdir(parents=True, exist_ok=True)
    if kind == ".gif":
        _write_gif(scene, times, target, fps, progress)
    else:
        assert ffmpeg is not None
        _write_mp4(scene, times, target, fps, ffmpeg, progress)
    return {"file": target, "frames": len(times), "t_first": float(times[0]), "t_last": float(times[-1])}


def _write_gif(scene: Scene, times: np.ndarray, target: Path, fps: float, progress: bool | None) -> None:
    from PIL import Image

    # one adaptive palette per frame (a GIF allows it); median cut keeps the few flat colours of a
    # frame almost exact (mean error 0.06 of 255 against 1.1 for the fast octree), no dithering
    frames = [
        Image.fromarray(rgb).quantize(colors=256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
        for rgb in _frames(scene, times, progress)
    ]
    tmp = target.with_name(f".{target.name}.tmp")
    frames[0].save(
        tmp, format="GIF", save_all=True, append_images=frames[1:], duration=round(1000.0 / fps), loop=0, optimize=False
    )
    tmp.replace(target)


def _write_mp4(scene: Scene, times: np.ndarray, target: Path, fps: float, ffmpeg: str, progress: bool | None) -> None:
    import subprocess

    h, w, _ = scene.rgb().shape
    tmp = target.with_name(f".{target.name}.tmp.mp4")
    cmd = [ffmpeg, "-y", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", f"{w}x{h}",
           "-r", f"{fps:g}", "-i", "-", "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-pix_fmt", "yuv420p",
           "-vcodec", "libx264", str(tmp)]  # fmt: skip
    proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stderr=subprocess.PIPE)
    assert proc.stdin is not None
    try:
        for rgb in _frames(scene, times, progress):
            proc.stdin.write(rgb.tobytes())
    finally:
        proc.stdin.close()
        err = proc.stderr.read().decode(errors="replace") if proc.stderr else ""
        code = proc.wait()
    if code != 0:
        raise AnimateError(f"ffmpeg ({ffmpeg}) failed with exit code {code}: {err.strip()[-1000:]}")
    tmp.replace(target)
