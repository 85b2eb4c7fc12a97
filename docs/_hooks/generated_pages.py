"""MkDocs hook: fills the generated reference pages at build time.

A page that holds ``<!-- generated: NAME -->`` gets the text of `reference_pages.GENERATORS[NAME]`
in its place, built from tdsim's own code (the scenario schema, the table schema, the typer app).
"""

from __future__ import annotations

import importlib.util
import re
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

_MARKER = re.compile(r"<!-- generated: ([a-z-]+) -->")
_HERE = Path(__file__).resolve().parent
_CHECKOUT = _HERE.parent.parent

# the pages describe the checkout they are built from, whichever tdsim the environment installed
if str(_CHECKOUT) not in sys.path:
    sys.path.insert(0, str(_CHECKOUT))


def _reference_pages() -> ModuleType:
    name = "tdsim_docs_reference_pages"
    if name not in sys.modules:
        spec = importlib.util.spec_from_file_location(name, _HERE / "reference_pages.py")
        assert spec is not None and spec.loader is not None
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        spec.loader.exec_module(module)
    return sys.modules[name]


def on_page_markdown(markdown: str, **kwargs: Any) -> str:
    generators = _reference_pages().GENERATORS
    if "tdsim" in sys.modules:
        loaded = Path(sys.modules["tdsim"].__file__ or "").resolve()
        if _CHECKOUT not in loaded.parents:
            raise RuntimeError(f"the docs of {_CHECKOUT} would describe another tdsim ({loaded})")

    def fill(match: re.Match[str]) -> str:
        name = match.group(1)
        if name not in generators:
            raise ValueError(f"generated: {name!r}: unknown page part; known: {', '.join(generators)}")
        return str(generators[name]())

    return _MARKER.sub(fill, markdown)
