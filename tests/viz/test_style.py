"""tdsim.viz.style: labels, colours, figures saved to the same bytes, axes helpers."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tdsim.viz import style


def test_labels_and_colours() -> None:
    assert style.strategy_label("weighted_distance", 0.0) == "w = 0 (Earliest Breach)"
    assert style.strategy_label("nearest_agent", 1.0) == "w = 1 (Nearest Agent)"
    assert style.strategy_label("weighted_distance", 0.25) == "w = 0.25"
    assert style.strategy_label("earliest_engagement", float("nan")) == "earliest engagement"
    assert style.strategy_label("my_rule", 0.5) == "my rule (w = 0.5)"
    assert style.weight_colour("weighted_distance", 1.0) == style.WEIGHT_COLOURS[1.0]
    assert style.weight_colour("weighted_distance", 1.0, fig5=True) == style.FIG5_W1_COLOUR
    assert style.arrival_kind("periodic(T=2)") == "periodic"
    assert style.arrival_kind("batch(T=2,n=3)") == "batch(n=3)"
    assert style.arrival_kind("poisson(rate=0.5)") == "poisson"
    assert style.arrival_kind("not a call") == "not a call"


def test_colours_off_the_paper_palette() -> None:
    """Weights the paper does not draw take the viridis ramp; other strategies cycle by index."""
    ramp = style.weight_colour("weighted_distance", 0.1)
    assert ramp.startswith("#") and len(ramp) == 7 and ramp not in style.WEIGHT_COLOURS.values()
    first = style.weight_colour("earliest_engagement", float("nan"), index=0)
    assert style.weight_colour("earliest_engagement", float("nan"), index=1) != first
    assert style.weight_colour("earliest_engagement", float("nan"), index=6) == first


def test_coincidence_note_names_the_curves_that_coincide() -> None:
    a = np.array([[1.0, 0.5], [2.0, np.nan]])
    b = np.array([[1.0, 0.9], [2.0, 0.1]])
    assert style.coincidence_note({"A": a}, 1.0) is None  # one curve: nothing can coincide
    assert style.coincidence_note({"A": a, "B": b}, 1.0) is None  # distinct curves: no note
    assert style.coincidence_note({"A": a, "B": a.copy()}, 1.0) == "identical curves: A and B"  # NaN equals NaN
    assert style.coincidence_note({"A": a, "B": a[:1]}, 1.0) is None  # other x: not the same curve
    near = a + np.array([0.0, 0.004])
    note = style.coincidence_note({"A": a, "B": b, "C": near}, 1.0)
    assert note == "curves within plotting resolution (≤ 0.004): A and C"  # 0.004 < 1/200 of the span
    assert style.coincidence_note({"A": a, "C": near}, 0.5) is None  # on a half-size span they part
    four = {"A": a, "B": a.copy(), "C": near, "D": near.copy(), "E": b}
    assert style.coincidence_note(four, 1.0) == (
        "curves within plotting resolution (≤ 0.004): A, B, C and D\n"
        "  of which identical: A and B\n"
        "  of which identical: C and D"
    )
    same = {k: a.copy() for k in "ABCD"}
    assert style.coincidence_note(same, 1.0, what="series") == "all 4 series are identical"


def test_fit_legend_stays_inside_the_figure() -> None:
    from matplotlib.lines import Line2D

    fig = style._new_figure(4.0, 3.0)
    fig.add_subplot().plot([0, 1], [0, 1])
    handles = [Line2D([], [], label=f"WWWWWWW{k}") for k in range(6)]  # wider letters than the estimate's
    guess = style._legend_columns(fig, [h.get_label() for h in handles], 9.0)
    leg = style._fit_legend(fig, handles, fontsize=9.0, most=5)
    box = leg.get_window_extent()
    assert box.x0 >= fig.bbox.x0 - 0.5 and box.x1 <= fig.bbox.x1 + 0.5
    assert leg._ncols < guess  # the estimate's columns did not fit: fewer were taken
    assert len(fig.legends) == 1  # the legends that did not fit were removed


def test_dodge_step_and_trial_counts() -> None:
    assert style._dodge_step([2.0, 4.0, 6.0], 3, 0.3) == pytest.approx(0.3)  # 0.3 of the spacing 2, over 2 gaps
    assert style._dodge_step([2.0, 4.0], 1, 0.3) == 0.0
    assert style._dodge_step([5.0], 2, 0.3) == pytest.approx(0.3)  # one period: unit spacing
    assert style._ntrials_text([]) == "no trials"
    assert style._ntrials_text([1]) == "1 trial per cell"
    assert style._ntrials_text([3, 3]) == "3 trials per cell"
    assert style._ntrials_text([5, 2]) == "2-5 trials per cell"


def test_legend_columns_fit_the_width() -> None:
    fig = style._new_figure(4.0, 3.0)
    assert style._legend_columns(fig, ["a"] * 8, 8.0) == 5  # short labels: the most columns
    assert style._legend_columns(fig, ["x" * 80, "y"], 8.0) == 1  # a long label: one column
    assert style._legend_columns(fig, [], 8.0) == 1


def test_log_time_axis_labels_between_powers_of_ten_only_for_short_ranges() -> None:
    from matplotlib.ticker import NullFormatter

    fig = style._new_figure(4.0, 3.0)
    short, long = fig.subplots(1, 2)
    style._log_time_axis(short, 2.0, 60.0)
    style._log_time_axis(long, 1.0, 1e4)
    assert short.get_xscale() == "log" and short.get_xlim() == pytest.approx((2.0, 60.0))
    assert not isinstance(short.xaxis.get_minor_formatter(), NullFormatter)
    assert isinstance(long.xaxis.get_minor_formatter(), NullFormatter)


def test_save_writes_the_same_bytes_twice(tmp_path: Path) -> None:
    """No date in the PNG or the PDF: the same drawing gives the same files (figures compare by bytes)."""

    def draw(dest: Path) -> list[Path]:
        fig = style._new_figure(3.0, 2.0)
        ax = fig.add_subplot()
        ax.plot([0.0, 1.0, 2.0], [0.0, 1.0, 0.5], label="w = 0.25")
        ax.legend()
        paths = style._save(fig, dest, "figure")
        assert fig.axes == []  # cleared, so a loop of figures holds no memory
        return paths

    first, second = draw(tmp_path / "a"), draw(tmp_path / "b")
    assert [p.name for p in first] == ["figure.png", "figure.pdf"]
    for a, b in zip(first, second, strict=True):
        assert a.read_bytes() == b.read_bytes(), a.name


def test_no_view_imports_pyplot() -> None:
    """pyplot would select the user's backend and keep every figure in its registry: the views use bare Figures."""
    import ast

    for path in sorted(Path(style.__file__).parent.glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else []
            if isinstance(node, ast.ImportFrom) and node.module:
                names = [node.module, *(f"{node.module}.{a.name}" for a in node.names)]
            assert not [n for n in names if n.startswith("matplotlib.pyplot")], f"{path.name}:{node.lineno}"
