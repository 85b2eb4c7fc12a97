"""The README's and the documentation site's code blocks run, and say what they check.

* Every ``python`` block runs (Sybil parses the Markdown), in a working folder that holds
  ``scenarios/`` and a small run of the quick start in ``results/quickstart`` (2 trials, horizon
  200), so the blocks read tables the way a user's would after ``make demo``. A block starts with a
  fresh namespace unless its first line is ``# continues the block above``; blocks check what their
  comments claim with ``assert``.
* Every shell block names commands that exist: ``tdsim COMMAND`` is a command of the app and its
  ``--options`` are that command's; ``make TARGET`` is a target of the Makefile.
* Every ``yaml`` block that is a scenario (it has ``name:`` and ``arrivals:``) is a valid one.
* The generated reference pages list every scenario key, every table column and every command.
"""

from __future__ import annotations

import importlib.util
import re
import shlex
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

import pytest
import yaml
from sybil import Example, Sybil
from sybil.parsers.markdown import CodeBlockParser

from tdsim.strategies import registry

ROOT = next(p for p in Path(__file__).resolve().parents if (p / "pyproject.toml").exists())
"""The checkout (found upwards, so the file may move within tests/)."""
DOCUMENTS = sorted([ROOT / "README.md", *(p for p in (ROOT / "docs").rglob("*.md") if "_hooks" not in p.parts)])
CONTINUES = "# continues the block above"
SHELL_LANGUAGES = ("bash", "sh", "shell", "console")


def _ids(paths: list[Path]) -> list[str]:
    return [str(p.relative_to(ROOT)) for p in paths]


def reference_pages() -> ModuleType:
    """The generator module of the reference pages (docs/_hooks/reference_pages.py)."""
    name = "tdsim_docs_reference_pages"
    if name not in sys.modules:
        spec = importlib.util.spec_from_file_location(name, ROOT / "docs" / "_hooks" / "reference_pages.py")
        assert spec is not None and spec.loader is not None
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        spec.loader.exec_module(module)
    return sys.modules[name]


# --------------------------------------------------------------------------------------
# python blocks
# --------------------------------------------------------------------------------------


def _run_python(example: Example) -> None:
    source: str = example.parsed
    if not source.lstrip().startswith(CONTINUES):
        example.namespace.clear()
        example.namespace["__name__"] = "__docs__"
    code = compile(source, f"{example.path}:{example.line}", "exec")
    exec(code, example.namespace)


def _blocks(path: Path, language: str) -> list[tuple[int, str]]:
    """(line, text) of every fenced block of a language, parsed by Sybil."""
    found: list[tuple[int, str]] = []

    def keep(example: Example) -> None:
        found.append((example.line, example.parsed))

    document = Sybil([CodeBlockParser(language=language, evaluator=keep)], path=str(ROOT)).parse(path)
    for example in document.examples():
        example.evaluate()
    return found


@pytest.fixture(scope="module")
def docs_workdir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A folder as a user's after `make demo`, at a size the tests afford."""
    from tdsim.io.runner import execute
    from tdsim.io.scenario import load_scenario

    work = tmp_path_factory.mktemp("docs")
    (work / "scenarios").symlink_to(ROOT / "scenarios")
    plan = load_scenario(ROOT / "scenarios" / "quickstart.yaml", {"run.trials": 2, "run.horizon": 200.0})
    execute(plan, work / "results" / "quickstart", workers=1, progress=False, report=lambda _msg: None)
    return work


PYTHON_DOCUMENTS = [p for p in DOCUMENTS if "```python" in p.read_text()]


@pytest.mark.parametrize("path", PYTHON_DOCUMENTS, ids=_ids(PYTHON_DOCUMENTS))
def test_python_blocks_run(path: Path, docs_workdir: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(docs_workdir)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    # a page may register a strategy name: the registry is left as the page found it, so later
    # tests see only the built-in names
    monkeypatch.setattr(registry, "_REGISTRY", dict(registry._REGISTRY))
    document = Sybil([CodeBlockParser(language="python", evaluator=_run_python)], path=str(ROOT)).parse(path)
    examples = list(document.examples())
    assert examples, f"{path.name}: no python block found"
    for example in examples:
        example.evaluate()


def test_a_block_that_continues_says_so() -> None:
    """A block that uses a name it does not define would fail above; this checks the marker's spelling."""
    for path in PYTHON_DOCUMENTS:
        for line, text in _blocks(path, "python"):
            first = text.lstrip().splitlines()[0] if text.strip() else ""
            if first.startswith("# continue"):
                assert first == CONTINUES, f"{path.name}:{line}: write the marker as {CONTINUES!r}"


# --------------------------------------------------------------------------------------
# shell blocks
# --------------------------------------------------------------------------------------


def _make_targets() -> set[str]:
    text = (ROOT / "Makefile").read_text()
    return set(re.findall(r"^([A-Za-z][A-Za-z0-9_.-]*):", text, flags=re.M))


def _command_lines(path: Path) -> list[tuple[int, list[str]]]:
    """(line, words) of every command in the shell blocks, comments, prompts and brackets removed."""
    found: list[tuple[int, list[str]]] = []
    for language in SHELL_LANGUAGES:
        for line, text in _blocks(path, language):
            for offset, raw in enumerate(text.splitlines()):
                command = raw.split(" #")[0].strip().removeprefix("$ ")
                if raw.lstrip().startswith("#") or not command:
                    continue
                for part in re.split(r"&&|;|\|\|", command):
                    words = shlex.split(re.sub(r"[\[\]]", " ", part).replace("|", " "), comments=True)
                    while words and ("=" in words[0] and not words[0].startswith("-")):
                        words = words[1:]  # VARIABLE=value prefixes
                    if words:
                        found.append((line + offset + 1, words))
    return found


SHELL_DOCUMENTS = [p for p in DOCUMENTS if any(f"```{lang}" in p.read_text() for lang in SHELL_LANGUAGES)]


@pytest.mark.parametrize("path", SHELL_DOCUMENTS, ids=_ids(SHELL_DOCUMENTS))
def test_shell_blocks_name_commands_that_exist(path: Path) -> None:
    commands: dict[str, Any] = reference_pages().cli_commands()
    targets = _make_targets()
    problems: list[str] = []
    for line, words in _command_lines(path):
        if words[:3] == ["python", "-m", "tdsim"]:
            words = ["tdsim", *words[3:]]
        if words[0] == "tdsim":
            if len(words) < 2 or words[1] not in commands:
                problems.append(f"line {line}: `tdsim {' '.join(words[1:2])}` is not a command")
                continue
            command = commands[words[1]]
            known = {o for p in command.params for o in (*p.opts, *p.secondary_opts)} | {"--help"}
            for word in words[2:]:
                option = word.split("=")[0]
                if option.startswith("--") and option not in known:
                    problems.append(f"line {line}: `tdsim {words[1]}` has no option {option}")
        elif words[0] == "make":
            problems += [f"line {line}: no make target {t!r}" for t in words[1:] if "=" not in t and t not in targets]
    assert not problems, f"{path.name}:\n" + "\n".join(problems)


@pytest.mark.parametrize("path", DOCUMENTS, ids=_ids(DOCUMENTS))
def test_files_named_exist(path: Path) -> None:
    """A scenario, example, benchmark or module the text names is in the checkout."""
    named = re.findall(
        r"\b((?:scenarios|examples|benchmarks|tdsim)/[A-Za-z0-9_./-]+\.(?:py|yaml|html|json))", path.read_text()
    )
    missing = sorted({n for n in named if not (ROOT / n).exists()})
    assert not missing, f"{path.name} names files that do not exist: {missing}"


@pytest.mark.parametrize("path", DOCUMENTS, ids=_ids(DOCUMENTS))
def test_prose_names_commands_that_exist(path: Path) -> None:
    """Inline code such as `tdsim replay OUT` or `make paper-quick` names a real command or target."""
    text = path.read_text()
    commands = set(reference_pages().cli_commands())
    targets = _make_targets()
    named = re.findall(r"`tdsim ([a-z][a-z-]*)", text)
    missing = sorted({c for c in named if c not in commands})
    missing += sorted({f"make {t}" for t in re.findall(r"`make ([a-z][a-z-]*)", text) if t not in targets})
    assert not missing, f"{path.name} names commands that do not exist: {missing}"


# --------------------------------------------------------------------------------------
# yaml blocks
# --------------------------------------------------------------------------------------

YAML_DOCUMENTS = [p for p in DOCUMENTS if "```yaml" in p.read_text()]


@pytest.mark.parametrize("path", YAML_DOCUMENTS, ids=_ids(YAML_DOCUMENTS))
def test_scenario_blocks_are_valid(path: Path) -> None:
    from tdsim.io.scenario import parse_scenario

    checked = 0
    for line, text in _blocks(path, "yaml"):
        data = yaml.safe_load(text)
        if isinstance(data, dict) and "name" in data and "arrivals" in data:
            parse_scenario(text, source=f"{path.name}:{line}", trust_code=False)
            checked += 1
    assert checked, f"{path.name}: a yaml block, but none is a scenario (name: and arrivals:)"


# --------------------------------------------------------------------------------------
# one import path per name
# --------------------------------------------------------------------------------------

OLD_ROOT_PATHS = "arrivals|bounds|engagement|geometry|paper|params|plotting|records|report|rootfind|runner|scenario"
"""Modules of the package root that only alias a module's older path (`tdsim.engagement` is
`tdsim.model.engagement`): the documentation teaches the real paths only."""


@pytest.mark.parametrize("path", DOCUMENTS, ids=_ids(DOCUMENTS))
def test_docs_teach_the_real_module_paths(path: Path) -> None:
    text = path.read_text().replace("metadata keys\n`tdsim.scenario`", "")
    old = re.compile(rf"\btdsim\.({OLD_ROOT_PATHS})\b|\bfrom tdsim import ({OLD_ROOT_PATHS})\b")
    found = [m.group(0) for m in old.finditer(text)]
    assert not found, f"{path.name} names older module paths {sorted(set(found))}: name the real module"


ISSUE_NUMBER = re.compile(r"\bissues?[ -]?#?\d+", re.IGNORECASE)


@pytest.mark.parametrize("path", [*DOCUMENTS, ROOT / "CHANGELOG.md"], ids=_ids([*DOCUMENTS, ROOT / "CHANGELOG.md"]))
def test_docs_name_no_internal_issue_numbers(path: Path) -> None:
    assert "issue" not in path.name.lower()
    found = ISSUE_NUMBER.findall(path.read_text())
    assert not found, f"{path.name}: {found}: say what changed (history goes to CHANGELOG.md, without numbers)"


def test_cli_help_names_no_internal_issue_numbers() -> None:
    assert not ISSUE_NUMBER.findall(reference_pages().cli_page())


def test_package_names_no_internal_issue_numbers() -> None:
    """Docstrings, comments and package data speak to users: no issue numbers in tdsim/ or scenarios/."""
    found = [
        f"{p.relative_to(ROOT)}: {m}"
        for folder in ("tdsim", "scenarios")
        for p in sorted((ROOT / folder).rglob("*"))
        if p.suffix in (".py", ".yaml", ".html", ".json") and "__pycache__" not in p.parts
        for m in ISSUE_NUMBER.findall(p.read_text())
    ]
    assert not found, found


# --------------------------------------------------------------------------------------
# generated reference pages
# --------------------------------------------------------------------------------------


def _leaf_paths(model: Any, prefix: str = "") -> list[str]:
    """Every key of a pydantic section, walked independently of the generator."""
    from pydantic import BaseModel

    paths: list[str] = []
    for name, field in model.model_fields.items():
        subs = [
            m
            for m in getattr(field.annotation, "__args__", (field.annotation,))
            if isinstance(m, type) and issubclass(m, BaseModel)
        ]
        whole_section = subs and all(
            isinstance(m, type) and (issubclass(m, BaseModel) or m is type(None))
            for m in getattr(field.annotation, "__args__", (field.annotation,))
        )
        if not whole_section:
            paths.append(prefix + name)
        for sub in subs:
            paths += _leaf_paths(sub, f"{prefix}{name}.")
    return paths


def test_scenario_reference_lists_every_key() -> None:
    from tdsim.io.scenario_schema import Scenario

    pages = reference_pages()
    keys = {k.path: k for k in pages.scenario_keys()}
    expected = _leaf_paths(Scenario)
    assert set(expected) == set(keys), set(expected) ^ set(keys)
    page = pages.scenario_page()
    for path in expected:
        section, _, name = path.rpartition(".")
        heading = f"## `{section}:`" if section else "## Top level"
        part = page.split(heading, 1)[1].split("\n## ", 1)[0]
        assert f"| `{name}` |" in part, f"{path} missing from its section of the scenario page"
        assert keys[path].description, f"{path}: no sentence in the scenario reference (add it to DESCRIPTIONS)"


def test_scenario_reference_marks_the_sweep_keys() -> None:
    """A key marked as sweeping expands to cells: two values give two cells."""
    from tdsim.io.scenario import parse_scenario

    sweeps = {k.path for k in reference_pages().scenario_keys() if k.sweeps}
    assert {"game.speed_ratio", "arrivals.period", "defender.weight", "team.size"} <= sweeps
    assert "run.horizon" not in sweeps and "record" not in sweeps
    text = "name: s\narrivals: {process: periodic, period: [2, 4]}\ndefender: {weight: 0.5}"
    assert len(parse_scenario(text).cells) == 2


def test_tables_reference_lists_every_column() -> None:
    from tdsim.engine.schema import COLUMNS, LABELS

    pages = reference_pages()
    page = pages.tables_page()
    for name, _ in LABELS:
        assert f"| `{name}` |" in page and pages.COLUMN_NOTES.get(name), name
    for table, columns in COLUMNS.items():
        part = page.split(f"## `{table}`", 1)[1].split("\n## ", 1)[0]
        for name, _ in columns:
            assert f"| `{name}` |" in part, f"{table}.{name} missing from the tables page"
            assert pages.COLUMN_NOTES.get(f"{table}.{name}"), f"{table}.{name}: no sentence (add it to COLUMN_NOTES)"


def test_cli_reference_lists_every_command_and_option() -> None:
    pages = reference_pages()
    page = pages.cli_page()
    commands = pages.cli_commands()
    assert {"run", "validate", "replay", "plot"} <= set(commands)
    for name, command in commands.items():
        part = page.split(f"## `tdsim {name}`", 1)[1].split("\n## ", 1)[0]
        for p in command.params:
            if p.param_type_name == "option" and p.name != "help":
                assert f"`{p.opts[0]}`" in part, f"tdsim {name} {p.opts[0]} missing from the CLI page"


def test_readme_is_a_front_page() -> None:
    """At most 250 lines, the two quick-start commands, the picture, and links to the errata and the site."""
    text = (ROOT / "README.md").read_text()
    assert len(text.splitlines()) <= 250
    assert "```bash\nmake demo\nmake test\n```" in text
    assert "(docs/replay.png)" in text and (ROOT / "docs" / "replay.png").exists()
    for link in re.findall(r"\]\(((?:docs/|CHANGELOG)[^)#]*)", text):
        assert (ROOT / link).exists(), f"README links to {link}, which does not exist"
    assert "(docs/papers/errata.md)" in text


def test_changelog_keeps_a_changelog() -> None:
    """An Unreleased section, then versions with dates, newest first, the package's version among them."""
    import tomllib

    text = (ROOT / "CHANGELOG.md").read_text()
    releases = re.findall(r"^## \[([^\]]+)\](?: - (\d{4}-\d{2}-\d{2}))?$", text, flags=re.M)
    assert releases and releases[0] == ("Unreleased", ""), "the first section is ## [Unreleased]"
    assert all(date for _, date in releases[1:]), "every released version has a date"
    dates = [date for _, date in releases[1:]]
    assert dates == sorted(dates, reverse=True), "newest version first"
    version = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
    assert version in [name for name, _ in releases]
    kinds = set(re.findall(r"^### (.+)$", text, flags=re.M))
    assert kinds <= {"Added", "Changed", "Deprecated", "Removed", "Fixed", "Security"}, kinds
