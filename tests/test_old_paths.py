"""Old import paths (tdsim.old_paths): each imports in both forms, warns naming the new path, and gives
the module at the new path itself; the table holds exactly the old names, and nothing else answers."""

from __future__ import annotations

import importlib
import os
import subprocess
import sys
import warnings
from collections.abc import Iterator
from pathlib import Path

import pytest

import tdsim
from tdsim.old_paths import OLD_PATHS, OldPathFinder

ROOT = Path(tdsim.__file__).resolve().parent

# the modules the package had at these paths (seven-line aliases, and the evaluation of outside
# policies, which plays games and so moved from analysis to studies), and one public name of each
OLD_NAMES = {
    "tdsim.analysis.learned": "paired_comparison",
    "tdsim.arrivals": "PeriodicArrivals",
    "tdsim.bounds": "bound_table",
    "tdsim.engagement": "earliest_engagement",
    "tdsim.geometry": "classify_contact",
    "tdsim.paper": "reproduce",
    "tdsim.params": "GameParams",
    "tdsim.plotting": "plot_run",
    "tdsim.records": "TABLES",
    "tdsim.report": "reproduction_tables",
    "tdsim.rootfind": "first_nonnegative",
    "tdsim.model.rootfind": "first_nonnegative",
    "tdsim.model.brent": "brentq",
    "tdsim.model.pieces": "KINDS_SAFE",
    "tdsim.runner": "execute",
    "tdsim.scenario": "load_scenario",
    "tdsim.viz.figures": "plot_run",
}


def _forget(old: str) -> None:
    """Undo an earlier import of the old path, so that the next one goes through the finder again."""
    sys.modules.pop(old, None)
    parent, _, child = old.rpartition(".")
    if getattr(sys.modules[parent], child, None) is importlib.import_module(OLD_PATHS[old]):
        delattr(sys.modules[parent], child)  # the import set it on the parent package


@pytest.fixture
def fresh() -> Iterator[None]:
    for old in OLD_PATHS:
        _forget(old)
    yield
    for old in OLD_PATHS:
        _forget(old)


def test_the_table_holds_exactly_the_old_names() -> None:
    assert sorted(OLD_PATHS) == sorted(OLD_NAMES)


@pytest.mark.parametrize("old", sorted(OLD_PATHS))
def test_no_file_at_an_old_path_and_a_real_module_at_the_new(old: str) -> None:
    rel = Path(*old.split(".")[1:])
    assert not rel.with_suffix(".py").exists() and not (ROOT / rel.with_suffix(".py")).exists()
    assert not (ROOT / rel).is_dir()
    new = importlib.import_module(OLD_PATHS[old])
    assert new.__spec__ is not None and new.__spec__.name == OLD_PATHS[old] == new.__name__


@pytest.mark.parametrize("old", sorted(OLD_PATHS))
def test_import_statement_warns_and_gives_the_new_module(fresh: None, old: str) -> None:
    new = OLD_PATHS[old]
    scope: dict[str, object] = {}
    with pytest.warns(DeprecationWarning, match=rf"^{old} is an old import path: import {new} instead") as caught:
        exec(f"import {old} as module", scope)
    assert scope["module"] is importlib.import_module(new)
    assert sys.modules[old] is sys.modules[new]
    # the module keeps its own identity: name, spec and file are the new path's
    assert sys.modules[new].__spec__.name == new and sys.modules[new].__name__ == new
    # the warning points at the line that imported, not into the import machinery
    assert [w.filename for w in caught if issubclass(w.category, DeprecationWarning)] == ["<string>"]


@pytest.mark.parametrize("old", sorted(OLD_PATHS))
def test_from_import_warns_and_gives_the_same_objects(fresh: None, old: str) -> None:
    name = OLD_NAMES[old]
    scope: dict[str, object] = {}
    with pytest.warns(DeprecationWarning, match=OLD_PATHS[old].replace(".", r"\.")):
        exec(f"from {old} import {name}", scope)
    assert scope[name] is getattr(importlib.import_module(OLD_PATHS[old]), name)


def test_import_module_and_the_warning_s_location(fresh: None) -> None:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        module = importlib.import_module("tdsim.engagement")
    assert module is importlib.import_module("tdsim.model.engagement")
    assert [(w.category, Path(w.filename).name) for w in caught] == [(DeprecationWarning, "test_old_paths.py")]


def test_a_second_import_does_not_warn_again(fresh: None) -> None:
    with pytest.warns(DeprecationWarning):
        importlib.import_module("tdsim.geometry")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        importlib.import_module("tdsim.geometry")


def test_a_script_sees_the_warning_under_default_filters(tmp_path: Path) -> None:
    script = tmp_path / "user_script.py"
    script.write_text("from tdsim.engagement import earliest_engagement\nimport tdsim.plotting\nprint('ran')\n")
    env = {**os.environ, "PYTHONPATH": str(ROOT.parent)}  # this checkout's tdsim, whatever is installed
    r = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=120, env=env)
    assert r.returncode == 0, r.stderr
    assert r.stdout == "ran\n"
    assert f"{script}:1: DeprecationWarning: tdsim.engagement is an old import path: import tdsim.model.engagement" in (
        r.stderr
    )
    assert f"{script}:2: DeprecationWarning: tdsim.plotting is an old import path: import tdsim.viz instead" in r.stderr


def test_other_names_are_not_found() -> None:
    with pytest.raises(ModuleNotFoundError, match=r"No module named 'tdsim\.no_such_module'"):
        importlib.import_module("tdsim.no_such_module")
    assert OldPathFinder().find_spec("tdsim.model.geometry", None) is None
    assert OldPathFinder().find_spec("geometry", None) is None


def test_installed_once_and_first() -> None:
    finders = [f for f in sys.meta_path if isinstance(f, OldPathFinder)]
    assert len(finders) == 1
    tdsim.old_paths.install()
    assert [f for f in sys.meta_path if isinstance(f, OldPathFinder)] == finders
    assert isinstance(sys.meta_path[0], OldPathFinder)


def test_a_dotted_strategy_path_through_an_old_module_resolves(fresh: None) -> None:
    # scenario files name plug-ins by dotted path; an old module path still reaches the class
    from tdsim.strategies import make_strategy

    with (
        pytest.warns(DeprecationWarning, match=r"tdsim\.io\.runner"),
        pytest.raises(ValueError, match=r"strategy='tdsim\.runner:execute'"),
    ):
        make_strategy("tdsim.runner:execute")
