"""The layer rule, checked on the source: each module imports only from its own layer or below.

    model (params, geometry, rootfind, engagement, arrivals, bounds: pure, no SimPy, no files)
      <- engine (the SimPy game) <- strategies, reference (deciders and the validation simulator)
      <- io (scenario, records, runner) <- envs (learning environments)
      <- analysis (tables) <- viz (figures) <- studies <- cli

Old import paths (``tdsim.geometry``, ...: `tdsim.old_paths`) are served for users and scenario
files; tdsim's own modules never import them. Nothing imports the CLI. No layer has an import
cycle among its modules' module-level imports (an import inside a function body runs late and
is not counted; nor are imports only for type checking).
"""

from __future__ import annotations

import ast
import importlib
from pathlib import Path

import pytest

from tdsim.old_paths import OLD_PATHS

ROOT = Path(__file__).resolve().parents[1] / "tdsim"
LAYERS = ["model", "engine", "strategies", "io", "envs", "analysis", "viz", "studies", "cli"]
PLACE = {"reference": "strategies", "__main__": "cli", "cli": "cli", "old_paths": "model"}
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


MODULES = sorted(ROOT.rglob("*.py"))
ALIASES = sorted(OLD_PATHS)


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


def test_analysis_reads_tables_not_games() -> None:
    for path in (ROOT / "analysis").rglob("*.py"):
        for line, name in _imports(path):
            assert not name.startswith(("tdsim.engine", "tdsim.envs", "tdsim.io.runner", "tdsim.strategies")), (
                f"{_module_name(path)}:{line} imports {name}: analysis reads only tables (and the model's closed forms)"
            )


def test_dotted_strategy_path_of_a_builtin_module_still_resolves() -> None:
    from tdsim.strategies import make_strategy

    assert make_strategy("tdsim.strategies:WeightedDistance", 0.25).name == "weighted_distance"
    assert make_strategy("tdsim.strategies.builtin:EarliestEngagement").name == "earliest_engagement"


# --------------------------------------------------------------------------------------
# no import cycles inside a layer
# --------------------------------------------------------------------------------------

NAMES = {_module_name(p): p for p in MODULES}


def _module_level_imports(path: Path) -> set[str]:
    """The tdsim modules a module imports when it is itself imported: statements outside function
    and class bodies and outside ``if TYPE_CHECKING:`` blocks; ``from pkg import mod`` counts as
    ``pkg.mod`` when that is a module, else as ``pkg``."""
    found: set[str] = set()

    def visit(body: list[ast.stmt]) -> None:
        for node in body:
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
                continue
            if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
                visit(node.orelse)
                continue
            if isinstance(node, ast.Import):
                found.update(a.name for a in node.names if a.name in NAMES)
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module in NAMES:
                for a in node.names:
                    found.add(f"{node.module}.{a.name}" if f"{node.module}.{a.name}" in NAMES else node.module)
            for field in ("body", "orelse", "finalbody", "handlers"):
                inner = getattr(node, field, None)
                if isinstance(inner, list):
                    visit(inner)

    visit(ast.parse(path.read_text()).body)
    return found


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of the directed graph as a list of nodes (first == last), or None."""
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    path: list[str] = []

    def walk(node: str) -> list[str] | None:
        state[node] = 1
        path.append(node)
        for nxt in sorted(graph[node]):
            if state.get(nxt) == 1:
                return [*path[path.index(nxt) :], nxt]
            if nxt not in state and (found := walk(nxt)) is not None:
                return found
        path.pop()
        state[node] = 2
        return None

    for start in sorted(graph):
        if start not in state and (found := walk(start)) is not None:
            return found
    return None


def test_cycle_finder_finds_a_cycle() -> None:
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": set()}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set(), "c": {"a", "b"}}) is None
    assert _cycle({"a": {"a"}}) == ["a", "a"]


@pytest.mark.parametrize("name", LAYERS)
def test_no_import_cycle_inside_a_layer(name: str) -> None:
    members = {m for m in NAMES if layer(m) == name}
    graph = {m: {n for n in _module_level_imports(NAMES[m]) if n in members and n != m} for m in members}
    cycle = _cycle(graph)
    assert cycle is None, f"{name}: import cycle {' -> '.join(cycle or [])}"
