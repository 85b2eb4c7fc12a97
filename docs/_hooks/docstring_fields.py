"""Griffe extension for the API pages: tdsim's docstrings list fields as ``name: text`` lines.

A docstring paragraph made of two or more such lines (each ``name:`` at the start of a line,
continuation lines indented) is shown as a Markdown list, one item per field, instead of one
run-on paragraph. Nothing else of a docstring changes.
"""

from __future__ import annotations

import re
from typing import Any

import griffe

_FIELD = re.compile(r"^([A-Za-z_][A-Za-z0-9_, ]*): (.*)$")


def fields_as_list(text: str) -> str:
    """The docstring with each paragraph of ``name: text`` lines turned into a list."""
    paragraphs = re.split(r"\n\s*\n", text)
    return "\n\n".join(_paragraph(p) for p in paragraphs)


def _paragraph(paragraph: str) -> str:
    lines = paragraph.split("\n")
    starts = [i for i, line in enumerate(lines) if _FIELD.match(line)]
    if len(starts) < 2 or starts[0] != 0 or any(line.startswith("```") for line in lines):
        return paragraph
    items: list[str] = []
    for line in lines:
        match = _FIELD.match(line)
        if match:
            items.append(f"- `{match.group(1)}`: {match.group(2)}")
        else:
            items[-1] += " " + line.strip()
    return "\n".join(items)


class DocstringFields(griffe.Extension):
    """Applies `fields_as_list` to every docstring the API pages load."""

    def on_object(self, *, obj: griffe.Object, **kwargs: Any) -> None:
        if obj.docstring is not None:
            obj.docstring.value = fields_as_list(obj.docstring.value)
