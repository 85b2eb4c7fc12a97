"""Old import paths of tdsim's modules: each still imports, warns, and gives the module at its new path.

``import tdsim.engagement`` and ``from tdsim.engagement import earliest_engagement`` work as
before, but the module they give is `tdsim.model.engagement` itself (same object, same
classes), and the first import of an old path in a process raises a `DeprecationWarning`
that names the new path. The old paths will be removed in a future version.

`OLD_PATHS` is the whole table; `install` puts the finder that serves it on `sys.meta_path`
(`tdsim/__init__.py` calls it). The finder answers only the names of the table (a dictionary
look-up for any other import); it comes first, so a stale file at an old path (an older
checkout on the path, an editable install's map) cannot shadow it.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import sys
import warnings
from collections.abc import Sequence
from types import ModuleType

#: old dotted path -> the module that now holds its contents
OLD_PATHS: dict[str, str] = {
    "tdsim.arrivals": "tdsim.model.arrivals",
    "tdsim.bounds": "tdsim.model.bounds",
    "tdsim.engagement": "tdsim.model.engagement",
    "tdsim.geometry": "tdsim.model.geometry",
    "tdsim.params": "tdsim.model.params",
    "tdsim.rootfind": "tdsim.model.solver.search",
    "tdsim.model.rootfind": "tdsim.model.solver.search",  # the solver is one source in tdsim.model.solver
    "tdsim.model.brent": "tdsim.model.solver.brent",
    "tdsim.model.pieces": "tdsim.model.engagement",  # the reach kinds are the engagement API's
    "tdsim.records": "tdsim.io.records",
    "tdsim.runner": "tdsim.io.runner",
    "tdsim.scenario": "tdsim.io.scenario",
    "tdsim.report": "tdsim.analysis.report",
    "tdsim.analysis.learned": "tdsim.studies.learned",  # it plays games, so it is not analysis of tables
    "tdsim.paper": "tdsim.studies.paper",
    "tdsim.plotting": "tdsim.viz",  # the figures were one module, now one per figure family
    "tdsim.viz.figures": "tdsim.viz",
}


def _importer_stacklevel() -> int:
    """The `warnings.warn` stack level, seen from `_OldPathLoader.create_module`, of the frame that
    wrote the import: the first frame outside the import machinery, so the warning points at the
    user's line. `warnings` itself skips the frozen ``importlib._bootstrap`` frames when counting;
    ``importlib.import_module``'s frame counts."""
    level = 1
    frame = sys._getframe(2)  # the caller of create_module
    while frame is not None:
        name = frame.f_code.co_filename
        if "importlib" in name and "_bootstrap" in name:
            frame = frame.f_back  # type: ignore[assignment]
            continue
        level += 1
        if "importlib" not in name:
            break
        frame = frame.f_back  # type: ignore[assignment]
    return level


class _OldPathLoader(importlib.abc.Loader):
    """Gives the module at the new path in place of a module object of its own."""

    def __init__(self, new: str) -> None:
        self.new = new
        self.spec: importlib.machinery.ModuleSpec | None = None

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> ModuleType:
        warnings.warn(
            f"{spec.name} is an old import path: import {self.new} instead ({spec.name} will be removed)",
            DeprecationWarning,
            stacklevel=_importer_stacklevel(),
        )
        module = importlib.import_module(self.new)
        self.spec = module.__spec__
        return module

    def exec_module(self, module: ModuleType) -> None:
        """Nothing to run (the module at the new path is executed already); only give the module back
        its own ``__spec__``, which the import system has just replaced with the old path's (it keeps
        ``__name__``, ``__file__`` and ``__loader__``, and files the module in `sys.modules` under the
        old name as well)."""
        module.__spec__ = self.spec


class OldPathFinder(importlib.abc.MetaPathFinder):
    """Finds the old paths of `OLD_PATHS`."""

    def find_spec(
        self, fullname: str, path: Sequence[str] | None, target: ModuleType | None = None
    ) -> importlib.machinery.ModuleSpec | None:
        new = OLD_PATHS.get(fullname)
        if new is None:
            return None
        return importlib.machinery.ModuleSpec(fullname, _OldPathLoader(new))


def install() -> None:
    """Put one `OldPathFinder` first on `sys.meta_path` (a second call does nothing)."""
    if not any(isinstance(finder, OldPathFinder) for finder in sys.meta_path):
        sys.meta_path.insert(0, OldPathFinder())
