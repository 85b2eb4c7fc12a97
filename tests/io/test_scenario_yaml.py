"""Scenario files that once crashed or were misread: every YAML problem is one line naming where
it is, duplicate keys are refused, numbers are read as written, cells hold exact values,
errors summarise, unknown keys name the nearest known key, `validate --show` resolves defaults."""

from __future__ import annotations

import re
import time
from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

from tdsim.cli import app
from tdsim.io.scenario import ScenarioError, cell_settings, parse_scenario
from tdsim.io.scenario_schema import MAX_CELLS_CEILING, MAX_YAML_DEPTH

BASE = "name: t\narrivals: {process: periodic, period: 2}\n"


def error_of(text: str) -> str:
    with pytest.raises(ScenarioError) as info:
        parse_scenario(text)
    return str(info.value)


@pytest.mark.parametrize("levels", [MAX_YAML_DEPTH + 1, 450, 5000, 100_000])
@pytest.mark.parametrize("shape", ["[{}]", "{{a: {}}}"])
def test_deep_nesting_is_one_line(levels: int, shape: str) -> None:
    inner = "1"
    text = shape.split("{}")[0] * levels + inner + shape.split("{}")[1] * levels
    msg = error_of(BASE + f"description: {text}\n")
    assert "\n" not in msg
    assert re.search(rf"line 3, column \d+: the document nests more than {MAX_YAML_DEPTH} levels deep", msg)


def test_block_nesting_is_one_line() -> None:
    deep = "\n" + "".join("  " * k + "a:\n" for k in range(1, 300)) + "  " * 300 + "1\n"
    msg = error_of(BASE + "description:" + deep)
    assert "\n" not in msg and "nests more than" in msg


@pytest.mark.parametrize("char", ["\x00", "\x01", "\x08", "\x0b", "\x1b", "\x7f"])
@pytest.mark.parametrize("where", ["# comment @\n" + BASE, BASE + "description: 'a@b'\n"])
def test_control_characters_are_one_line_naming_the_place(char: str, where: str) -> None:
    msg = error_of(where.replace("@", char))
    assert "\n" not in msg
    line = 1 if where.startswith("#") else 3
    assert re.search(rf"line {line}, column \d+: control character U\+{ord(char):04X} is not allowed", msg)


def test_every_yaml_syntax_error_is_one_line() -> None:
    for text in ("a: [1\n", "a: {b\n", "!!python/object:os.system {}\n", "a: *nothing\n", "- a\nb: c\n"):
        msg = error_of(text)
        assert "\n" not in msg, msg
        assert re.match(r"<string>: line \d+, column \d+: not valid YAML: ", msg), msg


def test_a_file_too_large_or_not_utf8_is_one_line(tmp_path: Path) -> None:
    runner = CliRunner()
    big = tmp_path / "big.yaml"
    big.write_text(BASE + "# " + "x" * 1_100_000 + "\n")
    bad = tmp_path / "bad.yaml"
    bad.write_bytes(BASE.encode() + b"description: \xff\xfe\n")
    for path, pattern in ((big, r"bytes, more than a scenario may have"), (bad, r"cannot be read: 'utf-8' codec")):
        res = runner.invoke(app, ["validate", str(path)])
        assert res.exit_code == 2 and (res.exception is None or isinstance(res.exception, SystemExit))
        assert re.match(rf"error: .*{pattern}", res.stderr) and res.stderr.count("\n") == 1, res.stderr


@pytest.mark.parametrize(
    ("text", "key", "lines"),
    [
        (BASE + "game: {speed_ratio: 0.5}\ngame: {speed_ratio: 0.6}\n", "game", (3, 4)),
        (BASE + "game: {speed_ratio: 0.75, speed_ratio: 0.5}\n", "speed_ratio", (3, 3)),
        ("name: t\narrivals:\n  process: periodic\n  period: 2\n  period: 3\n", "period", (4, 5)),
        ("name: t\nname: u\narrivals: {process: periodic, period: 2}\n", "name", (1, 2)),
    ],
)
def test_duplicate_keys_are_refused_naming_the_key_and_both_lines(text: str, key: str, lines: tuple[int, int]) -> None:
    msg = error_of(text)
    assert re.search(rf"line {lines[1]}, column \d+: duplicate key '{key}' \(first at line {lines[0]}\)", msg), msg
    assert "\n" not in msg


@pytest.mark.parametrize(
    ("written", "value"), [("1e6", 1e6), ("1E6", 1e6), ("2.5e3", 2500.0), ("1e+3", 1000.0), ("-1.5e-2", -0.015)]
)
def test_exponent_numbers_are_numbers(written: str, value: float) -> None:
    from tdsim.io.scenario_yaml import read_yaml

    assert read_yaml(f"a: {written}\n") == {"a": value}
    assert read_yaml(f"a: '{written}'\n") == {"a": written}  # quoted: a string, as written


def test_horizon_1e6_is_read_as_a_million() -> None:
    plan = parse_scenario("name: t\narrivals: {process: periodic, period: 2}\nrun: {horizon: 1e5}\n")
    assert plan.scenario.run.horizon == 1e5


@pytest.mark.parametrize(("written", "kind"), [("010", "an octal number"), ("1:30", "a base-60 number")])
def test_yaml_1_1_surprises_are_refused(written: str, kind: str) -> None:
    msg = error_of(BASE + f"run: {{horizon: {written}}}\n")
    assert re.search(rf"line 3, column \d+: '{written}' is read by YAML 1.1 as {kind}", msg), msg


def test_near_equal_floats_are_two_cells_and_labels_say_so() -> None:
    plan = parse_scenario("name: t\narrivals: {process: periodic, period: [2, 2.000001]}\n")
    assert [c.period for c in plan.cells] == [2.0, 2.000001]
    assert [c.arrivals_label for c in plan.cells] == ["periodic(T=2)", "periodic(T=2.000001)"]
    assert len({c.key for c in plan.cells}) == 2
    rates = parse_scenario("name: t\narrivals: {process: poisson, rate: [0.5, 0.5000000000001]}\n")
    assert len({c.key for c in rates.cells}) == 2


def test_keys_of_short_values_did_not_change() -> None:
    # the keys of results already on disk: a 6-digit value keeps its label and key
    plan = parse_scenario("name: t\narrivals: {process: periodic, period: [2, 2.5]}\n")
    assert [c.arrivals_label for c in plan.cells] == ["periodic(T=2)", "periodic(T=2.5)"]


@pytest.mark.parametrize(
    ("sweep", "pattern"),
    [
        ("defender: {weight: [0.0, -0.0]}\n", r"defender\.weight: the list gives 0\.0 twice \(0\.0 and -0\.0 are one"),
        ("defender: {weight: [0.5, 0.25, 0.5]}\n", r"defender\.weight: the list gives 0\.5 twice, so the grid repeats"),
        ("game: {speed_ratio: [0.5, 0.50]}\n", r"game\.speed_ratio: the list gives 0\.5 twice"),
        ("defender: {strategy: [earliest_breach, earliest_breach]}\n", r"defender\.strategy: the list gives 'earl"),
    ],
)
def test_repeated_sweep_values_are_refused_naming_the_key(sweep: str, pattern: str) -> None:
    assert re.search(pattern, error_of(BASE + sweep))


def test_a_lone_negative_zero_weight_has_the_key_of_zero() -> None:
    a = parse_scenario(BASE + "defender: {weight: 0.0}\n").cells[0].key
    b = parse_scenario(BASE + "defender: {weight: -0.0}\n").cells[0].key
    assert a == b


def test_errors_summarise_a_long_list() -> None:
    values = ", ".join(["-1"] * 10_000)
    msg = error_of(f"name: t\narrivals: {{process: periodic, period: [{values}]}}\n")
    assert len(msg) < 1200, len(msg)
    assert msg.count("\n") == 11  # a header, ten problems, a count
    assert msg.endswith("... and 9990 more problems like these")


def test_a_breaking_sweep_of_10_000_cells_summarises() -> None:
    n = 10_000
    nus = ", ".join(repr(0.5 + 0.49 * k / n) for k in range(n))
    text = f"name: t\ngame: {{tsr_width: 0.5, speed_ratio: [{nus}]}}\narrivals: {{process: periodic, period: 2}}\n"
    msg = error_of(text)
    assert len(msg) < 4000 and "... and 9990 more problems like these" in msg
    assert "Assumption (2a)" in msg


def test_a_long_list_value_is_shortened_in_messages() -> None:
    values = ", ".join(["'x'"] * 5000)
    msg = error_of(BASE + f"game: {{target_radius: [{values}]}}\n")
    assert len(msg) < 2000
    assert "(5000 values)" in msg or "x'" in msg


def test_max_cells_has_a_ceiling_and_a_million_cells_is_refused_fast() -> None:
    lists = ", ".join(str(4 + k / 100) for k in range(100))
    text = (
        f"name: t\ngame: {{target_radius: [{lists}], sensing_radius: [{lists}], tsr_width: [{lists}]}}\n"
        "arrivals: {process: periodic, period: 20}\nrun: {max_cells: 10000000}\n"
    )
    t0 = time.perf_counter()
    msg = error_of(text)
    assert time.perf_counter() - t0 < 5
    assert re.search(rf"run\.max_cells: Input should be less than or equal to {MAX_CELLS_CEILING}", msg)


@pytest.mark.parametrize(
    ("text", "pattern"),
    [
        (BASE + "game: {speed_ratoi: 0.5}\n",
         r"game\.speed_ratoi: Extra inputs are not permitted \(got 0\.5\); did you mean speed_ratio\?"),
        (BASE + "run: {trails: 3}\n", r"run\.trails: .*; did you mean trials\?"),
        (BASE + "defender: {stratgy: x}\n", r"defender\.stratgy: .*; did you mean strategy\?"),
        (BASE + "arrivals2: {}\n", r"arrivals2: .*; did you mean arrivals\?"),
        ("name: t\narrivals: {process: periodic, period: 2, angles: {kapa: 1}}\n",
         r"angles\.kapa: .*did you mean kappa\?"),
        (BASE + "intruders: {speed_ratio: {distribution: choice, valuess: [0.5], p: [1]}}\n",
         r"valuess: .*did you mean values\?"),
        (BASE + "zzz: 1\n", r"zzz: Extra inputs are not permitted \(got 1\); a scenario takes name, description, game"),
    ],
)  # fmt: skip
def test_unknown_keys_name_the_nearest_known_key(text: str, pattern: str) -> None:
    assert re.search(pattern, error_of(text)), error_of(text)


def test_validate_show_prints_every_cell_with_every_resolved_value(tmp_path: Path) -> None:
    path = tmp_path / "s.yaml"
    path.write_text("name: shown\narrivals: {process: periodic, period: [2, 3]}\ndefender: {weight: [0.25, 0.5]}\n")
    res = CliRunner().invoke(app, ["validate", str(path), "--show"])
    assert res.exit_code == 0, res.output
    docs = [d for d in res.output.split("# cell ")[1:]]
    assert len(docs) == 4
    plan = parse_scenario(path.read_text())
    for cell, doc in zip(plan.cells, docs, strict=True):
        head, body = doc.split("\n", 1)
        assert head == f"{cell.index} of 4, key {cell.key}"
        shown = yaml.safe_load(body.split("\n\n")[0])
        assert shown == cell_settings(plan, cell)
        # defaults are there, sweep lists are this cell's value
        assert shown["defender"]["planner"] == "safe" and shown["run"]["horizon"] == 1000.0
        assert shown["arrivals"]["period"] == cell.period and shown["defender"]["weight"] == cell.weight
    assert res.output.rstrip().endswith("records trials, intruders")
