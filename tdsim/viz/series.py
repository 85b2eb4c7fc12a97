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
)  # fmt: skip
_GAME_SYMBOLS = {
    "target_radius": "r_T",
    "sensing_radius": "ρ_A",
    "tsr_width": "ρ_T",
    "speed_ratio": "ν",
}


def _cell_attrs(out: str | Path) -> pd.DataFrame:
    tr = analysis.load(out, "trials")
    df = tr[["cell", "period", *_SERIES_ATTRS]].drop_duplicates("cell").reset_index(drop=True)
    df["arrivals"] = df["arrivals"].map(arrival_kind).astype("str")
    return df


class _Series:
    """The lines of a figure: cells grouped by everything but the period."""

    def __init__(self, attrs: pd.DataFrame) -> None:
        dims = ("planner", "replan", "arrivals", *analysis.GAME_COLUMNS, "warning_time", "warned_idle")
        self.vary = [c for c in dims if attrs[c].nunique(dropna=False) > 1]
        # line style and marker tell planners (and replan rules, warning times) apart
        self.planners = sorted(
            set(zip(attrs["planner"], attrs["replan"], attrs["warning_time"], attrs["warned_idle"], strict=True))
        )
        keys = attrs[list(_SERIES_ATTRS)].drop_duplicates()
        fam = keys["strategy"].map(_is_weighted)
        keys = keys.assign(_fam=~fam).sort_values(
            ["_fam", "weight", "strategy", "planner", "replan", "warning_time", "warned_idle"], na_position="last"
        )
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
            else:
                extra.append(f"{_GAME_SYMBOLS[c]} = {row[c]:g}")
        return s + (f" [{', '.join(extra)}]" if extra else "")

    def style(self, key: tuple[Any, ...], *, fig5: bool = False) -> dict[str, Any]:
        """Colour by weight (or strategy), line style and marker by planner.

        Fig. 4 draws solid lines for the first planner, Fig. 5 dashed ones (as the paper).
        """
        row = dict(zip(_SERIES_ATTRS, key, strict=True))
        strategy, weight = row["strategy"], row["weight"]
        planner = (row["planner"], row["replan"], row["warning_time"], row["warned_idle"])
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
            col = df[c]
            if isinstance(v, float) and math.isnan(v):
                m &= col.isna().to_numpy()
            else:
                m &= (col == v).to_numpy()
        return df[m]
