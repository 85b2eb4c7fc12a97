"""The team study: its analysis against hand-computed numbers on synthetic tables, the ring argument
(tdsim.model.ring) against independent constructions (a played game, brute-force segments, a grid)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from tdsim.analysis import teams
from tdsim.engine import EngineOptions, TeamSpec, TrialSpec, run_trial
from tdsim.model import ring
from tdsim.model.arrivals import Arrival
from tdsim.model.bounds import first_capture_time
from tdsim.model.engagement import earliest_engagement
from tdsim.model.params import PAPER_PARAMS
from tdsim.strategies import make_strategy

# -- synthetic trials tables ----------------------------------------------------------------------


def _row(size: int, assignment: str, contact: str, period: float, trial: int, captured: int, **kw: int) -> dict:
    arrived = kw.get("arrived", 10)
    breached = kw.get("breached", arrived - captured)
    return {
        "scenario": "s",
        "cell": f"{size}-{assignment}-{contact}-{period}",
        "strategy": "weighted_distance",
        "weight": 0.25,
        "period": period,
        "trial": trial,
        "seed": 7,
        "planner": "safe",
        "replan": "capture",
        "arrivals": f"periodic(T={period:g})",
        "target_radius": 4.0,
        "sensing_radius": 1.0,
        "tsr_width": 5.0,
        "speed_ratio": 0.75,
        "team_size": size,
        "assignment": assignment,
        "contact": contact,
        "idle_radius": math.nan,
        "decline_threshold": math.nan,
        "horizon": 100.0,
        "n_arrived": arrived,
        "n_captured": captured,
        "n_breached": breached,
        "n_escaped": 0,
        "n_active": arrived - captured - breached,
        "capture_fraction": captured / arrived,
    }


def _table() -> pd.DataFrame:
    rows = []
    # period 2: size 1 loses intruders, size 2 captures everybody (one intruder active at the horizon)
    for trial, (ind, opt) in enumerate([(4, 6), (6, 6), (5, 9)]):
        rows.append(_row(1, "independent", "pair", 2.0, trial, ind))
        rows.append(_row(1, "optimal", "pair", 2.0, trial, opt))
    for trial in range(3):
        rows.append(_row(2, "independent", "pair", 2.0, trial, 9, breached=0))
        rows.append(_row(2, "optimal", "pair", 2.0, trial, 10))
    return pd.DataFrame(rows)


def test_capture_vs_period_means_and_intervals_by_hand() -> None:
    cap = teams.capture_vs_period(_table())
    r = cap[(cap["team_size"] == 1) & (cap["assignment"] == "independent")].iloc[0]
    # fractions 0.4, 0.6, 0.5: mean 0.5, sd 0.1, half-width 1.96 * 0.1 / sqrt(3)
    assert r["n"] == 3 and r["mean"] == pytest.approx(0.5, abs=1e-15)
    assert r["sd"] == pytest.approx(0.1, abs=1e-15)
    assert r["ci95"] == pytest.approx(1.96 * 0.1 / math.sqrt(3), abs=1e-15)
    assert (r["lo"], r["hi"]) == pytest.approx((0.5 - r["ci95"], 0.5 + r["ci95"]))
    assert r["breached"] == 15 and not r["full_capture"]
    two = cap[(cap["team_size"] == 2) & (cap["assignment"] == "independent")].iloc[0]
    assert two["full_capture"] and two["mean"] == pytest.approx(0.9) and two["active"] == 3


def test_paired_differences_are_per_trial_and_by_hand() -> None:
    d = teams.assignment_differences(_table())
    r = d[d["team_size"] == 1].iloc[0]
    # per trial optimal - independent: 0.2, 0.0, 0.4 -> mean 0.2, sd 0.2, two of three differ
    assert r["n"] == 3 and r["mean"] == pytest.approx(0.2, abs=1e-15)
    assert r["sd"] == pytest.approx(0.2, abs=1e-15)
    assert r["ci95"] == pytest.approx(1.96 * 0.2 / math.sqrt(3), abs=1e-15)
    assert r["differing"] == 2
    assert teams.contact_differences(_table()).empty  # no intersect cells yet: no rows, same columns
    assert "differing" in teams.contact_differences(_table()).columns


def test_contact_differences_appear_once_the_table_holds_intersect_cells() -> None:
    base = _table()
    inter = base[base["team_size"] == 2].copy()
    inter["contact"] = "intersect"
    inter["cell"] = inter["cell"] + "-x"
    inter["n_captured"] = [10, 10, 10, 10, 10, 8]  # trial order: (ind, opt) per trial
    inter["capture_fraction"] = inter["n_captured"] / inter["n_arrived"]
    d = teams.contact_differences(pd.concat([base, inter], ignore_index=True))
    assert set(d["team_size"]) == {2}
    ind = d[d["assignment"] == "independent"].iloc[0]
    assert ind["n"] == 3 and ind["mean"] == pytest.approx(-0.1)  # 0.9 - 1.0 in every trial
    opt = d[d["assignment"] == "optimal"].iloc[0]
    assert opt["mean"] == pytest.approx(0.2 / 3) and opt["differing"] == 1  # 0, 0, 1.0 - 0.8


def test_paired_differences_refuse_tables_that_would_pair_trials_of_different_cells() -> None:
    base = _table()
    twice = pd.concat([base, base.assign(cell=base["cell"] + "-again")], ignore_index=True)
    with pytest.raises(ValueError, match=r"assignment='optimal': \d+ rows share the pairing columns"):
        teams.assignment_differences(twice)


def test_smallest_full_team_by_hand() -> None:
    s = teams.smallest_full_team(_table())
    assert list(s["smallest"]) == [2, 2] and list(s["sizes"]) == ["1,2", "1,2"]
    only_one = _table()
    only_one = only_one[only_one["team_size"] == 1]
    assert list(teams.smallest_full_team(only_one)["smallest"]) == [-1, -1]


def test_a_table_without_team_columns_is_refused() -> None:
    with pytest.raises(ValueError, match="team_size"):
        teams.capture_vs_period(_table().drop(columns=["team_size"]))


def _write_run(root: Path, share: float, fast_flags: list[list[bool]], captured: list[list[bool]]) -> Path:
    """A results folder (no manifest) with a trials and an intruders table and the scenario metadata."""
    choice = f"{{distribution: choice, values: [0.6, 0.78], p: [{1 - share}, {share}]}}"
    scenario = f"name: h\nintruders:\n  speed_ratio: {choice}\n"
    meta = {b"tdsim.scenario": scenario.encode()}
    trials, intr = [], []
    for k, (flags, caps) in enumerate(zip(fast_flags, captured, strict=True)):
        row = _row(2, "optimal", "pair", 3.0, k, sum(caps), arrived=len(caps))
        trials.append(row)
        for i, (f, c) in enumerate(zip(flags, caps, strict=True)):
            intr.append(
                {"cell": row["cell"], "trial": k, "intruder": i, "speed_ratio": 0.78 if f else 0.6,
                 "outcome": "captured" if c else "breached"}
            )  # fmt: skip
    for name, rows in (("trials", trials), ("intruders", intr)):
        (root / name).mkdir(parents=True)
        t = pa.Table.from_pandas(pd.DataFrame(rows), preserve_index=False).replace_schema_metadata(meta)
        pq.write_table(t, root / name / "part-0.parquet")
    return root


def test_fast_share_summary_by_hand(tmp_path: Path) -> None:
    a = _write_run(tmp_path / "a", 0.25, [[True, False, False, False]] * 2, [[False, True, True, True]] * 2)
    b = _write_run(
        tmp_path / "b", 0.75, [[True, True, True, False], [True, True, False, False]],
        [[True, False, False, True], [True, True, True, True]],
    )  # fmt: skip
    assert teams.design_fast_share(a, 0.78) == 0.25
    s = teams.fast_share_summary([b, a])
    assert list(s["share"]) == [0.25, 0.75]
    lo, hi = s.iloc[0], s.iloc[1]
    assert lo["mean"] == pytest.approx(0.75) and lo["realized"] == pytest.approx(0.25)
    assert lo["capture_fast"] == 0.0 and lo["capture_slow"] == 1.0
    # b: fractions 0.5 and 1.0; fast captured 1 of 3 and 2 of 2; slow 1 of 1 and 2 of 2
    assert hi["mean"] == pytest.approx(0.75) and hi["ci95"] == pytest.approx(1.96 * math.sqrt(0.125) / math.sqrt(2))
    assert hi["realized"] == pytest.approx(5 / 8)
    assert hi["capture_fast"] == pytest.approx(3 / 5) and hi["capture_slow"] == pytest.approx(1.0)


# -- the ring argument --------------------------------------------------------------------------------

P = PAPER_PARAMS


def test_single_defender_cycle_is_the_readme_worst_case_by_hand() -> None:
    # T_1 = 20/3 - 1/1.75, chase 1/0.25, capture circle 52/7, guaranteed radius 8/3
    t1 = 20 / 3 - 1 / 1.75
    assert ring.single_defender_cycle(P) == pytest.approx(t1 + 4 + 52 / 7 - 8 / 3, abs=1e-12)
    assert ring.single_defender_cycle(P) == pytest.approx(10.095238 + 4.761905, abs=1e-6)
    assert ring.availability_bound(P) == pytest.approx(t1 + 4 + math.sqrt((52 / 7) ** 2 - (8 / 3) ** 2), abs=1e-12)


def test_disc_entry_distance_against_brute_force_walks() -> None:
    rng = np.random.default_rng(3)
    r_g, r_c = P.guaranteed_radius, P.capture_radius
    worst = 0.0
    for _ in range(200):
        a, b = rng.uniform(0, 2 * math.pi, 2)
        start, end = (r_c * math.cos(a), r_c * math.sin(a)), (r_g * math.cos(b), r_g * math.sin(b))
        got = ring.disc_entry_distance(start, end, r_g)
        length = math.hypot(end[0] - start[0], end[1] - start[1])
        s = np.linspace(0.0, 1.0, 20001)
        inside = np.hypot(start[0] + s * (end[0] - start[0]), start[1] + s * (end[1] - start[1])) <= r_g * (1 + 1e-12)
        walk = length * float(s[np.argmax(inside)])
        assert abs(got - walk) <= length / 20000 + 1e-9
        worst = max(worst, got)
    # the power-of-a-point bound holds and is nearly reached (tangent length)
    tangent = math.sqrt(r_c**2 - r_g**2)
    assert worst <= tangent + 1e-12 and worst > tangent - 0.05


def test_from_inside_the_guaranteed_disc_every_spawn_is_captured_within_the_worst_capture_time() -> None:
    """The pooled argument's premise, on a grid of defender points and spawn angles (sensing-safe planner)."""
    worst = first_capture_time(P)
    r_g = P.guaranteed_radius * (1 - 1e-6)
    for rd in (0.0, 0.5 * r_g, r_g):
        for ad in np.linspace(0, 2 * math.pi, 5, endpoint=False):
            for th in np.linspace(0, 2 * math.pi, 12, endpoint=False):
                xd = (rd * math.cos(ad), rd * math.sin(ad))
                e = earliest_engagement(P, xd, (P.spawn_radius * math.cos(th), P.spawn_radius * math.sin(th)))
                assert e is not None, (rd, ad, th)
                assert e.capture_time <= worst + 1e-9
                assert math.hypot(*e.capture_point) <= P.capture_radius + 1e-9


def test_the_nearest_station_has_the_smallest_capture_time() -> None:
    """The arc argument's premise (optimal assignment takes the nearest station's defender), on a grid."""
    r_s = P.spawn_radius
    for n in (2, 3, 4):
        st = ring.ring_stations(P, n)
        for th in np.linspace(0.0, math.pi / n, 6)[:-1]:
            x = (r_s * math.cos(th), r_s * math.sin(th))
            times = []
            for s in st:
                e = earliest_engagement(P, s, x)
                times.append(math.inf if e is None else e.capture_time)
            assert int(np.argmin(times)) == 0, (n, th, times)


def test_station_cycle_against_a_played_two_defender_game() -> None:
    """One intruder 1.2 rad from station 0 of a ring of two: the engine's capture and return legs."""
    offset = 1.2
    want = ring.station_cycle(P, offset)
    assert want is not None

    class One:
        def schedule(self, horizon: float, rng: np.random.Generator) -> list[Arrival]:
            return [Arrival(0.0, offset)]

    spec = TrialSpec(
        P, One(), make_strategy("weighted_distance", 0.25), 40.0, EngineOptions(record_path=True),
        team=TeamSpec(size=2, start="ring", assignment="optimal"),
    )  # fmt: skip
    res = run_trial(spec, np.random.default_rng(0))
    intr = res.tables["intruders"]
    assert intr["outcome"][0] == "captured" and intr["captured_by"][0] == 0
    assert intr["t_end"][0] == pytest.approx(want.capture_time, abs=1e-9)
    path = pd.DataFrame(res.tables["defender_path"])
    legs = path[path["defender"] == 0].sort_values("seg")
    back = legs[(legs["t_start"] >= intr["t_end"][0] - 1e-12) & (legs["mode"] == "idle")]
    last = back.iloc[0]
    assert (last["x_end"], last["y_end"]) == pytest.approx(ring.ring_stations(P, 2)[0], abs=1e-12)
    assert last["t_end"] == pytest.approx(want.cycle, abs=1e-9)


def test_arc_worst_cycle_sits_at_the_arc_edge_and_exceeds_a_grid() -> None:
    for n in (2, 4):
        c = ring.arc_worst_cycle(P, n)
        assert c.offset == pytest.approx(math.pi / n, abs=1e-9)
        grid = [ring.station_cycle(P, float(x)) for x in np.linspace(0, math.pi / n, 7)]
        assert all(g is not None and g.cycle <= c.cycle + 1e-12 for g in grid)
    assert ring.smallest_sufficient_team(P, 5.0) == math.ceil(ring.availability_bound(P) / 5.0) == 4
    assert ring.smallest_sufficient_team(P, 15.0) == 1  # the single defender's radial cycle, 14.857
    assert ring.smallest_sufficient_team(P, 14.0) == 2
    assert ring.pooled_period(P, 4, ring.single_defender_cycle(P)) == pytest.approx(14.857142857142858 / 4)
    with pytest.raises(ValueError, match="size"):
        ring.arc_worst_cycle(P, 1)


# -- figures and the report ------------------------------------------------------------------------


@pytest.mark.slow  # four figures, PNG and PDF each: about 3 s of matplotlib
def test_team_figures_and_report_are_written(tmp_path: Path) -> None:
    from tdsim.studies.teams import write_teams_report
    from tdsim.viz import teams as views

    tab = _table()
    inter = tab[tab["team_size"] == 2].assign(contact="intersect", cell=lambda d: d["cell"] + "-x")
    both = pd.concat([tab, inter], ignore_index=True)
    files = views.fig_team_capture_vs_period(tab, tmp_path / "f")
    files += views.fig_team_differences(both, tmp_path / "f")
    files += views.fig_smallest_team(tab, tmp_path / "f")
    run = _write_run(tmp_path / "h", 0.5, [[True, False]] * 2, [[True, True], [False, True]])
    files += views.fig_fast_share([run], tmp_path / "f")
    names = sorted(p.name for p in files)
    stems = ("team_capture_vs_period", "team_fast_share", "team_paired_differences", "team_smallest_full")
    assert names == sorted(f"{s}.{e}" for s in stems for e in ("pdf", "png"))
    assert all(p.stat().st_size > 1000 for p in files)
    assert views.fig_team_differences(tab[tab["assignment"] == "optimal"], tmp_path / "g") == []  # nothing paired
    # the report of a folder holding one team run's tables
    root = tmp_path / "run"
    (root / "trials").mkdir(parents=True)
    pq.write_table(pa.Table.from_pandas(tab, preserve_index=False), root / "trials" / "part-0.parquet")
    text = write_teams_report(root, figures=False).read_text()  # the figures are drawn above
    assert "| 2 | 2 | 2 |" in text  # T = 2: smallest simulated team 2 for both rules
    assert "| 2 | 0.500 ± 0.113 | 0.700 ± 0.196 | 0.900 ± 0.000 | 1.000 ± 0.000 |" in text
    assert "(no pair - intersect pairs in these tables)" in text
    assert not (root / "figures").exists()


def test_the_report_of_a_folder_without_tables_names_it(tmp_path: Path) -> None:
    from tdsim.studies.teams import write_teams_report

    with pytest.raises(FileNotFoundError, match="no team-periodic/trials table"):
        write_teams_report(tmp_path)


def test_the_study_scenarios_validate_and_the_shares_override_p() -> None:
    from tdsim.io.scenario import load_scenario
    from tdsim.studies.teams import FAST, HETEROGENEOUS, PERIODIC, SCENARIOS, SLOW

    periodic = load_scenario(SCENARIOS / f"{PERIODIC}.yaml")
    assert len(periodic.cells) == 15 * 4 * 2  # T = 1..15, sizes 1-4, both rules
    speeds = {"distribution": "choice", "values": [SLOW, FAST], "p": [0.25, 0.75]}
    plan = load_scenario(SCENARIOS / f"{HETEROGENEOUS}.yaml", {"intruders.speed_ratio": speeds})
    drawn = plan.scenario.intruders.speed_ratio
    assert not isinstance(drawn, float) and drawn is not None and drawn.p == [0.25, 0.75]
    assert drawn.values == [SLOW, FAST]
