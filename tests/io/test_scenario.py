"""Tests of tdsim.io.scenario (YAML -> validated plan of cells) and of `tdsim validate` / `tdsim run`
on invalid files: every error names the dotted path, the offending value and the rule, and
nothing is written before the whole file validates."""

from __future__ import annotations

import itertools
import re
import subprocess
import sys
from pathlib import Path

import pytest

from tdsim.io.scenario import ScenarioError, load_scenario, parse_scenario
from tdsim.model.arrivals import BatchArrivals, PeriodicArrivals, PoissonArrivals, VonMisesAngles
from tdsim.model.params import PAPER_PARAMS

REPO = Path(__file__).resolve().parents[2]
QUICKSTART = REPO / "scenarios" / "quickstart.yaml"
TDSIM = [sys.executable, "-m", "tdsim"]  # the environment running the tests, wherever it lives
BASE = "name: t\narrivals: {process: periodic, period: 2}\n"


def error_of(text: str) -> str:
    with pytest.raises(ScenarioError) as ei:
        parse_scenario(text)
    return str(ei.value)


# --------------------------------------------------------------------------------------
# valid files
# --------------------------------------------------------------------------------------


def test_quickstart_is_one_cell() -> None:
    plan = parse_scenario(QUICKSTART.read_text())
    assert len(plan.cells) == 1
    sc = plan.scenario
    assert sc.name == "quickstart"
    assert (sc.run.horizon, sc.run.trials, sc.run.seed) == (1000.0, 10, 2023)
    assert sc.record == ["trials", "intruders", "defender_path", "intruder_path"]  # make demo writes a replay
    assert plan.n_trials == 10
    c = plan.cells[0]
    assert c.params == PAPER_PARAMS
    assert isinstance(c.arrivals, PeriodicArrivals) and c.arrivals.period == 2.0
    assert (c.period, c.strategy, c.weight) == (2.0, "weighted_distance", 0.25)
    assert c.options.planner == "safe" and c.options.first_intruder == "paper"
    assert c.options.record_path and c.options.record_intruder_path and not c.options.record_events
    assert load_scenario(QUICKSTART).cells[0].key == c.key


def test_lists_expand_to_the_cartesian_product() -> None:
    text = (
        "name: grid\n"
        "game: {speed_ratio: [0.5, 0.75]}\n"
        "arrivals: {process: periodic, period: [1, 2, 4]}\n"
        "defender: {strategy: weighted_distance, weight: [0, 0.5, 1], planner: [safe, eq8]}\n"
        "run: {trials: 3}\n"
    )
    plan = parse_scenario(text)
    got = [(c.params.speed_ratio, c.period, c.weight, c.options.planner) for c in plan.cells]
    want = list(itertools.product([0.5, 0.75], [1.0, 2.0, 4.0], [0.0, 0.5, 1.0], ["safe", "eq8"]))
    assert sorted(got) == sorted(want)
    assert len(got) == 36 == len(set(got))
    assert len({c.key for c in plan.cells}) == 36
    assert [c.index for c in plan.cells] == list(range(36))
    assert plan.n_trials == 36 * 3


def test_strategy_list_and_other_processes() -> None:
    plan = parse_scenario(
        "name: s\narrivals: {process: poisson, rate: [0.5, 1],"
        " angles: {distribution: von_mises, mu: 1, kappa: 2}}\n"
        "defender: {strategy: [nearest_agent, earliest_breach]}\n"
    )
    assert len(plan.cells) == 4
    assert {c.strategy for c in plan.cells} == {"nearest_agent", "earliest_breach"}
    for c in plan.cells:
        assert isinstance(c.arrivals, PoissonArrivals)
        assert c.arrivals.angles == VonMisesAngles(1.0, 2.0)
        assert c.period == 1.0 / c.arrivals.rate
    batch = parse_scenario("name: b\narrivals: {process: batch, period: 3, size: 4}\n").cells[0]
    assert batch.arrivals == BatchArrivals(3.0, 4, batch.arrivals.angles)


def test_record_tables_set_engine_options_and_trials_is_implied() -> None:
    plan = parse_scenario(BASE + "record: [events, defender_path, events]\n")
    assert plan.scenario.record == ["trials", "events", "defender_path"]
    opt = plan.cells[0].options
    assert opt.record_path and opt.record_events


def test_overrides() -> None:
    plan = parse_scenario(QUICKSTART.read_text(), overrides={"run.trials": 3, "run.horizon": 50.0, "run.seed": None})
    assert (plan.scenario.run.trials, plan.scenario.run.horizon, plan.scenario.run.seed) == (
        3,
        50.0,
        2023,
    )


# --------------------------------------------------------------------------------------
# invalid files: path, value and rule
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "patterns"),
    [
        # unknown keys (extra = forbid), at top level and inside every section
        (BASE + "bogus: 1\n", [r"\bbogus: Extra inputs are not permitted \(got 1\)"]),
        (BASE + "game: {radius: 3}\n", [r"game\.radius: Extra inputs are not permitted \(got 3\)"]),
        (
            "name: t\narrivals: {process: periodic, period: 2, perod: 3}\n",
            [r"arrivals\.perod: Extra inputs"],
        ),
        (
            "name: t\narrivals: {process: periodic, period: 2, angles: {kapa: 1}}\n",
            [r"arrivals\.angles\.kapa: Extra inputs"],
        ),
        (
            BASE + "defender: {strat: x}\n",
            [r"defender\.strat: Extra inputs are not permitted \(got 'x'\)"],
        ),
        (BASE + "intruders: {escape: x}\n", [r"intruders\.escape: Extra inputs"]),
        (BASE + "run: {trails: 3}\n", [r"run\.trails: Extra inputs are not permitted \(got 3\)"]),
        # the game
        (
            BASE + "game: {speed_ratio: 1.2}\n",
            [r"game\.speed_ratio: value 1\.2: must satisfy 0 < speed_ratio < 1"],
        ),
        (
            BASE + "game: {speed_ratio: [0.5, 1.2]}\n",
            [r"game\.speed_ratio: value 1\.2: must satisfy 0 < speed_ratio < 1"],
        ),
        (
            BASE + "game: {sensing_radius: -1}\n",
            [r"game\.sensing_radius: Input should be greater than 0 \(got -1\)"],
        ),
        # arrivals
        (
            "name: t\narrivals: {process: periodic, period: -1}\n",
            [r"arrivals\.period: Input should be greater than 0 \(got -1\)"],
        ),
        (
            "name: t\narrivals: {process: periodic, period: [1, -2]}\n",
            [r"arrivals\.period\.1: Input should be greater than 0 \(got -2\)"],
        ),
        (
            "name: t\narrivals: {process: periodic}\n",
            [r"arrivals: process 'periodic' needs 'period'"],
        ),
        (
            "name: t\narrivals: {process: poisson}\n",
            [r"arrivals: process 'poisson' needs 'rate' \(a number > 0 or a list\)"],
        ),
        (
            "name: t\narrivals: {process: poisson, rate: 1, period: 2}\n",
            [r"arrivals: process 'poisson' takes 'rate', not 'period'"],
        ),
        (
            "name: t\narrivals: {process: lumpy, period: 2}\n",
            [
                r"arrivals\.process: Input should be 'periodic', 'poisson', 'batch' or 'sequential'"
                r" \(got 'lumpy'\)"
            ],
        ),
        ("name: t\n", [r"arrivals: Field required"]),
        # the defender
        (
            BASE + "defender: {strategy: nope}\n",
            [
                r"defender\.strategy: value 'nope': unknown strategy; registered: "
                r"declining, earliest_breach, earliest_engagement, nearest_agent, weighted_distance"
            ],
        ),
        (
            BASE + "defender: {strategy: [nearest_agent, nope]}\n",
            [r"defender\.strategy: value 'nope': unknown strategy"],
        ),
        (
            BASE + "defender: {weight: 1.5}\n",
            [r"defender\.weight: Input should be less than or equal to 1 \(got 1\.5\)"],
        ),
        (
            BASE + "defender: {weight: [0.5, 1.5]}\n",
            [r"defender\.weight\.1: Input should be less than or equal to 1 \(got 1\.5\)"],
        ),
        (
            BASE + "defender: {weight: -0.5}\n",
            [r"defender\.weight: Input should be greater than or equal to 0 \(got -0\.5\)"],
        ),
        (
            BASE + "defender: {strategy: nearest_agent, weight: 0.5}\n",
            [r"defender: weight=0\.5: nearest_agent is weighted_distance with weight 1"],
        ),
        (
            BASE + "defender: {strategy: 'no_such_pkg.mod:Cls'}\n",
            [
                r"defender: strategy='no_such_pkg\.mod:Cls': "
                r"cannot import 'Cls' from 'no_such_pkg\.mod'"
            ],
        ),
        (
            BASE + "defender: {planner: eq9}\n",
            [r"defender\.planner.*: Input should be 'safe' or 'eq8' \(got 'eq9'\)"],
        ),
        (
            BASE + "defender: {detour_sides: 17}\n",
            [r"defender\.detour_sides: value 17: must be even"],
        ),
        # records
        (
            BASE + "record: [trials, bogus]\n",
            [
                r"record: value 'bogus': unknown table; "
                r"choose from trials, intruders, defender_path, intruder_path, events"
            ],
        ),
        # run
        (
            BASE + "run: {trials: 0}\n",
            [r"run\.trials: Input should be greater than or equal to 1 \(got 0\)"],
        ),
        (BASE + "run: {horizon: .inf}\n", [r"run\.horizon: .*finite.* \(got inf\)"]),
        # name
        (
            "name: 'a b'\narrivals: {process: periodic, period: 2}\n",
            [r"name: String should match pattern"],
        ),
        # grid
        ("name: t\narrivals: {process: periodic, period: [2, 2]}\n", [r"the grid repeats a cell"]),
    ],
)
def test_errors_name_path_value_and_rule(text: str, patterns: list[str]) -> None:
    msg = error_of(text)
    assert msg.startswith("<string>: invalid scenario:")
    for pat in patterns:
        assert re.search(pat, msg), f"{pat!r} not in:\n{msg}"


def test_literal_union_error_path_is_clean() -> None:
    msg = error_of(BASE + "defender: {planner: eq9}\n")
    assert "literal[" not in msg
    assert re.search(r"^  defender\.planner: Input should be 'safe' or 'eq8' \(got 'eq9'\)$", msg, re.M), msg


@pytest.mark.parametrize(
    ("game", "pattern"),
    [
        # (2a): (1 + 2 nu / (1 - nu^2)) rho_A <= rho_T ; for the paper's rho_A, nu: rho_T >= 4.42857
        (
            "{tsr_width: 2}",
            r"game: tsr_width=2\.0: Assumption \(2a\) of the paper requires "
            r".*tsr_width >= 4\.42857",
        ),
        (
            "{sensing_radius: 2}",
            r"game: tsr_width=5\.0: Assumption \(2a\)"
            r".*tsr_width >= 8\.85714 for sensing_radius=2\.0",
        ),
        # (2b): nu r_T <= rho_T
        (
            "{target_radius: 10}",
            r"game: tsr_width=5\.0: Assumption \(2b\) of the paper requires "
            r"speed_ratio \* target_radius <= tsr_width, i\.e\. tsr_width >= 7\.5",
        ),
    ],
)
def test_assumption_2_violations(game: str, pattern: str) -> None:
    msg = error_of(BASE + f"game: {game}\n")
    assert re.search(pattern, msg), msg
    assert "check_assumption=False" in msg
    # waived explicitly, the same game is accepted
    waived = game[:-1] + ", check_assumption: false}"
    assert len(parse_scenario(BASE + f"game: {waived}\n").cells) == 1


def test_assumption_violations_in_a_list_are_each_reported() -> None:
    msg = error_of(BASE + "game: {tsr_width: [5, 2, 3]}\n")
    assert "tsr_width=2.0: Assumption (2a)" in msg
    assert "tsr_width=3.0: Assumption (2a)" in msg
    assert "tsr_width=5.0" not in msg


def test_all_problems_are_listed_at_once() -> None:
    msg = error_of(BASE + "game: {speed_ratio: 1.2}\ndefender: {weight: 1.5}\nrecord: [nope]\n")
    for part in ("game.speed_ratio", "defender.weight", "record: value 'nope'"):
        assert part in msg


def test_not_yaml_or_not_a_mapping() -> None:
    assert "not valid YAML" in error_of("name: [\n")
    assert "a scenario is a mapping" in error_of("- 1\n- 2\n")
    with pytest.raises(ScenarioError, match="does not exist"):
        load_scenario(REPO / "no-such-scenario.yaml")


def test_dotted_path_to_non_callable_is_a_scenario_error(monkeypatch: pytest.MonkeyPatch) -> None:
    # a top-level module found on sys.path, not inside a package
    monkeypatch.syspath_prepend(str(REPO / "tests" / "support"))
    with pytest.raises(ScenarioError, match=r"strategy_plugin:NOT_A_STRATEGY"):
        parse_scenario(BASE + "defender: {strategy: 'strategy_plugin:NOT_A_STRATEGY'}\n")


# --------------------------------------------------------------------------------------
# the command line
# --------------------------------------------------------------------------------------


def tdsim(*args: str | Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([*TDSIM, *map(str, args)], capture_output=True, text=True, timeout=120, cwd=REPO)


BAD_FILES = {
    "speed": BASE + "game: {speed_ratio: 1.2}\n",
    "assumption": BASE + "game: {tsr_width: 2}\n",
}


def test_cli_validate_good_files() -> None:
    for f in (QUICKSTART, REPO / "scenarios" / "paper-robot.yaml"):
        r = tdsim("validate", f)
        assert r.returncode == 0, r.stderr
        assert ": ok: scenario" in r.stdout
        if f == QUICKSTART:
            assert "'quickstart', 1 cell(s) x 10 trial(s), horizon 1000, records trials, intruders" in r.stdout


def test_cli_validate_bad_files(tmp_path: Path) -> None:
    expect = {
        "speed": "game.speed_ratio: value 1.2: must satisfy 0 < speed_ratio < 1",
        "assumption": "game: tsr_width=2.0: Assumption (2a)",
    }
    for key, text in BAD_FILES.items():
        f = tmp_path / f"{key}.yaml"
        f.write_text(text)
        r = tdsim("validate", f)
        assert r.returncode == 2
        assert "error:" in r.stderr and str(f) in r.stderr
        assert expect[key] in r.stderr
    r = tdsim("validate", tmp_path / "missing.yaml")
    assert r.returncode == 2 and "does not exist" in r.stderr


def test_cli_run_bad_file_writes_nothing(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text(BAD_FILES["assumption"])
    existing = tmp_path / "existing"
    existing.mkdir()
    r = tdsim("run", bad, "--out", existing, "--workers", "1")
    assert r.returncode == 2
    assert "Assumption (2a)" in r.stderr
    assert list(existing.iterdir()) == []
    fresh = tmp_path / "fresh"
    r = tdsim("run", bad, "--out", fresh, "--workers", "1")
    assert r.returncode == 2
    assert not fresh.exists()
