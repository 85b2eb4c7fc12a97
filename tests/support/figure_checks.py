"""Checks shared by the figure tests: ``from tests.support.figure_checks import check_files``."""

from __future__ import annotations

from pathlib import Path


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
