"""Inputs that used to be accepted and must not be (scenario files, plug-in strategies,
`tdsim bound`), each refused with the field, the value and the rule."""

from __future__ import annotations

import re
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tdsim.io.scenario import ScenarioError, parse_scenario
from tdsim.strategies import make_strategy

REPO = Path(__file__).resolve().parents[2]
TDSIM = [sys.executable, "-m", "tdsim"]
BASE = "name: t\narrivals: {process: periodic, period: 2}\n"

ALIAS_BOMB = """\
a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]
b: &b [*a,*a,*a,*a,*a,*a,*a,*a,*a]
c: &c [*b,*b,*b,*b,*b,*b,*b,*b,*b]
d: &d [*c,*c,*c,*c,*c,*c,*c,*c,*c]
e: &e [*d,*d,*d,*d,*d,*d,*d,*d,*d]
f: &f [*e,*e,*e,*e,*e,*e,*e,*e,*e]
g: &g [*f,*f,*f,*f,*f,*f,*f,*f,*f]
h: &h [*g,*g,*g,*g,*g,*g,*g,*g,*g]
i: &i [*h,*h,*h,*h,*h,*h,*h,*h,*h]
"""


@pytest.mark.parametrize(
    ("text", "pattern"),
    [
        ("name: t\narrivals: {process: periodic, period: []}\n", r"arrivals\.period: empty list"),
        ("name: t\narrivals: {process: poisson, rate: []}\n", r"arrivals\.rate: empty list"),
        (BASE + "defender: {strategy: []}\n", r"defender\.strategy: empty list"),
        (BASE + "defender: {weight: []}\n", r"defender\.weight: empty list"),
        (BASE + "defender: {planner: []}\n", r"defender\.planner: empty list"),
        (BASE + "defender: {replan: []}\n", r"defender\.replan: empty list"),
        (BASE + "game: {target_radius: []}\n", r"game\.target_radius: empty list"),
        ("name: '..'\narrivals: {process: periodic, period: 2}\n", r"name: value '\.\.': a name may not be"),
        ("name: '.'\narrivals: {process: periodic, period: 2}\n", r"name: value '\.'"),
        ("name: '../x'\narrivals: {process: periodic, period: 2}\n", r"name: String should match pattern"),
        (BASE + "run: {seed: 9223372036854775808}\n", r"run\.seed: Input should be less than 9223372036854775808"),
        (BASE + "run: {seed: -1}\n", r"run\.seed: Input should be greater than or equal to 0"),
        (
            "name: t\narrivals: {process: periodic, period: 2, angles: {distribution: von_mises, mu: .nan}}\n",
            r"arrivals\.angles\.mu: .*finite",
        ),
        (BASE + "game: {target_radius: yes}\n", r"game\.target_radius: Input should be a valid number.*\(got True\)"),
        (BASE + "game: {speed_ratio: on}\n", r"game\.speed_ratio: .*\(got True\)"),
        (BASE + "run: {trials: true}\n", r"run\.trials: Input should be a valid integer \(got True\)"),
        (BASE + "run: {horizon: '100'}\n", r"run\.horizon: Input should be a valid number \(got '100'\)"),
        (BASE + "run: {lockstep: 1}\n", r"run\.lockstep: Input should be a valid boolean \(got 1\)"),
        (
            BASE + "run: {horizon: 1.0e+7}\n",
            r"about 5e\+06 arrivals .*run\.max_arrivals_per_trial=1000000",
        ),
        (
            "name: t\narrivals: {process: periodic, period: [1, 2, 3, 4, 5]}\nrun: {max_cells: 4}\n",
            r"the grid has 5 cells, more than run\.max_cells=4",
        ),
        (BASE + "defender: {strategy: 'a b:c'}\n", r"defender\.strategy: value 'a b:c': a dotted path must look like"),
    ],
)
def test_bad_scenarios_are_refused(text: str, pattern: str) -> None:
    with pytest.raises(ScenarioError) as ei:
        parse_scenario(text)
    assert re.search(pattern, str(ei.value)), str(ei.value)


def test_caps_are_overridable() -> None:
    plan = parse_scenario(BASE + "run: {horizon: 1.0e+7, max_arrivals_per_trial: 10000000}\n")
    assert plan.scenario.run.max_arrivals_per_trial == 10_000_000


def test_an_alias_bomb_is_refused_quickly() -> None:
    assert len(ALIAS_BOMB) < 600
    t0 = time.perf_counter()
    with pytest.raises(ScenarioError, match="expands to more than 100000 YAML nodes"):
        parse_scenario(ALIAS_BOMB)
    assert time.perf_counter() - t0 < 2.0
    with pytest.raises(ScenarioError, match="recursive"):
        parse_scenario("&a [*a]\n")


@pytest.mark.parametrize(
    ("target", "pattern"),
    [
        ("sys:exit", r"names a builtin_function_or_method, not a class or factory function; nothing was called"),
        ("code:interact", r"a factory function must be annotated to return a strategy class"),
        ("os:getcwd", r"nothing was called"),
        ("builtins:print", r"nothing was called"),
        ("tests.support.strategy_plugin:unannotated_factory", r"a factory function must be annotated"),
    ],
)
def test_dotted_paths_are_checked_before_anything_is_called(target: str, pattern: str) -> None:
    from tests.support import strategy_plugin

    with pytest.raises(ValueError, match=pattern):
        make_strategy(target)
    assert strategy_plugin.CALLS == []
    with pytest.raises(ScenarioError, match=pattern):
        parse_scenario(BASE + f"defender: {{strategy: '{target}'}}\n")


def test_annotated_factories_and_classes_still_work() -> None:
    assert make_strategy("tests.support.strategy_plugin:lowest_id_factory").name == "lowest_id"
    assert make_strategy("tests.support.strategy_plugin:LowestId").name == "lowest_id"


def tdsim(*args: str | Path, cwd: Path = REPO) -> subprocess.CompletedProcess[str]:
    return subprocess.run([*TDSIM, *map(str, args)], capture_output=True, text=True, timeout=120, cwd=cwd)


def test_validate_does_not_import_plugins_without_trust_code(tmp_path: Path) -> None:
    marker = tmp_path / "imported"
    (tmp_path / "noisy_plugin.py").write_text(
        f"open({str(marker)!r}, 'w').close()\n\n"
        "class S:\n    name = 's'\n\n    def choose(self, ctx):\n        return None\n"
    )
    scn = tmp_path / "s.yaml"
    scn.write_text(BASE + "defender: {strategy: 'noisy_plugin:S'}\n")
    r = tdsim("validate", scn, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "plug-ins (strategies, capture points) NOT imported" in r.stdout and "noisy_plugin:S" in r.stdout
    assert not marker.exists()
    r = tdsim("validate", scn, "--trust-code", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "imported and checked" in r.stdout and marker.exists()
    scn.write_text(BASE + "defender: {strategy: 'sys:exit'}\n")
    r = tdsim("validate", scn, "--trust-code", cwd=tmp_path)
    assert r.returncode == 2 and "error:" in r.stderr and "nothing was called" in r.stderr


@pytest.mark.parametrize(
    ("args", "pattern"),
    [
        (["--periods", "nan"], r"period nan: every period must be a finite number"),
        (["--periods", "inf"], r"period inf"),
        (["--periods", "1e-9"], r"must be a finite number >= 0\.01"),
        (["--periods", "1.9:3.2"], r"a range a:b needs integers"),
        (["--periods", "5:1"], r"a range a:b needs integers a <= b"),
        (["--periods", "1:100000"], r"more than 1000 periods"),
        (["--periods", ","], r"no period given"),
        (["--target-radius", "nan"], r"--target-radius=nan: must be a finite number"),
        (["--speed-ratio", "inf"], r"--speed-ratio=inf"),
    ],
)
def test_bound_refuses_bad_numbers(args: list[str], pattern: str) -> None:
    from typer.testing import CliRunner

    from tdsim.cli import app

    r = CliRunner().invoke(app, ["bound", *args])
    assert r.exit_code == 2, r.stdout
    assert r.exception is None or isinstance(r.exception, SystemExit)
    assert re.search(r"^error: .*" + pattern, r.stderr, re.M), r.stderr
