"""benchmarks/ holds benchmarks only, each known to the harness (``python -m benchmarks``)."""

from __future__ import annotations

import importlib
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
HELPERS = {"__init__.py", "__main__.py", "profile_categories.py", "solve_table.py"}

harness = importlib.import_module("benchmarks.__main__")


def test_every_file_is_a_listed_benchmark_or_a_helper() -> None:
    files = {p.name for p in (REPO / "benchmarks").glob("*.py")}
    assert files - HELPERS == set(harness.BENCHMARKS.values())
    assert set(harness.ALL) <= set(harness.BENCHMARKS)
    readme = (REPO / "benchmarks" / "README.md").read_text()
    for name, file in harness.BENCHMARKS.items():
        assert f"| `{name}` | `{file}` |" in readme, name
        assert harness.summary(name), f"{file}: no docstring saying what it measures"


def test_listing_and_unknown_names() -> None:
    run = [sys.executable, "-m", "benchmarks"]
    listed = subprocess.run(run, capture_output=True, text=True, timeout=60, cwd=REPO)
    assert listed.returncode == 0
    for name in harness.BENCHMARKS:
        assert f"\n  {name} " in listed.stdout
    bad = subprocess.run([*run, "nope"], capture_output=True, text=True, timeout=60, cwd=REPO)
    assert bad.returncode == 2 and "benchmark 'nope': unknown; benchmarks: solver," in bad.stderr


def test_all_takes_no_options(capsys: pytest.CaptureFixture[str]) -> None:
    assert harness.main(["all", "--quick"]) == 2
    assert "`all` takes no options" in capsys.readouterr().err
