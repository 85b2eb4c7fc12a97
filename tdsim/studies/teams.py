"""The team study: ``tdsim teams`` runs it, ``tdsim teams-report`` writes its report (``make teams``).

`run_teams` runs ``scenarios/team-periodic.yaml`` into ``OUT/team-periodic/``,
``scenarios/team-intersect.yaml`` (pair against intersect contact rule, on the same trials) into
``OUT/team-intersect/`` and ``scenarios/team-heterogeneous.yaml`` once per share s of fast intruders
(``intruders.speed_ratio`` p = [1 - s, s]: the schema cannot sweep p) into
``OUT/team-heterogeneous/share-<s>/`` and the worst-case stage (`tdsim.studies.team_worst_case`: the periodic
sweep under adversarial angles, optimal assignment, into ``OUT/team-adversarial/``), resumably, then
`write_teams_report`. Every run uses the
scenario's seed, so trial i of every cell and share meets the same arrival times and angles (paired
comparisons). The shares are coupled too: numpy's ``Generator.choice`` inverts the CDF of one uniform
draw per intruder, so an intruder that is fast at share s is fast at every larger share (checked on a
run of all five shares).

`write_teams_report(OUT)` reads only the tables (and the ring argument's closed forms,
`tdsim.model.ring`) and writes ``OUT/TEAMS.md`` and ``OUT/figures/team_*.png|pdf``. ``OUT`` may
also be a single team run's folder (one with a trials table): then only its tables are reported.
"""

from __future__ import annotations

import math
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pandas as pd

from tdsim.studies import team_worst_case
from tdsim.studies.progress import Reporter
from tdsim.studies.team_worst_case import ADVERSARIAL, LURE

if TYPE_CHECKING:
    from tdsim.io.scenario import Plan

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
PERIODIC = "team-periodic"
HETEROGENEOUS = "team-heterogeneous"
INTERSECT = "team-intersect"
SHARES = (0.0, 0.25, 0.5, 0.75, 1.0)
SLOW, FAST = 0.6, 0.78

FULL: dict[str, Any] = {PERIODIC: {}, HETEROGENEOUS: {}, INTERSECT: {}, ADVERSARIAL: {}}
"""The scenario files' own sizes (team-periodic and its worst-case stage: 20 trials x 2000; heterogeneous and
intersect: 10 x 1000)."""
QUICK: dict[str, Any] = {
    PERIODIC: {"run.trials": 3, "run.horizon": 300.0},
    ADVERSARIAL: {"run.trials": 3, "run.horizon": 300.0},
    LURE: {"intruders.capture_candidates": 16},
    HETEROGENEOUS: {"run.trials": 3, "run.horizon": 300.0},
    INTERSECT: {"run.trials": 2, "run.horizon": 100.0, "arrivals.period": [2.0]},
}
"""Reduced sizes for a check in minutes; the adversarial + lure run (the costly one: the intruders foresee the
worst-case angle for each capture candidate) weighs 16 capture candidates instead of 64, with the same trials,
horizon and cells, so its pairing with the other conditions holds."""


def share_folder(out: Path, share: float) -> Path:
    return out / HETEROGENEOUS / f"share-{share:g}"


def run_teams(
    out: Path,
    quick: bool = False,
    workers: int | None = None,
    allow_code_change: bool = False,
    size: dict[str, Any] | None = None,
    verbose: bool = False,
    progress: bool | None = None,
) -> Path:
    """Run the periodic sweep and the heterogeneous shares (resuming what exists), then the report.

    ``size``: replaces `FULL` / `QUICK` (scenario name -> dotted overrides). Returns ``OUT/TEAMS.md``.
    Says one line per run on stderr, with progress bars on a terminal (``progress``: True / False to
    force them); ``verbose`` adds each run's per-cell table.
    """
    from tdsim.analysis.summaries import cell_summary, format_summary, load
    from tdsim.io.runner import execute, warm_kernels
    from tdsim.io.scenario import load_scenario

    if size is None:
        size = QUICK if quick else FULL
    out.mkdir(parents=True, exist_ok=True)
    runs: list[tuple[str, Path, Plan]] = [
        (PERIODIC, out / PERIODIC, load_scenario(SCENARIOS / f"{PERIODIC}.yaml", size.get(PERIODIC, {})))
    ]
    if INTERSECT in size:
        runs.append((INTERSECT, out / INTERSECT, load_scenario(SCENARIOS / f"{INTERSECT}.yaml", size[INTERSECT])))
    if ADVERSARIAL in size:  # the worst-case stage: the periodic sweep's size, worst-case angles
        runs += team_worst_case.runs(
            out, SCENARIOS / f"{PERIODIC}.yaml", {**size.get(PERIODIC, {}), **size[ADVERSARIAL]}, size.get(LURE)
        )
    for share in SHARES:
        speeds = {"distribution": "choice", "values": [SLOW, FAST], "p": [1.0 - share, share]}
        over = {**size.get(HETEROGENEOUS, {}), "intruders.speed_ratio": speeds}
        plan = load_scenario(SCENARIOS / f"{HETEROGENEOUS}.yaml", over)
        runs.append((f"{HETEROGENEOUS} share {share:g}", share_folder(out, share), plan))
    warm_kernels()  # before the bars: the notice of a first compile gets a line of its own
    walls: list[str] = []
    t0 = time.perf_counter()
    with Reporter("teams", len(runs) + 1, verbose, progress) as report:
        for label, folder, plan in runs:
            t1 = time.perf_counter()
            report.start(label)
            stats = execute(plan, folder, workers=workers, allow_code_change=allow_code_change)
            walls.append(f"{label}: {time.perf_counter() - t1:.1f} s")
            report.done(
                f"{label}: {len(plan.cells)} cell(s) x {plan.scenario.run.trials} trial(s): "
                f"{time.perf_counter() - t1:.1f} s ({stats['trials_run']} trial(s) run, "
                f"{stats['trials_skipped']} resumed)"
            )
            if verbose:
                report.detail(format_summary(cell_summary(load(folder, "trials"))))
        walls.append(f"total runs: {time.perf_counter() - t0:.1f} s")
        (out / "wall_times.txt").write_text("\n".join(walls) + "\n")
        report.start("report")
        path = write_teams_report(out)
        report.done(f"report {path}")
    return path


# --------------------------------------------------------------------------------------
# the report
# --------------------------------------------------------------------------------------


def _pm(mean: float, ci: float, digits: int = 4) -> str:
    m = f"{mean + 0.0:.{digits}f}".replace("-0.0000", "0.0000") if math.isfinite(mean) else "-"
    return f"{m} ± {ci:.{digits}f}" if math.isfinite(ci) else m


def _f3(x: float) -> str:
    return f"{x:.3f}" if math.isfinite(x) else "-"


def _table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    return "\n".join(lines + ["| " + " | ".join(r) + " |" for r in rows])


def _num(x: Any) -> float:
    return float(x)


def _records(df: pd.DataFrame) -> list[dict[str, Any]]:
    return [{str(k): v for k, v in row.items()} for row in df.to_dict("records")]


def _team_label(size: Any, assignment: Any) -> str:
    return f"N={int(size)} {assignment}"


def capture_table(cap: pd.DataFrame) -> str:
    """Capture fraction per T (rows) and (team size, assignment) (columns), one table per contact rule."""
    parts = []
    for contact, d in cap.groupby("contact", sort=True):
        cols = sorted({(int(s), str(a)) for s, a in zip(d["team_size"], d["assignment"], strict=True)})
        rows = []
        for period, dp in d.groupby("period", sort=True):
            by = {(int(r["team_size"]), str(r["assignment"])): r for r in _records(dp)}
            cells = [_pm(float(by[c]["mean"]), float(by[c]["ci95"]), 3) if c in by else "-" for c in cols]
            rows.append([f"{_num(period):g}", *cells])
        n = int(d["n"].min())
        parts.append(f"contact = {contact}, {n} trials per cell, horizon {float(d['horizon'].max()):g}:")
        parts.append(_table(["T", *(_team_label(s, a) for s, a in cols)], rows))
    return "\n\n".join(parts)


def smallest_table(small: pd.DataFrame, params: Any) -> str:
    """The smallest full-capture team per T and rule, with the ring argument's sufficient sizes."""
    from tdsim.model import ring

    a_bound = ring.availability_bound(params)
    a_station = ring.station_availability(params).availability
    rules = sorted({(str(a), str(c)) for a, c in zip(small["assignment"], small["contact"], strict=True)})
    rows = []
    for period, d in small.groupby("period", sort=True):
        t = _num(period)
        by = {(str(r["assignment"]), str(r["contact"])): r for r in _records(d)}
        cells = []
        for rule in rules:
            r = by.get(rule)
            cells.append("-" if r is None else ("none" if int(r["smallest"]) < 0 else str(int(r["smallest"]))))
        rows.append(
            [
                f"{t:g}",
                *cells,
                str(ring.smallest_sufficient_team(params, t, a_bound)),
                str(ring.smallest_sufficient_team(params, t, a_station)),
            ]
        )
    head = ["T", *(f"simulated, {a}, {c}" for a, c in rules), "sufficient (A)", "from stations (A_station)"]
    sizes = sorted({int(s) for v in small["sizes"] for s in str(v).split(",")})
    note = (
        f"Simulated: the smallest team size among {', '.join(map(str, sizes))} with no breach and no escape "
        "in any trial ('none': no size run). Ring argument (tdsim.model.ring): one defender suffices "
        f"from T = {ring.single_defender_cycle(params):.3f}; a ring of N >= 2 from T = A/N."
    )
    return _table(head, rows) + "\n\n" + note


def ring_table(params: Any, sizes: tuple[int, ...] = (2, 3, 4, 6, 8)) -> str:
    """The ring argument's numbers: worst arc cycle and the pooled sufficient periods per N."""
    from tdsim.model import ring
    from tdsim.model.bounds import capture_duration_max, first_engagement_time

    a_bound = ring.availability_bound(params)
    station = ring.station_availability(params)
    lines = [
        f"- single defender: T_1 = {first_engagement_time(params):.4f} to engage the worst spawn from the guaranteed "
        f"radius, + rho_A/(1-nu) = {capture_duration_max(params):.4f} to capture, + r_c - r_g = "
        f"{params.capture_radius - params.guaranteed_radius:.4f} back: {ring.single_defender_cycle(params):.4f}.",
        f"- ring defender, bound A = T_1 + rho_A/(1-nu) + sqrt(r_c^2 - r_g^2) = {a_bound:.4f} (from any point "
        "within r_g, back within r_g on the way to its station).",
        f"- ring defender engaging from its station: at most {station.availability:.4f} (worst offset "
        f"{station.offset:.4f} rad: the spawn opposite, back into the disc through the centre).",
    ]
    rows = []
    for n in sizes:
        arc = ring.arc_worst_cycle(params, n)
        rows.append(
            [
                str(n),
                f"{math.pi / n:.4f}",
                f"{arc.capture_time:.4f}",
                f"{arc.return_time:.4f}",
                f"{arc.cycle:.4f}",
                f"{ring.pooled_period(params, n, a_bound):.4f}",
                f"{ring.pooled_period(params, n, station.availability):.4f}",
            ]
        )
    head = ["N", "worst offset pi/N", "capture time", "back to station", "arc cycle", "A/N", "A_station/N"]
    return "\n".join(lines) + "\n\n" + _table(head, rows)


def differences_table(diff: pd.DataFrame, title: str, other: str) -> str:
    """Paired differences per T (rows) and (team size, other axis) (columns), with differing pairs."""
    if diff.empty:
        return f"(no {title} pairs in these tables)"
    cols = sorted({(int(s), str(o)) for s, o in zip(diff["team_size"], diff[other], strict=True)})
    rows = []
    for period, d in diff.groupby("period", sort=True):
        by = {(int(r["team_size"]), str(r[other])): r for r in _records(d)}
        cells = []
        for c in cols:
            r = by.get(c)
            cells.append(
                "-" if r is None else f"{_pm(float(r['mean']), float(r['ci95']))} ({int(r['differing'])}/{int(r['n'])})"
            )
        rows.append([f"{_num(period):g}", *cells])
    head = ["T", *(f"N={s}, {other} {o}" for s, o in cols)]
    return f"{title}, paired by trial: mean ± 95% CI (pairs that differ / pairs)\n\n" + _table(head, rows)


def fast_share_table(fs: pd.DataFrame) -> str:
    rows = []
    for r in _records(fs.sort_values(["period", "team_size", "share"])):
        rows.append(
            [
                f"{float(r['period']):g}",
                str(int(r["team_size"])),
                str(r["assignment"]),
                f"{float(r['share']):g}",
                f"{float(r['realized']):.3f}",
                _pm(float(r["mean"]), float(r["ci95"]), 3),
                _f3(float(r["capture_fast"])),
                _f3(float(r["capture_slow"])),
                str(int(r["n"])),
            ]
        )
    head = [
        "T",
        "N",
        "assignment",
        "fast share",
        "realized",
        "capture fraction",
        "fast captured",
        "slow captured",
        "trials",
    ]
    return _table(head, rows)


def _params_of(cap: pd.DataFrame) -> Any:
    from tdsim.model.params import GameParams

    r = cap.iloc[0]
    return GameParams(
        target_radius=float(r["target_radius"]),
        sensing_radius=float(r["sensing_radius"]),
        tsr_width=float(r["tsr_width"]),
        speed_ratio=float(r["speed_ratio"]),
        check_assumption=False,
    )


def write_teams_report(out: Path, figures: bool = True) -> Path:
    """Write ``OUT/TEAMS.md`` and (``figures``) the team figures into ``OUT/figures``; returns the markdown's path."""
    out = Path(out)
    periodic = out / PERIODIC if (out / PERIODIC / "trials").is_dir() else out
    if not (periodic / "trials").is_dir():
        raise FileNotFoundError(f"{str(out)!r}: no {PERIODIC}/trials table and no trials table (run `tdsim teams`)")
    from tdsim.analysis import teams
    from tdsim.analysis.summaries import load
    from tdsim.viz import teams as views

    shares = sorted(p for p in (out / HETEROGENEOUS).glob("share-*") if (p / "intruders").is_dir())
    fig_dir = out / "figures"
    trials = load(periodic, "trials")
    # the contact rules are compared on their own sweep (team-intersect) when it was run
    contact_trials = load(out / INTERSECT, "trials") if (out / INTERSECT / "trials").is_dir() else trials
    cap = teams.capture_vs_period(trials)
    params = _params_of(cap)
    files: list[Path] = []
    if figures:
        files += views.fig_team_capture_vs_period(trials, fig_dir)
        files += views.fig_team_differences(trials, fig_dir)
        if contact_trials is not trials:
            files += views.fig_team_differences(contact_trials, fig_dir, stem="team_pair_minus_intersect")
        from tdsim.model import ring

        station = ring.station_availability(params).availability if params is not None else None
        files += views.fig_smallest_team(trials, fig_dir, station_availability=station)
    parts = [
        f"# Team study (from {out})",
        "Capture fraction at the horizon per trial, mean ± 95% normal interval over trials "
        "(tdsim.analysis.teams). Teams of N >= 2 start on a ring at the guaranteed radius and return to "
        "their stations when idle; a team of one is the paper's game.",
        "## Capture fraction against T",
        capture_table(cap),
        "## Smallest team that captures everybody",
        smallest_table(teams.smallest_full_team(trials), params),
        "## The ring argument",
        ring_table(params, tuple(sorted(int(n) for n in cap["team_size"].unique() if int(n) >= 2))),
        "## Optimal minus independent assignment",
        differences_table(teams.assignment_differences(trials), "optimal - independent", "contact"),
        "## Pair minus intersect contact rule",
        differences_table(teams.contact_differences(contact_trials), "pair - intersect", "assignment"),
    ]
    parts += team_worst_case.worst_case_parts(out, trials, params)
    if shares:
        fs = teams.fast_share_summary(shares)
        if figures:
            files += views.fig_fast_share(fs, fig_dir)
        parts += [
            "## Heterogeneous intruders: capture against the share of fast intruders",
            f"Each intruder is slow (speed ratio {SLOW:g}) or fast ({FAST:g}); one run per share, same seed.",
            fast_share_table(fs),
        ]
    wt = out / "wall_times.txt"
    if wt.exists():
        parts += ["## Wall times", "```\n" + wt.read_text().rstrip() + "\n```"]
    if files:
        parts += ["## Figures", "\n".join(f"- {f.relative_to(out) if f.is_relative_to(out) else f}" for f in files)]
    path = out / "TEAMS.md"
    path.write_text("\n\n".join(parts) + "\n")
    return path
