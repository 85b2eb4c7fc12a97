"""The study's short-instance tables (tdsim.studies.study_offline): picks, ratios, the gap decomposed,
the checks and the value of information, on hand-made rows with known answers."""

from __future__ import annotations

import math

import pandas as pd
import pytest

from tdsim.studies.study_offline import gap_table, instance_horizon, value_of_information


def _offline(free: list[int], api: list[int], bound: list[int], proven: bool = True) -> pd.DataFrame:
    n = len(free)
    return pd.DataFrame(
        {
            "period": [4.0] * n,
            "trial": list(range(n)),
            "horizon": [instance_horizon(4.0, 8)] * n,
            "limit": [10.0] * n,
            "arrivals": [8] * n,
            "online": [0] * n,
            "api": api,
            "free": free,
            "free_bound": free,
            "free_proven": [proven] * n,
            "offline": [max(f, a) for f, a in zip(free, api, strict=True)],
            "chain_bound": bound,
        }
    )


def _policy(label: str, captured: list[int], warning: float = 0.0) -> pd.DataFrame:
    n = len(captured)
    return pd.DataFrame(
        {
            "label": [label] * n,
            "period": [4.0] * n,
            "trial": list(range(n)),
            "warning_time": [warning * 4.0] * n,
            "n_captured": captured,
        }
    )


def test_the_gap_splits_into_what_warning_recovers_and_what_remains() -> None:
    offline = _offline(free=[6, 4, 8], api=[5, 4, 7], bound=[8, 8, 8])
    policies = pd.concat(
        [
            _policy("earliest_breach", [4, 2, 6]),
            _policy("best_wait", [4, 3, 6]),  # the best online policy: one capture more on trial 1
            _policy("earliest_breach", [5, 4, 7], warning=4.0),
            _policy("rollout", [5, 3, 7], warning=4.0),
        ],
        ignore_index=True,
    )
    row = gap_table(offline, policies).iloc[0]
    assert row["online_policy"] == "best_wait" and row["warned_4T_policy"] == "earliest_breach"
    assert row["warned_1T_policy"] == "" and math.isnan(row["warned_1T"])  # not played
    assert row["earliest_breach"] == pytest.approx(12 / 24)
    assert row["online"] == pytest.approx(13 / 24) and row["free"] == pytest.approx(18 / 24)
    assert row["gap"] == pytest.approx(5 / 24)
    assert row["recovered"] == pytest.approx(3 / 24) and row["remaining"] == pytest.approx(2 / 24)
    assert row["recovered"] + row["remaining"] == pytest.approx(row["gap"], abs=1e-15)
    # ratios per trial against the offline optimum: EB 4/6, 2/4, 6/8
    assert row["earliest_breach_ratio"] == pytest.approx((4 / 6 + 2 / 4 + 6 / 8) / 3)
    assert row["earliest_breach_ratio_worst"] == pytest.approx(0.5)
    assert (row["above_free"], row["above_bound"], row["free_below_api"], row["pairs"]) == (0, 0, 0, 12)


def test_the_checks_count_what_must_not_happen() -> None:
    # a policy above a proven optimum, an optimum above the bound, a proven optimum below the api class
    offline = _offline(free=[3, 5], api=[4, 5], bound=[8, 4])
    policies = _policy("earliest_breach", [5, 4])
    row = gap_table(offline, policies).iloc[0]
    assert row["above_free"] == 1  # trial 0: 5 > offline 4
    assert row["above_bound"] == 1  # trial 1: offline 5 > bound 4
    assert row["free_below_api"] == 1  # trial 0: free 3 < api 4, proven
    cut = gap_table(_offline(free=[3, 5], api=[4, 5], bound=[8, 8], proven=False), policies).iloc[0]
    assert cut["above_free"] == 0 and cut["free_below_api"] == 0  # a cut search proves nothing


def test_the_value_of_information_pairs_each_warning_against_no_warning() -> None:
    rows = []
    for trial, (base, warned) in enumerate([(0.2, 0.3), (0.4, 0.4), (0.3, 0.5)]):
        for label, wt, value in (("earliest_breach", 0.0, base), ("earliest_breach", 8.0, warned)):
            rows.append(("periodic", "policy", label, 4.0, trial, wt, value))
    rows.append(("periodic", "bound", "upper_bound", 4.0, 0, 0.0, 0.9))  # not a policy: left out
    evaluation = pd.DataFrame(
        rows, columns=["process", "kind", "label", "period", "trial", "warning_time", "capture_fraction"]
    )
    info = value_of_information(evaluation).set_index("warning")
    assert list(info.index) == [0.0, 2.0] and set(info["label"]) == {"earliest_breach"}
    assert info.loc[2.0, "mean"] == pytest.approx(0.4) and info.loc[2.0, "diff"] == pytest.approx(0.1)
    assert info.loc[0.0, "diff"] == 0.0 and info.loc[2.0, "n"] == 3
    assert value_of_information(evaluation[evaluation["kind"] == "bound"]).empty
