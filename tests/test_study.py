"""`tdsim study` end to end at a tiny size: every table, the clairvoyant rows, STUDY.md, resuming."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from tdsim.studies.study import NAMES, run_study

TINY = {
    "runs": {n: {"run.trials": 2, "run.horizon": 40.0, "arrivals.period": [3.0, 8.0]} for n in NAMES},
    "clairvoyant": {"periods": [8.0], "horizon": 30.0, "trials": 2, "limit": 5.0},
}


def test_study_writes_its_report_and_resumes(tmp_path: Path) -> None:
    path = run_study(tmp_path, workers=1, size=TINY)
    text = path.read_text()
    assert "Capture fraction against T" in text and "Clairvoyant yardstick" in text
    cv = pd.read_csv(tmp_path / "clairvoyant.csv")
    assert len(cv) == 2 and (cv["clairvoyant"] >= 0).all()
    assert (tmp_path / "figures" / "study_capture_vs_period.png").stat().st_size > 0
    # an infinite threshold is not in the sweep, but the paired differences of the sweep are finite
    wait = pd.read_parquet(tmp_path / "study-wait" / "trials")
    assert set(wait["idle_radius"]) == {0, 1, 2, 3, 4, 5, 6, 7}
    before = cv.to_dict("records")
    run_study(tmp_path, workers=1, size=TINY)  # everything resumes: the same rows
    assert pd.read_csv(tmp_path / "clairvoyant.csv").to_dict("records") == before
