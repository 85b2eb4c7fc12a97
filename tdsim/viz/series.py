"""The lines of a result figure: cells grouped by everything but the period, each with its label and style.

Colour tells weights (or strategies) apart, line style and marker tell planners (and replan
rules) apart; a label names only the attributes that vary in the run.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from tdsim.analysis import summaries as analysis
from tdsim.viz.style import _is_weighted, arrival_kind, strategy_label, weight_colour

_PLANNER_STYLES = ("-", "--", ":", "-.")
_PLANNER_MARKERS = ("o", "s", "^", "v")
_SERIES_ATTRS = (
    "strategy", "weight", "planner", "replan", "arrivals", *analysis.GAME_COLUMNS, "warning_time", "warned_idle",
    *analysis.SIDE_COLUMNS,
)  # fmt: skip
_LINE_ATTRS = ("planner", "replan", "warning_time", "warned_idle", *analysis.SIDE_COLUMNS)
"""What line style and marker tell apart."""
_GAME_SYMBOLS = {
    "target_radius": "r_T",
    "sensing_radius": "ρ_A",
    "tsr_width": "ρ_T",
    "speed_ratio": "ν",
}


def _cell_attrs(out: str | Path) -> pd.DataFrame:
    tr = analysis.load(out, "trials")
    # tables written before the angles were recorded: one unnamed distribution (it never varies)
    tr = tr.assign(**{c: "" for c in analysis.SIDE_COLUMNS if c not in tr.columns})
    df = tr[["cell", "period", *_SERIES_ATTRS]].drop_duplicates("cell").reset_index(drop=True)
    df["arrivals"] = df["arrivals"].map(arrival_kind).astype("str")
    return df


class _Series:
    """The lines of a figure: cells grouped by everything but the period."""

    def __init__(self, attrs: pd.DataFrame) -> None:
        dims = (
            "planner",
            "replan",
            "arrivals",
            *analysis.GAME_COLUMNS,
            "warning_time",
            "warned_idle",
            *analysis.SIDE_COLUMNS,
        )
        self.vary = [c for c in dims if attrs[c].nunique(dropna=False) > 1]
        # line style and marker tell planners (and replan rules, warning times) apart
        self.planners = sorted({_line_key(k) for k in attrs[list(_LINE_ATTRS)].itertuples(index=False, name=None)})
        keys = attrs[list(_SERIES_ATTRS)].drop_duplicates()
        fam = keys["strategy"].map(_is_weighted)
        keys = keys.assign(_fam=~fam).sort_values(["_fam", "weight", "strategy", *_LINE_ATTRS], na_position="last")
        self.keys = [tuple(r) for r in keys[list(_SERIES_ATTRS)].itertuples(index=False)]
        others = [k for k in self.keys if not (_is_weighted(k[0]) and not math.isnan(k[1]))]
        self._other_index = {k[0]: i for i, k in enumerate(dict.fromkeys(k for k in others))}

    def label(self, key: tuple[Any, ...]) -> str:
        row = dict(zip(_SERIES_ATTRS, key, strict=True))
        s = strategy_label(row["strategy"], row["weight"])
        extra = []
        for c in self.vary:
            if c in ("planner", "replan"):
                extra.append(f"{c} {row[c]}")
            elif c == "warning_time":
                extra.append(f"warning {row[c]:g}")
            elif c in ("arrivals", "warned_idle"):
                extra.append(str(row[c]))
            elif c == "angles":
                extra.append(f"{row[c]} angles")
            elif c == "angle_candidates":
                if not pd.isna(row[c]):  # NA: angles that are not adversarial, named by the angles
                    extra.append(f"{int(row[c])} candidates")
            elif c == "capture_point":
                extra.append(f"capture point {row[c]}")
            else:
                extra.append(f"{_GAME_SYMBOLS[c]} = {row[c]:g}")
        return s + (f" [{', '.join(extra)}]" if extra else "")

    def style(self, key: tuple[Any, ...], *, fig5: bool = False) -> dict[str, Any]:
        """Colour by weight (or strategy), line style and marker by planner.

        Fig. 4 draws solid lines for the first planner, Fig. 5 dashed ones (as the paper).
        """
        row = dict(zip(_SERIES_ATTRS, key, strict=True))
        strategy, weight = row["strategy"], row["weight"]
        planner = _line_key(tuple(row[c] for c in _LINE_ATTRS))
        colour = weight_colour(strategy, weight, fig5=fig5, index=self._other_index.get(strategy, 0))
        styles = _PLANNER_STYLES[1:] + _PLANNER_STYLES[:1] if fig5 else _PLANNER_STYLES
        i = self.planners.index(planner) if planner in self.planners else 0
        return {
            "color": colour,
            "linestyle": styles[i % len(styles)],
            "marker": _PLANNER_MARKERS[i % len(_PLANNER_MARKERS)],
        }

    def select(self, df: pd.DataFrame, key: tuple[Any, ...]) -> pd.DataFrame:
        m = np.ones(len(df), dtype=bool)
        for c, v in zip(_SERIES_ATTRS, key, strict=True):
            if c not in df.columns:  # a side column the tables do not hold (see `_cell_attrs`)
                continue
            col = df[c]
            if isinstance(v, float) and math.isnan(v):
                m &= col.isna().to_numpy()
            else:
                m &= (col == v).to_numpy()
        return df[m]


def _line_key(values: tuple[Any, ...]) -> tuple[Any, ...]:
    """The line attributes as a key that compares equal and sorts (NaN, e.g. the candidate count of
    angles that are not adversarial, is -inf)."""
    return tuple(-math.inf if isinstance(v, float) and math.isnan(v) else v for v in values)
