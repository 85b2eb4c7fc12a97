"""The golden set: fixed trials whose every table is fingerprinted (tests/test_golden.py).

Each case is a list of trial specs that share one arrival stream (trial ``trial`` of ``seed``,
the stream `tdsim run` uses). A case is played twice: every spec alone (`run_trial`) and all
together (`run_lockstep`); both must give the stored fingerprints, column by column.

Regenerate the stored fingerprints only in a commit of its own that says which trials changed
and why: ``python -m tests.golden.cases --write``.
"""

from __future__ import annotations

import hashlib
import json
import sys
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from tdsim.engine import EngineOptions, TrialResult, TrialSpec, run_lockstep, run_trial
from tdsim.io.trial_specs import trial_rng
from tdsim.model.arrivals import BatchArrivals, PeriodicArrivals, PoissonArrivals, VonMisesAngles
from tdsim.model.params import PAPER_PARAMS
from tdsim.strategies import make_strategy

STORE = Path(__file__).with_name("fingerprints.json")
RECORD = {"record_path": True, "record_events": True, "record_intruder_path": True}
WEIGHTS = (0.0, 0.25, 0.5, 0.75, 1.0)
UNSTABLE = {"wall_seconds"}
"""Columns that measure the machine, not the game."""


@dataclass(frozen=True)
class Case:
    name: str
    arrivals: Any
    horizon: float
    options: Mapping[str, Any]
    strategies: Sequence[tuple[str, float | None]]
    seed: int
    trial: int = 0

    def specs(self) -> list[TrialSpec]:
        opts = EngineOptions(**{**RECORD, **self.options})
        out = []
        for k, (name, w) in enumerate(self.strategies):
            strat = make_strategy(name, w)
            labels = {"case": self.name, "member": k, "strategy": strat.name}
            out.append(TrialSpec(PAPER_PARAMS, self.arrivals, strat, self.horizon, opts, labels))
        return out

    def rng(self) -> Callable[[], np.random.Generator]:
        return lambda: trial_rng(self.seed, self.trial)


def _weights() -> list[tuple[str, float | None]]:
    return [("weighted_distance", w) for w in WEIGHTS]


CASES: list[Case] = [
    Case("periodic-T1", PeriodicArrivals(1.0), 400.0, {}, _weights(), seed=11),
    Case("periodic-T2", PeriodicArrivals(2.0), 1000.0, {}, _weights(), seed=12),
    Case("periodic-T8", PeriodicArrivals(8.0), 2000.0, {}, _weights(), seed=13),
    Case("periodic-T14", PeriodicArrivals(14.0), 3000.0, {}, _weights(), seed=14, trial=3),
    Case("batch-T4x2", BatchArrivals(4.0, 2), 600.0, {}, _weights(), seed=15),
    Case("poisson-0.5", PoissonArrivals(0.5), 600.0, {}, _weights(), seed=16),
    Case("vonmises-T2", PeriodicArrivals(2.0, VonMisesAngles(0.5, 2.0)), 600.0, {}, _weights(), seed=17),
    Case("eq8-T2", PeriodicArrivals(2.0), 600.0, {"planner": "eq8"}, _weights(), seed=18),
    Case("replan-arrival-T1", PeriodicArrivals(1.0), 300.0, {"replan": "arrival"}, _weights(), seed=19),
    Case("replan-arrival-T3", PeriodicArrivals(3.0), 600.0, {"replan": "arrival"}, _weights(), seed=20),
    Case(
        "other-options-T2",
        PeriodicArrivals(2.0),
        600.0,
        {"first_intruder": "strategy", "idle_stop": "center", "non_target_escape": "escape"},
        [("earliest_breach", None), ("nearest_agent", None), ("earliest_engagement", None)],
        seed=21,
    ),
]


def _column_digest(values: Sequence[Any]) -> str:
    arr = np.asarray(values)
    if arr.dtype.kind in "iu":
        data = arr.astype("<i8").tobytes()
    elif arr.dtype.kind == "f":
        data = arr.astype("<f8").tobytes()
    elif arr.dtype.kind == "b":
        data = arr.astype("u1").tobytes()
    else:
        data = "\x1f".join(repr(v) for v in values).encode()
    return f"{arr.dtype.kind}:{len(values)}:{hashlib.sha256(data).hexdigest()[:24]}"


def fingerprint(res: TrialResult) -> dict[str, dict[str, str]]:
    """table -> column -> 'dtype kind:rows:sha256 of the values' (floats to the last bit)."""
    return {
        table: {col: _column_digest(vals) for col, vals in cols.items() if col not in UNSTABLE}
        for table, cols in sorted(res.tables.items())
    }


def exact_values(res: TrialResult) -> dict[str, Any]:
    """A few values written out, so a failure says what moved, not only that a hash did."""
    intr = res.tables["intruders"]
    return {
        "summary": {k: v for k, v in res.summary.items() if k not in UNSTABLE},
        "first_t_end": [repr(float(t)) for t in list(intr["t_end"])[:5]],
        "first_outcomes": list(intr["outcome"])[:5],
    }


def play(case: Case, lockstep: bool) -> list[TrialResult]:
    specs = case.specs()
    if lockstep:
        return run_lockstep(specs, case.rng())
    return [run_trial(s, case.rng()()) for s in specs]


def compute() -> dict[str, Any]:
    out: dict[str, Any] = {}
    for case in CASES:
        results = play(case, lockstep=False)
        out[case.name] = [{"tables": fingerprint(r), "exact": exact_values(r)} for r in results]
    return out


def load() -> dict[str, Any]:
    return json.loads(STORE.read_text())  # type: ignore[no-any-return]


def main(argv: list[str]) -> int:
    if argv != ["--write"]:
        print("usage: python -m tests.golden.cases --write   (in a commit of its own)")
        return 2
    STORE.write_text(json.dumps(compute(), indent=1, sort_keys=True, default=repr) + "\n")
    print(f"wrote {STORE}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
