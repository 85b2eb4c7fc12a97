"""tdsim.viz.animate: frame count, the first frame against the picture at t0, MP4 or its message."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from tdsim.viz import animate as anim
from tests.support import synthetic_game as sg


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return sg.write(tmp_path_factory.mktemp("animate") / "synthetic")


def _frame(gif: Path, k: int) -> np.ndarray:
    with Image.open(gif) as im:
        im.seek(k)
        return np.asarray(im.convert("RGB"), dtype=float)


def _png(path: Path) -> np.ndarray:
    with Image.open(path) as im:
        return np.asarray(im.convert("RGB"), dtype=float)


def test_frame_times() -> None:
    assert anim.frame_times(6.0, 8.0, 2.0, 1.0).tolist() == [6.0, 6.5, 7.0, 7.5, 8.0]
    assert len(anim.frame_times(0.0, 10.0, 10.0, 3.0)) == 34  # floor(100 / 3) + 1: the end is not a frame
    with pytest.raises(anim.AnimateError, match=r"--fps=0"):
        anim.frame_times(0.0, 1.0, 0.0, 1.0)
    with pytest.raises(anim.AnimateError, match=r"start <= end"):
        anim.frame_times(2.0, 1.0, 1.0, 1.0)


def test_gif_frames_and_first_frame_is_the_picture_at_t0(synthetic: Path, tmp_path: Path) -> None:
    gif = tmp_path / "game.gif"
    res = anim.animate(synthetic, gif, start=6.0, end=8.0, fps=2.0, speed=1.0, progress=False)
    assert res["frames"] == 5 and res["t_first"] == 6.0 and res["t_last"] == 8.0
    with Image.open(gif) as im:
        assert im.n_frames == 5
        assert im.info["duration"] == 500
    first = _frame(gif, 0)
    at_t0 = _png(anim.snapshot(synthetic, tmp_path / "t0.png", 6.0))
    at_t1 = _png(anim.snapshot(synthetic, tmp_path / "t1.png", 7.0))
    assert first.shape == at_t0.shape
    same = np.abs(first - at_t0).mean()
    other = np.abs(first - at_t1).mean()
    assert same < 0.25, same  # palette quantisation only
    assert other > 4 * same and other > 0.2, (same, other)  # the test can tell instants apart
    assert np.abs(_frame(gif, 2) - at_t1).mean() < 0.25  # frame 2 is t = 7


def test_gif_refuses_too_many_frames(synthetic: Path, tmp_path: Path) -> None:
    with pytest.raises(anim.AnimateError, match=r"frames .*at most 3000"):
        anim.animate(synthetic, tmp_path / "x.gif", start=0.0, end=20.0, fps=200.0, speed=1.0, progress=False)
    with pytest.raises(anim.AnimateError, match=r"\.gif or \.mp4"):
        anim.animate(synthetic, tmp_path / "x.avi", progress=False)
    with pytest.raises(anim.AnimateError, match=r"must lie in the trial's \[0, 20\]"):
        anim.animate(synthetic, tmp_path / "x.gif", start=0.0, end=25.0, progress=False)


def test_mp4_or_a_clear_message(synthetic: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    if anim.find_ffmpeg() is not None:
        mp4 = tmp_path / "game.mp4"
        res = anim.animate(synthetic, mp4, start=6.0, end=7.0, fps=4.0, speed=1.0, progress=False)
        assert res["frames"] == 5
        assert mp4.read_bytes()[4:8] == b"ftyp"
    monkeypatch.setattr(anim, "find_ffmpeg", lambda: None)
    with pytest.raises(anim.AnimateError, match=r"MP4 needs an ffmpeg: pip install 'tdsim\[video\]'"):
        anim.animate(synthetic, tmp_path / "none.mp4", progress=False)


def test_animate_command(synthetic: Path, tmp_path: Path) -> None:
    gif = tmp_path / "cli.gif"
    args = ["--start", "6", "--end", "7", "--fps", "2", "--speed", "1", "--no-progress", "-o", str(gif)]
    res = subprocess.run(
        [sys.executable, "-m", "tdsim", "animate", str(synthetic), *args], capture_output=True, text=True, check=False
    )
    assert res.returncode == 0, res.stderr
    assert "3 frames, t = 6 .. 7" in res.stdout
    with Image.open(gif) as im:
        assert im.n_frames == 3


def test_scene_has_a_legend_inside_and_the_guaranteed_radius(synthetic: Path) -> None:
    from matplotlib.patches import Circle

    scene = anim.Scene(anim.load_paths(synthetic))
    p = scene.paths.params
    radii = [c.get_radius() for c in scene.ax.patches if isinstance(c, Circle)]
    assert p.guaranteed_radius == pytest.approx(5.0 / 0.75 - 4.0)
    assert p.guaranteed_radius in radii and p.capture_radius in radii
    labels = [t.get_text() for t in scene.legend.get_texts()]
    for want in ("defender (trail)", "intruder in play (trail)", "its sensing disc", "captured", "breached",
                 "escaped", "target", "TSR boundary", "capture circle", "guaranteed radius (Lemma 2)"):  # fmt: skip
        assert want in labels
    scene.draw(9.0)
    scene.rgb()
    box, frame = scene.legend.get_window_extent(), scene.fig.bbox
    assert frame.x0 <= box.x0 and box.x1 <= frame.x1 and frame.y0 <= box.y0 and box.y1 <= frame.y1
    assert box.y1 <= scene.ax.get_window_extent().y0  # below the arena, covering none of it


def test_a_breach_is_a_ring_and_a_live_intruder_a_dot(synthetic: Path) -> None:
    """At t = 9 intruder 1 has just breached (t = 8.67) and intruder 2 is in play."""
    from matplotlib.collections import PathCollection

    scene = anim.Scene(anim.load_paths(synthetic))
    scene.draw(9.0)
    dots = [a for a in scene._dynamic if isinstance(a, PathCollection)]
    assert len(dots) == 3  # live intruders, the capture (t = 8), the breach
    live, fates = dots[0], dots[1:]
    assert np.all(live.get_facecolors()[:, 3] == 1.0)  # filled
    hollow = [f for f in fates if f.get_facecolors().size == 0 or np.all(f.get_facecolors()[:, 3] == 0.0)]
    assert len(hollow) == 1  # the breach: an outline only
    ring = hollow[0]
    assert np.allclose(ring.get_offsets(), [[0.0, 4.0]], atol=1e-9)  # where intruder 1 breached
    assert np.allclose(ring.get_edgecolors()[0, :3], anim._rgb(anim.INTRUDER_COLOURS[1]))


def test_gif_frames_carry_the_legend(synthetic: Path, tmp_path: Path) -> None:
    gif = tmp_path / "legend.gif"
    anim.animate(synthetic, gif, start=9.0, end=9.0, progress=False)
    frame = _frame(gif, 0)
    strip = frame[int(frame.shape[0] * (1 - anim.ARENA_BOX[1])) + 2 :, :, :]  # below the arena
    assert (strip.min(axis=2) < 128).sum() > 500  # the legend's text and glyphs
