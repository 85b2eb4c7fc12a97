"""The layer rule, checked on the source: each module imports only from its own layer or below.

    model (params, geometry, rootfind, engagement, arrivals, bounds: pure, no SimPy, no files)
      <- engine (the SimPy game) <- strategies, reference (deciders and the validation simulator)
      <- io (scenario, records, runner) <- envs (learning environments)
      <- analysis (tables) <- viz (figures) <- studies <- cli

Old import paths (tdsim/geometry.py, ...) are aliases for users and scenario files; tdsim's own
modules never import them. Nothing imports the CLI.
"""

from __future__ import annotations

import ast
import importlib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "tdsim"
LAYERS = ["model", "engine", "strategies", "io", "envs", "analysis", "viz", "studies", "cli"]
PLACE = {"reference": "strategies", "__main__": "cli", "cli": "cli"}
FORBIDDEN_THIRD_PARTY = {
    "model": {"simpy", "pyarrow", "yaml", "pydantic", "matplotlib", "typer", "tqdm", "dask"},
    "engine": {"pyarrow", "yaml", "pydantic", "matplotlib", "typer", "tqdm", "dask"},
    "strategies": {"pyarrow", "yaml", "pydantic", "matplotlib", "typer", "dask"},
    "analysis": {"simpy", "matplotlib", "typer"},
    "viz": {"simpy", "typer"},
}


def _module_name(path: Path) -> str:
    rel = path.relative_to(ROOT.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _is_alias(path: Path) -> bool:
    return "sys.modules[__name__] = _module" in path.read_text()


MODULES = sorted(p for p in ROOT.rglob("*.py") if not _is_alias(p))
ALIASES = sorted(_module_name(p) for p in ROOT.rglob("*.py") if _is_alias(p))


def layer(module: str) -> str | None:
    parts = module.split(".")
    if parts[0] != "tdsim":
        return None
    if len(parts) == 1:
        return "model"  # the package's __init__ re-exports GameParams
    head = parts[1]
    return PLACE.get(head, head if head in LAYERS else None)


def _imports(path: Path) -> list[tuple[int, str]]:
    tree = ast.parse(path.read_text())
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.extend((node.lineno, a.name) for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out.append((node.lineno, node.module))
            # `from tdsim.model import geometry` imports tdsim.model.geometry
            out.extend((node.lineno, f"{node.module}.{a.name}") for a in node.names if node.module.startswith("tdsim"))
    return out


@pytest.mark.parametrize("path", MODULES, ids=[_module_name(p) for p in MODULES])
def test_module_imports_nothing_from_a_higher_layer(path: Path) -> None:
    me = _module_name(path)
    mine = layer(me)
    assert mine is not None, f"{me}: not in any layer; add it to tests/test_layers.py's map"
    importlib.import_module(me if me != "tdsim.__main__" else "tdsim.cli")
    for line, name in _imports(path):
        top = name.split(".")[0]
        assert top not in FORBIDDEN_THIRD_PARTY.get(mine, set()), f"{me}:{line} ({mine}) imports {name}"
        if top != "tdsim":
            continue
        assert not any(name == a or name.startswith(a + ".") for a in ALIASES), (
            f"{me}:{line} imports the old path {name}; use the new one"
        )
        theirs = layer(name)
        if theirs is None:
            continue  # a name imported from a package (e.g. `from tdsim import __version__`)
        assert LAYERS.index(theirs) <= LAYERS.index(mine), f"{me}:{line} ({mine}) imports {name} ({theirs})"
        if mine != "cli":
            assert theirs != "cli", f"{me}:{line} imports the CLI"


def test_views_read_tables_not_games() -> None:
    for path in (ROOT / "viz").rglob("*.py"):
        for line, name in _imports(path):
            assert not name.startswith(("tdsim.engine", "tdsim.io.runner", "tdsim.strategies")), (
                f"{_module_name(path)}:{line} imports {name}: views read only tables (and the model's closed forms)"
            )


OLD_PATHS = {
    "tdsim.params": "GameParams",
    "tdsim.geometry": "classify_contact",
    "tdsim.rootfind": "first_nonnegative",
    "tdsim.engagement": "earliest_engagement",
    "tdsim.bounds": "bound_table",
    "tdsim.arrivals": "PeriodicArrivals",
    "tdsim.records": "TABLES",
    "tdsim.scenario": "load_scenario",
    "tdsim.runner": "execute",
    "tdsim.report": "reproduction_tables",
    "tdsim.paper": "reproduce",
    "tdsim.plotting": "plot_run",
    "tdsim.viz.figures": "plot_run",
    "tdsim.engine": "run_trial",
    "tdsim.strategies": "register",
}


@pytest.mark.parametrize("old", sorted(OLD_PATHS))
def test_old_import_paths_keep_working(old: str) -> None:
    mod = importlib.import_module(old)
    assert hasattr(mod, OLD_PATHS[old])


def test_dotted_strategy_path_of_a_builtin_module_still_resolves() -> None:
    from tdsim.strategies import make_strategy

    assert make_strategy("tdsim.strategies:WeightedDistance", 0.25).name == "weighted_distance"
    assert make_strategy("tdsim.strategies.builtin:EarliestEngagement").name == "earliest_engagement"
