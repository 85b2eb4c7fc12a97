"""Why a team that the ring argument covers still loses intruders: each breach, classified.

``tdsim teams-breaches OUT`` reads ``OUT/team-periodic`` (a `tdsim teams` folder; its trials table
only), replays every trial with a breach in a cell where the pooled argument
guarantees capture (``T >= A/N``, `tdsim.model.ring.availability_bound`) with events recorded, and
prints for each breach the defender whose contact started the breach run and the defender that had
planned to engage the intruder. "interference": they differ, i.e. a teammate (typically flying back
to its station) was sensed by an intruder another defender was approaching, and that pair's
Apollonius circle met the target. The argument assumes no such contacts. Each replay is checked to
reproduce the recorded breach count.

Options: ``--trials N --horizon H`` must match the run (default: the scenario file's sizes);
``--scenario FILE --run DIR`` another team scenario and its run folder, e.g.
``--scenario scenarios/team-idle-guaranteed.yaml --run RESULTS --radial``; ``--radial``: the idle run is
radial (``team.idle: guaranteed``), whose bound is A = `tdsim.model.ring.single_defender_cycle`.
`classify` gives one row per breach, `breach_summary` the counts per cell and the closing line.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pandas as pd

from tdsim.analysis.summaries import load
from tdsim.engine import run_trial
from tdsim.io.scenario import load_scenario
from tdsim.io.trial_specs import cell_spec, trial_rng
from tdsim.model import ring
from tdsim.model.params import GameParams

SCENARIO = Path(__file__).resolve().parents[2] / "scenarios" / "team-periodic.yaml"


def classify(
    run: Path, trials: int | None, horizon: float | None, scenario: Path = SCENARIO, radial: bool = False
) -> pd.DataFrame:
    """One row per breach in a covered cell of the run in ``run`` (a folder with a trials table)."""
    tr = load(run, "trials")
    plan = load_scenario(scenario, {"run.trials": trials, "run.horizon": horizon})
    cells = {c.key: c for c in plan.cells}
    g = tr.iloc[0]
    params = GameParams(
        target_radius=float(g["target_radius"]),
        sensing_radius=float(g["sensing_radius"]),
        tsr_width=float(g["tsr_width"]),
        speed_ratio=float(g["speed_ratio"]),
    )
    a = ring.single_defender_cycle(params) if radial else ring.availability_bound(params)
    sel = tr[(tr["n_breached"] > 0) & (tr["team_size"] >= 2) & (tr["period"] >= a / tr["team_size"])]
    rows = []
    for r in sel.to_dict("records"):
        spec = cell_spec(cells[str(r["cell"])], plan.scenario.name, int(r["trial"]), float(r["horizon"]))
        spec = dataclasses.replace(spec, options=dataclasses.replace(spec.options, record_events=True))
        res = run_trial(spec, trial_rng(plan.scenario.run.seed, int(r["trial"])))
        if int(res.tables["trials"]["n_breached"][0]) != int(r["n_breached"]):
            raise RuntimeError(f"cell {r['cell']} trial {r['trial']}: the replay does not reproduce the run")
        ev = pd.DataFrame(res.tables["events"])
        for b in ev[ev["kind"] == "breached"].to_dict("records"):
            plans = ev[(ev["kind"] == "plan") & (ev["intruder"] == b["intruder"])]
            planner = int(plans["defender"].iloc[-1]) if len(plans) else -1
            rows.append(
                {
                    "period": r["period"],
                    "team_size": r["team_size"],
                    "assignment": r["assignment"],
                    "trial": r["trial"],
                    "intruder": b["intruder"],
                    "breach_contact": b["defender"],
                    "planned_by": planner,
                    "interference": planner >= 0 and int(b["defender"]) != planner,
                }
            )
    return pd.DataFrame(rows)


def breach_summary(breaches: pd.DataFrame) -> str:
    """Breaches and interference per (period, team size, assignment), and the total, as text."""
    if breaches.empty:
        return "no breach in a cell the pooled argument covers\n"
    summary = breaches.groupby(["period", "team_size", "assignment"]).agg(
        breaches=("intruder", "size"), interference=("interference", "sum")
    )
    return (
        summary.to_string()
        + f"\n{int(breaches['interference'].sum())} of {len(breaches)} breaches: "
        + "a teammate's contact started the breach run\n"
    )
