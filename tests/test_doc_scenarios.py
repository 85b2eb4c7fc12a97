"""Every scenario block of the README and the docs validates as written (a scenario block is a
YAML code block with an ``arrivals:`` section)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
import yaml

from tdsim.io.scenario import parse_scenario

ROOT = Path(__file__).resolve().parents[1]
DOCS = sorted([*(ROOT / p for p in ("README.md", "REPRODUCTION.md", "STUDY.md")), *(ROOT / "docs").rglob("*.md")])
KNOWN_BROKEN: dict[str, str] = {}
"""Blocks that fail today, each with why (strict: a fixed block fails until its entry is removed)."""


def scenario_blocks() -> list[tuple[str, str]]:
    out = []
    for path in DOCS:
        if not path.is_file():
            continue
        for m in re.finditer(r"```ya?ml\n(.*?)```", path.read_text(), re.S):
            try:
                data = yaml.safe_load(m.group(1))
            except yaml.YAMLError:
                data = None
            if isinstance(data, dict) and "arrivals" in data:
                out.append((f"{path.relative_to(ROOT)}:{data.get('name', '?')}", m.group(1)))
    return out


BLOCKS = scenario_blocks()


@pytest.mark.parametrize(
    "text",
    [
        pytest.param(text, id=name, marks=[pytest.mark.xfail(strict=True, reason=KNOWN_BROKEN[name])])
        if name in KNOWN_BROKEN
        else pytest.param(text, id=name)
        for name, text in BLOCKS
    ],
)
def test_a_scenario_block_validates(text: str) -> None:
    block = text if re.search(r"^name:", text, re.M) else "name: doc-block\n" + text
    assert parse_scenario(block, source="doc block").cells


def test_there_are_scenario_blocks() -> None:
    assert BLOCKS
