"""The `tdsim paper` stages that are not scenarios: the sequential-arrivals paper and
the periodic paper's hypotheses.

Each stage writes CSV tables into ``OUT/<stage>/`` and its figures into ``OUT/figures/<stage>/``
(drawn from those tables), and records its size in ``OUT/<stage>/size.json``: a stage whose
folder already holds every table at the same size is not run again (resume). `markdown` renders
every stage's tables for ``OUT/tables.md``.

Stages and their sizes (keys of `FULL` / `QUICK`):

* ``sequential-fig5``: the sequential paper's Fig. 5, N = 5, 20, 50, 200 (``trials`` of ``count``
  arrivals; the N above ``count`` are left out);
* ``sequential-maps``: its Figs. 6 and 7 (``closed_n`` x ``closed_n`` closed form, ``sim_n`` x
  ``sim_n`` simulated cells of ``trials`` x ``count`` arrivals) and the iso-line slopes;
* ``capture-time-fig5``: Fig. 5 at T = 11..15 with ``capture_time: printed`` (``trials`` x ``horizon``);
* ``breach-run``: the rational breach run against the run to r_T u(theta_C) (``trials`` x ``horizon``);
* ``omega-cap``: Omega_cap as Eq. (7)'s interval against the solvers (``radii`` x ``angles`` grid).

``tdsim paper --stage NAME`` runs only the named stages (`run_stages`) and prints their tables.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable, Collection, Sequence
from pathlib import Path

import pandas as pd

from tdsim.studies import hypotheses as hyp
from tdsim.studies import sequential as seqs

Size = dict[str, float]

FULL: dict[str, Size] = {
    "sequential-fig5": {"trials": 100, "count": 200},
    "sequential-maps": {"closed_n": 41, "sim_n": 6, "trials": 20, "count": 200},
    "capture-time-fig5": {"trials": 100, "horizon": 1e4},
    "breach-run": {"trials": 100, "horizon": 1e4},
    "omega-cap": {"radii": 40, "angles": 90},
}
QUICK: dict[str, Size] = {
    "sequential-fig5": {"trials": 10, "count": 200},
    "sequential-maps": {"closed_n": 21, "sim_n": 3, "trials": 3, "count": 50},
    "capture-time-fig5": {"trials": 4, "horizon": 1000.0},
    "breach-run": {"trials": 4, "horizon": 1000.0},
    "omega-cap": {"radii": 12, "angles": 30},
}
TABLES = {
    "sequential-fig5": ("by_count", "chain"),
    "sequential-maps": ("fig6_closed", "fig6_simulated", "fig7_closed", "fig7_simulated", "isoline_slopes"),
    "capture-time-fig5": ("capture_time",),
    "breach-run": ("breach_run",),
    "omega-cap": ("counts",),
}


def _fig5(size: Size, figs: Path) -> tuple[dict[str, pd.DataFrame], int]:
    from tdsim.viz.sequential import fig_sequential_fig5

    trials, count = int(size["trials"]), int(size["count"])
    by_count, chain = seqs.fig5_comparison(trials, [n for n in seqs.FIG5_COUNTS if n <= count] or [count])
    fig_sequential_fig5(by_count, figs)
    return {"by_count": by_count, "chain": chain}, trials * len(chain)


def _maps(size: Size, figs: Path) -> tuple[dict[str, pd.DataFrame], int]:
    from tdsim.viz.sequential import fig_sequential_map

    out: dict[str, pd.DataFrame] = {}
    played = 0
    slopes = []
    for spec in seqs.MAPS:
        n, count = int(size["closed_n"]), int(size["count"])
        closed = seqs.closed_form_map(spec, n, n, count)
        sim = seqs.simulated_map(spec, int(size["sim_n"]), int(size["sim_n"]), int(size["trials"]), count)
        out[f"{spec.name}_closed"], out[f"{spec.name}_simulated"] = closed, sim
        fig_sequential_map(closed, sim, figs)
        played += int(sim["simulated"].notna().sum()) * int(size["trials"])
        slopes.append(seqs.isoline_slopes(closed).assign(map=spec.name, x_name=spec.x, y_name=spec.y))
    out["isoline_slopes"] = pd.concat(slopes, ignore_index=True)
    return out, played


def _capture_time(size: Size, figs: Path) -> tuple[dict[str, pd.DataFrame], int]:
    tab = hyp.capture_time_table(int(size["trials"]), float(size["horizon"]))
    return {"capture_time": tab}, len(tab) * int(size["trials"])


def _breach_run(size: Size, figs: Path) -> tuple[dict[str, pd.DataFrame], int]:
    tab = hyp.breach_run_table(int(size["trials"]), float(size["horizon"]))
    return {"breach_run": tab}, len(tab) * int(size["trials"])


def _omega_cap(size: Size, figs: Path) -> tuple[dict[str, pd.DataFrame], int]:
    _, counts = hyp.omega_cap_counts(figs, int(size["radii"]), int(size["angles"]))
    return {"counts": counts}, 0


RUNNERS: dict[str, Callable[[Size, Path], tuple[dict[str, pd.DataFrame], int]]] = {
    "sequential-fig5": _fig5,
    "sequential-maps": _maps,
    "capture-time-fig5": _capture_time,
    "breach-run": _breach_run,
    "omega-cap": _omega_cap,
}


def run_stage(name: str, size: Size, out: Path) -> tuple[float, int, bool]:
    """Run one stage unless its tables are there at this size; returns (seconds, trials played, resumed)."""
    if name not in RUNNERS:
        raise ValueError(f"stage {name!r}: unknown; stages: {', '.join(RUNNERS)}")
    unknown = set(size) - set(FULL[name])
    if unknown:
        raise ValueError(f"stage {name!r}: unknown size keys {sorted(unknown)}; keys: {', '.join(FULL[name])}")
    size = {**FULL[name], **size}
    folder = out / name
    record = folder / "size.json"
    done = record.exists() and json.loads(record.read_text()) == size
    if done and all((folder / f"{t}.csv").exists() for t in TABLES[name]):
        return 0.0, 0, True
    t0 = time.perf_counter()
    tables, played = RUNNERS[name](size, out / "figures" / name)
    folder.mkdir(parents=True, exist_ok=True)
    for t in TABLES[name]:
        tables[t].to_csv(folder / f"{t}.csv", index=False)
    if "by_count" in tables:
        (folder / "eq14.txt").write_text(f"{tables['by_count'].attrs['eq14']!r}\n")
    record.write_text(json.dumps(size, sort_keys=True) + "\n")
    return time.perf_counter() - t0, played, False


def run_stages(out: Path, names: Sequence[str], quick: bool = False, size: Size | None = None) -> str:
    """Run only the named stages into ``out`` at their full (or ``quick``) size, with the keys of
    ``size`` replaced (e.g. ``{"trials": 20}``; each must be a size key of every named stage), each
    unless its tables are there at that size; returns their tables as markdown (as in ``tables.md``)."""
    unknown = [n for n in names if n not in RUNNERS]
    if unknown:
        raise ValueError(f"stage {unknown[0]!r}: unknown; stages: {', '.join(RUNNERS)}")
    chosen = list(dict.fromkeys(names))
    for name in chosen:  # every size key checked before any stage runs
        wrong = sorted(set(size or {}) - set(FULL[name]))
        if wrong:
            raise ValueError(f"stage {name!r}: unknown size keys {wrong}; keys: {', '.join(FULL[name])}")
    sizes = QUICK if quick else FULL
    for name in chosen:
        run_stage(name, {**sizes[name], **(size or {})}, out)
    return markdown(out, only=chosen)


# --------------------------------------------------------------------------------------
# tables.md
# --------------------------------------------------------------------------------------


def _f(v: object, digits: int = 2) -> str:
    if isinstance(v, float):
        return "" if math.isnan(v) else f"{v:.{digits}f}"
    return str(v)


def _md(tab: pd.DataFrame, cols: list[tuple[str, str, int]]) -> str:
    head = "| " + " | ".join(title for _, title, _ in cols) + " |"
    rule = "|" + "---|" * len(cols)
    body = ["| " + " | ".join(_f(row[c], d) for c, _, d in cols) + " |" for _, row in tab.iterrows()]
    return "\n".join([head, rule, *body])


INTERVAL, SOLVER = "paper-interval-hypothesis", "paper-replan-hypothesis"


def interval_markdown(out: Path) -> str:
    """The interval hypothesis (scenario paper-interval-hypothesis): capture fraction per weight and
    its paired differences against Earliest Breach, and against the solver's candidate set (the
    same cells of paper-replan-hypothesis, trial by trial). Empty if the scenario did not run."""
    from tdsim.analysis import load
    from tdsim.analysis.report import differences_table, replan_tables

    if not (out / INTERVAL / "trials").is_dir():
        return ""
    parts = [
        "## Eq. (7)'s interval as the capturable set (defender.capturable_set: interval)",
        replan_tables(out / INTERVAL),
        "Paired differences against Earliest Breach, interval:",
        differences_table(out / INTERVAL),
    ]
    if (out / SOLVER / "trials").is_dir():
        keys = ["period", "weight", "replan", "trial"]
        a = load(out / INTERVAL, "trials")[[*keys, "capture_fraction"]]
        b = load(out / SOLVER, "trials")[[*keys, "capture_fraction"]]
        m = a.merge(b, on=keys, suffixes=("_interval", "_solver"))
        m["diff"] = m["capture_fraction_interval"] - m["capture_fraction_solver"]
        g = m.groupby(["replan", "period"]).agg(
            cells_trials=("diff", "size"), differing=("diff", lambda d: int((d != 0).sum())), mean=("diff", "mean")
        )
        g = g.reset_index()
        cols = [("replan", "replan", 0), ("period", "T", 0), ("cells_trials", "paired (weight, trial)", 0)]
        cols += [("differing", "differing", 0), ("mean", "mean interval - solver", 5)]
        parts += ["Interval against the solver's set, paired by weight and trial:", _md(g, cols)]
    return "\n\n".join(parts)


def markdown(out: Path, only: Collection[str] | None = None) -> str:
    """Every stage's tables found in ``out``, as markdown sections (missing stages are skipped);
    ``only``: these stages' tables alone (and not the interval hypothesis, a scenario's)."""
    parts: list[str] = []
    interval = interval_markdown(out) if only is None else ""
    if interval:
        parts.append(interval)

    def load(stage: str, table: str) -> pd.DataFrame | None:
        path = out / stage / f"{table}.csv"
        return pd.read_csv(path) if path.exists() and (only is None or stage in only) else None

    by_count, chain = load("sequential-fig5", "by_count"), load("sequential-fig5", "chain")
    if by_count is not None and chain is not None:
        eq14 = (out / "sequential-fig5" / "eq14.txt").read_text().strip()
        cols = [("planner", "planner", 0), ("n", "N", 0), ("trials", "trials", 0), ("simulated", "simulated %", 2)]
        cols += [("ci95", "± 95%", 2), ("eq13", "eq. 13 %", 2)]
        if "safe_minus_eq8" in by_count:
            cols += [("safe_minus_eq8", "safe - eq8 (paired)", 2), ("safe_minus_eq8_ci95", "± 95%", 2)]
        parts.append(f"## Sequential arrivals: Fig. 5 (eq. 14 = {float(eq14):.2f} %)\n\n" + _md(by_count, cols))
        ccols = [("planner", "planner", 0), ("p_star", "p*", 4), ("capture_after_capture", "P(capture | captured)", 4)]
        ccols += [("n_after_capture", "n", 0), ("capture_after_breach", "P(capture | not captured)", 4)]
        ccols += [("escapes", "escapes", 0), ("plan_deviations", "plan deviations", 0), ("wall_seconds", "s", 1)]
        parts.append("The chain's premises, read off the games:\n\n" + _md(chain, ccols))
    slopes = load("sequential-maps", "isoline_slopes")
    if slopes is not None:
        text = ["## Sequential arrivals: Figs. 6 and 7"]
        for m in ("fig6", "fig7"):
            sim = load("sequential-maps", f"{m}_simulated")
            if sim is None:
                continue
            ok = sim[sim["simulated"].notna()].copy()
            ok["difference"] = ok["simulated"] - ok["eq13"]
            within = int((ok["difference"].abs() <= ok["ci95"].fillna(0) + 1e-9).sum())
            cols = [("x", str(sim["x_name"].iloc[0]), 3), ("y", str(sim["y_name"].iloc[0]), 3), ("p_star", "p*", 4)]
            cols += [("eq13", "eq. 13 %", 2), ("simulated", "simulated %", 2), ("ci95", "± 95%", 2)]
            cols += [("difference", "sim - eq. 13", 2), ("wall_seconds", "s", 1)]
            blank = int((sim["assumption"] != "holds").sum())
            text.append(
                f"{m}: {len(ok)} simulated cells ({int(sim['trials'].iloc[0])} trials x {int(sim['count'].iloc[0])}), "
                f"{within} within their interval of eq. 13; {blank} cells blank (assumption fails), "
                f"{ok['wall_seconds'].sum():.1f} s\n\n" + _md(ok, cols)
            )
        scols = [("map", "map", 0), ("level", "eq. 14 level %", 0), ("slope", "iso-line slope dy/dx", 3)]
        scols += [("columns", "columns", 0), ("max_residual", "max residual", 3)]
        text.append("Iso-line slopes (least squares through the crossings):\n\n" + _md(slopes, scols))
        parts.append("\n\n".join(text))
    ct = load("capture-time-fig5", "capture_time")
    if ct is not None:
        cols = [("period", "T", 0), ("capture_time", "capture_time", 0), ("trials", "trials", 0)]
        cols += [("horizon", "horizon", 0), ("capture_fraction", "capture fraction", 4), ("ci95", "± 95%", 4)]
        cols += [("breached", "breached", 0), ("escaped", "escaped", 0), ("active_at_horizon", "active", 0)]
        parts.append("## Fig. 5 with capture_time: printed (Earliest Breach)\n\n" + _md(ct, cols))
    br = load("breach-run", "breach_run")
    if br is not None:
        cols = [("period", "T", 0), ("breach_run", "breach run", 0), ("trials", "trials", 0)]
        cols += [("captured", "captured", 0), ("breached", "breached", 0), ("escaped", "escaped", 0)]
        cols += [("late_breaches", "late breaches", 0), ("late_mean", "late by (mean)", 3), ("late_max", "(max)", 3)]
        cols += [("mean_breach_game", "mean breach game", 4), ("capture_fraction", "capture fraction", 5)]
        cols += [("paired_difference", "rational - centre (paired)", 5), ("differing_trials", "differing trials", 0)]
        parts.append("## The breach run: rational (default) against apollonius_center\n\n" + _md(br, cols))
    oc = load("omega-cap", "counts")
    if oc is not None:
        cols = [("defender_at", "defender at", 0), ("cells", "cells", 0), ("interval", "interval capturable", 0)]
        cols += [("interval_not_eq8", "interval not Eq. (8)", 0), ("eq8_not_interval", "Eq. (8) not interval", 0)]
        cols += [("interval_not_safe", "interval not safe", 0), ("safe_not_interval", "safe not interval", 0)]
        parts.append("## Omega_cap: Eq. (7)'s interval against the solvers\n\n" + _md(oc, cols))
    return "\n\n".join(parts) + ("\n" if parts else "")
