"""The golden test: a fixed set of trials (tests/golden/cases.py) keeps every table, column by
column and to the last bit, played alone and in lockstep. A change that moves a result
updates tests/golden/fingerprints.json in a commit of its own saying which trials changed and why.

Columns added after the fingerprints were stored are not compared (a later golden commit adds them);
a stored column that disappears fails.
"""

from __future__ import annotations

from typing import Any

import pytest

from tests.golden.cases import CASES, Case, exact_values, fingerprint, load, play

STORED = load()


def _compare(case: Case, results: list[Any]) -> None:
    stored = STORED[case.name]
    assert len(results) == len(stored)
    for k, (res, ref) in enumerate(zip(results, stored, strict=True)):
        got = fingerprint(res)
        assert exact_values(res) == ref["exact"], f"{case.name} member {k}: summary or first values moved"
        for table, cols in ref["tables"].items():
            assert table in got, f"{case.name} member {k}: table {table} missing"
            for col, digest in cols.items():
                assert col in got[table], f"{case.name} member {k}: column {table}.{col} missing"
                assert got[table][col] == digest, f"{case.name} member {k}: {table}.{col} changed"


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_golden_alone(case: Case) -> None:
    _compare(case, play(case, lockstep=False))


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_golden_lockstep(case: Case) -> None:
    _compare(case, play(case, lockstep=True))


def test_golden_set_covers_what_it_claims() -> None:
    names = {c.name for c in CASES}
    assert {"periodic-T1", "periodic-T2", "periodic-T8", "periodic-T14"} <= names
    assert any(c.options.get("planner") == "eq8" for c in CASES)
    assert any(c.options.get("replan") == "arrival" for c in CASES)
    assert set(STORED) == names, "stored fingerprints and cases disagree: regenerate in a commit of its own"
