"""Checks shared by the figure tests: ``from tests.support.figure_checks import check_files``."""

from __future__ import annotations

from pathlib import Path
from typing import Any


def check_files(paths: list[Path], stems: set[str]) -> None:
    """Exactly these stems, each as a non-trivial PNG and PDF."""
    assert {p.stem for p in paths} == stems
    assert {p.suffix for p in paths} == {".png", ".pdf"}
    assert len(paths) == 2 * len(stems)
    for p in paths:
        data = p.read_bytes()
        assert len(data) > 2000, p
        assert data.startswith(b"\x89PNG" if p.suffix == ".png" else b"%PDF"), p


def no_pyplot_figures() -> None:
    """The figures never go through pyplot's registry, so none is left open."""
    import matplotlib.pyplot as plt

    assert plt.get_fignums() == []


def capture_saved(monkeypatch: Any, module: Any) -> list[dict[str, Any]]:
    """Record what each figure ``module`` saves (before `_save` clears it): its suptitle, the
    texts of its axes and whether every legend's box lies inside the figure's."""
    from tdsim.viz import style

    seen: list[dict[str, Any]] = []

    def record(fig: Any, dest: Any, stem: str) -> list[Path]:
        fig.canvas.draw()
        frame = fig.bbox
        legends = list(fig.legends) + [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None]
        boxes = [leg.get_window_extent() for leg in legends]
        seen.append(
            {
                "stem": stem,
                "suptitle": fig._suptitle.get_text() if fig._suptitle is not None else "",
                "texts": [t.get_text() for ax in fig.axes for t in ax.texts],
                "titles": [ax.get_title() for ax in fig.axes if ax.get_visible()],
                "legends": len(legends),
                "legends_inside": all(
                    b.x0 >= frame.x0 - 0.5
                    and b.x1 <= frame.x1 + 0.5
                    and b.y0 >= frame.y0 - 0.5
                    and b.y1 <= frame.y1 + 0.5
                    for b in boxes
                ),
            }
        )
        return style._save(fig, dest, stem)

    monkeypatch.setattr(module, "_save", record)
    return seen
