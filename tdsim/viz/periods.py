"""Paper Fig. 5 and its paired differences: capture fraction at the horizon against the arrival period.

`fig_capture_vs_period` draws the means per weight with 95% error bars and the Lemma 1/2
lower bound of `tdsim.model.bounds` (both arc-probability readings);
`fig_differences_vs_period` draws each strategy minus Earliest Breach, paired by trial.
Series at one period are dodged sideways so that their error bars do not overlap; series whose
means coincide are named in a note (`style.coincidence_note`).
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from tdsim.analysis import summaries as analysis
from tdsim.model.params import GameParams
from tdsim.viz.series import _cell_attrs, _Series
from tdsim.viz.style import (
    BOUND_COLOUR,
    _dodge_step,
    _errorbar_by_period,
    _fit_legend,
    _new_figure,
    _note,
    _ntrials_text,
    _save,
    arrival_kind,
    coincidence_note,
)


def _bound_curves(params: dict[str, float], periods: Sequence[float]) -> list[tuple[str, np.ndarray, np.ndarray, str]]:
    """(reading, periods, bound, linestyle) for every reading tdsim.model.bounds offers."""
    try:
        from tdsim.model import bounds
    except ImportError:
        return []
    readings = getattr(bounds, "READINGS", ("full", "literal"))
    gp = GameParams(**params, check_assumption=False)
    ts = np.asarray(sorted(set(float(t) for t in periods)), dtype=float)
    out = []
    styles = {"full": "--", "literal": ":"}
    reading: Any
    for reading in readings:
        try:
            vals = np.array([float(bounds.capture_fraction_lower_bound(gp, float(t), reading=reading)) for t in ts])
        except Exception as exc:  # a bound that cannot be evaluated must not cost the data figure
            warnings.warn(f"lower bound (reading={reading!r}) not drawn: {exc}", stacklevel=2)
            continue
        out.append((str(reading), ts, vals, styles.get(str(reading), "-.")))
    return out


_READING_TEXT = {
    "full": "reading 'full': arc prob. θ_max/π",
    "literal": "reading 'literal': arc prob. φ_i/2π as printed",
}


def fig_capture_vs_period(
    out: str | Path, dest: str | Path, bound: bool = True, stem: str = "fig5_capture_vs_period"
) -> list[Path]:
    """Mean capture fraction at the horizon vs arrival period, per weight, with 95% error bars.

    With ``bound=True`` and a single game-parameter set, the Earliest Breach lower
    bound of `tdsim.model.bounds` (Lemmas 1-2) is drawn in blue for each reading it
    supports ('full' dashed, 'literal' dotted), if that module is importable.
    """
    ps = analysis.period_summary(out)
    ps["arrivals"] = ps["arrivals"].map(arrival_kind).astype("str")
    attrs = _cell_attrs(out)
    series = _Series(attrs)
    periods = sorted(ps["period"].unique())
    nser = len(series.keys)
    dodge = _dodge_step(periods, nser, 0.12)
    fig = _new_figure(7.2, 4.8)
    ax = fig.add_subplot()
    means: dict[str, np.ndarray] = {}
    for i, key in enumerate(series.keys):
        s = series.select(ps, key).sort_values("period")
        if s.empty:
            continue
        means[series.label(key)] = s[["period", "mean"]].to_numpy(dtype=float)
        _errorbar_by_period(ax, s, (i - (nser - 1) / 2.0) * dodge, series.style(key, fig5=True), series.label(key), 1.3)
    if bound:
        params = analysis.game_parameters(out)
        kinds = set(attrs["arrivals"])
        if kinds != {"periodic"}:
            warnings.warn(
                f"lower bound not drawn: it is for periodic arrivals, the run has {sorted(kinds)}",
                stacklevel=2,
            )
        elif len(params) == 1:
            for reading, ts, vals, ls in _bound_curves(params[0], periods):
                ax.plot(
                    ts,
                    vals,
                    color=BOUND_COLOUR,
                    ls=ls,
                    lw=1.8,
                    marker=".",
                    ms=5,
                    label=f"EB lower bound, {_READING_TEXT.get(reading, reading)}",
                )
        else:
            warnings.warn("lower bound not drawn: the run has several game-parameter sets", stacklevel=2)
    ax.set_xlabel("arrival period T")
    horizon = float(ps["horizon"].max())
    ax.set_ylabel(f"capture fraction at t = {horizon:g}")
    ax.set_ylim(0.0, 1.05)
    if len(periods) <= 20:
        ax.set_xticks(periods)
        ax.set_xticklabels([f"{p:g}" for p in periods])
    ax.grid(True, alpha=0.35)
    ax.set_title(
        f"Capture fraction vs arrival period (horizon {horizon:g}, {_ntrials_text(ps['n'])}, mean ± 95% CI)",
        fontsize=10,
    )
    _note(ax, coincidence_note(means, 1.05, what="series"))
    _fit_legend(fig, ax.get_legend_handles_labels()[0], fontsize=7.5, most=2)
    return _save(fig, dest, stem)


def fig_differences_vs_period(out: str | Path, dest: str | Path, stem: str = "fig5_paired_differences") -> list[Path]:
    """Capture fraction minus Earliest Breach's per period, paired by trial, with 95% error bars.

    Fig. 5's curves lie within a few thousandths of each other; this panel shows whether
    any strategy really beats Earliest Breach (`analysis.paired_differences`: same
    arrivals, so the shared noise cancels). Returns [] when the run has no pair.
    """
    diff = analysis.paired_differences(out)
    if diff.empty:
        return []
    diff["arrivals"] = diff["arrivals"].map(arrival_kind).astype("str")
    attrs = _cell_attrs(out)
    series = _Series(attrs)
    periods = sorted(attrs["period"].unique())
    fig = _new_figure(7.2, 4.4)
    ax = fig.add_subplot()
    ax.axhline(0.0, color="0.35", lw=1.0, label="Earliest Breach (reference)")
    drawn = [k for k in series.keys if not series.select(diff, k).empty]
    nser = len(drawn)
    dodge = _dodge_step(periods, nser, 0.3)
    curves: dict[str, np.ndarray] = {}
    for i, key in enumerate(drawn):
        s = series.select(diff, key).sort_values("period")
        _errorbar_by_period(ax, s, (i - (nser - 1) / 2.0) * dodge, series.style(key, fig5=True), series.label(key), 1.1)
        curves[series.label(key)] = s[["period", "mean"]].to_numpy(dtype=float)
    if curves:  # a strategy whose differences are all zero lies on the reference line
        ref = next(iter(curves.values())).copy()
        ref[:, 1] = 0.0
        curves = {"Earliest Breach (reference)": ref, **curves}
    ax.set_xlabel("arrival period T")
    ax.set_ylabel("capture fraction minus Earliest Breach's")
    if len(periods) <= 20:
        ax.set_xticks(periods)
        ax.set_xticklabels([f"{p:g}" for p in periods])
    ax.grid(True, alpha=0.35)
    n = _ntrials_text(diff["n"])
    ax.set_title(f"Paired differences against Earliest Breach\n({n}, same arrivals, mean ± 95% CI)", fontsize=10)
    lo, hi = ax.get_ylim()
    _note(ax, coincidence_note(curves, hi - lo, what="series"))
    _fit_legend(fig, ax.get_legend_handles_labels()[0], fontsize=7.5, most=2)
    return _save(fig, dest, stem)
