"""The fuzz-and-fault campaign's quick form: fuzzed scenario files, every environment misuse and
one injected fault, with nothing that is not clear (`make campaign` runs the full form)."""

from __future__ import annotations

import re
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent / "tools"))
import campaign  # a script beside the tests, not a package


def test_the_quick_campaign_finds_nothing_unclear(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    code = campaign.main(["--quick", "--keep", str(tmp_path / "work")])
    out = capsys.readouterr().out
    assert code == 0, out
    rows = {
        m[0].strip(): [int(x) for x in m[1:]]
        for m in re.findall(r"^(\w[\w ]+?)\s+" + r"\s+".join([r"(\d+)"] * 6), out, re.M)
    }
    assert rows["scenario files"][0] == 30 and rows["env misuses"][0] == len(campaign.ENV_MISUSES)
    assert rows["injected faults"][0] == len(campaign.QUICK_FAULTS)
    for name, (tried, clear, *bad) in rows.items():
        assert clear == tried and bad == [0, 0, 0, 0], (name, out)


def test_the_fuzzer_is_reproducible_and_the_full_form_injects_25_faults(tmp_path: Path) -> None:
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    a = campaign.fuzz_cases(60, 5, tmp_path / "a", 6, heavy=False)
    b = campaign.fuzz_cases(60, 5, tmp_path / "b", 6, heavy=False)
    assert [Path(x["path"]).read_bytes() for x in a] == [Path(x["path"]).read_bytes() for x in b]
    assert len(campaign.file_faults()) >= 25  # the full form adds kills, a second writer, live loads
