"""The campaign's worker: plays the cases `campaign.py` writes, with the tdsim it can import.

Run by the campaign as ``python campaign_worker.py CASES.json START``; it plays the cases from
index START on and prints one JSON line per case: ``{"i": ..., "outcome": ..., "note": ...}``
with outcome ``clear``, ``traceback``, ``hang`` or ``silent-wrong``. Only this file imports
tdsim, so the campaign measures whichever tdsim is on the path (a checkout's, an installed one).

A scenario case is played through the command line (`typer.testing.CliRunner` on
``tdsim.cli.app``, one process for every case, so that a thousand files take a minute): an
uncaught exception is a traceback, exit 2 with one ``error:`` message of reasonable size is
clear. Cases that carry an expectation (a file that must be refused, a value that must be read
as written, a number of cells) are silent-wrong when the expectation fails.
"""

from __future__ import annotations

import json
import math
import os
import signal
import sys
import tempfile
import traceback
from pathlib import Path
from typing import Any

MAX_MESSAGE = 4000
"""A refusal longer than this is not a summary (a 10^4-cell sweep once printed 2.2 MB)."""


class Hang(BaseException):
    """A case ran past its time limit (BaseException: the CLI runner must not swallow it)."""


def _alarm(signum: int, frame: object) -> None:
    raise Hang()


def _dig(obj: Any, dotted: str) -> Any:
    for part in dotted.split("."):
        obj = getattr(obj, part)
    return obj


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    return bool(a == b) and type(a) in (type(b), int, float) and type(b) in (type(a), int, float)


def scenario_case(case: dict[str, Any], runner: Any, app: Any) -> tuple[str, str]:
    path = case["path"]
    res = runner.invoke(app, ["validate", path])
    if res.exception is not None and not isinstance(res.exception, SystemExit):
        tb = "".join(traceback.format_exception(res.exception)).strip().splitlines()
        return "traceback", f"validate: {tb[-1][:200]}"
    err = res.stderr.strip()
    expect = case.get("expect", "either")
    if res.exit_code == 0:
        if expect == "refuse":
            return "silent-wrong", f"accepted, should be refused ({case['why']})"
        from tdsim.io.scenario import load_scenario

        plan = load_scenario(path)
        for dotted, want in case.get("values", {}).items():
            got = _dig(plan.scenario, dotted)
            if not _same(got, want):
                return "silent-wrong", f"{dotted} read as {got!r}, written {want!r}"
        if "cells" in case and len(plan.cells) != case["cells"]:
            return "silent-wrong", f"{len(plan.cells)} cells, the file has {case['cells']}"
        if case.get("run") and len(plan.cells) <= 4:
            return run_case(case, plan, runner, app)
        return "clear", "accepted"
    if "Traceback" in err:
        return "traceback", f"validate printed a traceback: {err.splitlines()[-1][:200]}"
    if res.exit_code != 2 or not err.startswith("error:"):
        return "traceback", f"validate exit {res.exit_code}: {err[:200]!r}"
    if len(err) > MAX_MESSAGE:
        return "silent-wrong", f"a {len(err)}-character error (not a summary): {err[:120]!r}"
    if expect == "accept":
        return "silent-wrong", f"refused, should be accepted ({case['why']}): {err[:200]}"
    if case.get("message") and case["message"] not in err:
        return "silent-wrong", f"refused without saying {case['message']!r}: {err[:200]}"
    return "clear", err.splitlines()[0][:200]


def run_case(case: dict[str, Any], plan: Any, runner: Any, app: Any) -> tuple[str, str]:
    horizon = min(float(plan.scenario.run.horizon), 30.0)
    with tempfile.TemporaryDirectory(prefix="tdsim-campaign-run-") as tmp:
        res = runner.invoke(
            app,
            ["run", case["path"], "--trials", "1", "--horizon", repr(horizon), "--workers", "1",
             "--no-progress", "--out", str(Path(tmp) / "out")],
        )  # fmt: skip
    if res.exception is not None and not isinstance(res.exception, SystemExit):
        tb = "".join(traceback.format_exception(res.exception)).strip().splitlines()
        return "traceback", f"run: {tb[-1][:200]}"
    err = res.stderr.strip()
    if res.exit_code != 0 and ("tdsim bug" in err or "Traceback" in err):
        return "traceback", f"run: {err[:200]}"
    if res.exit_code != 0:
        return "clear", f"accepted, run refused: {err[:160]}"
    return "clear", "accepted and ran"


def env_case(case: dict[str, Any]) -> tuple[str, str]:
    """An environment misuse: ``code`` runs with ``env`` built from ``scenario``; it must raise
    ValueError or TypeError whose message contains ``names`` (``expect: raise``) or run (``work``)."""
    import copy  # noqa: F401  (for the cases' code)
    import pickle  # noqa: F401

    import numpy as np  # noqa: F401

    from tdsim.envs import TargetDefenseEnv, TargetDefenseParallelEnv  # noqa: F401

    scope: dict[str, Any] = dict(globals())
    scope.update(locals())
    scope["SCENARIO"] = case["scenario"]
    scope["TEAM"] = case.get("team_scenario")
    try:
        exec(case["code"], scope)  # the campaign's own cases
    except (ValueError, TypeError) as exc:
        if case["expect"] == "work":
            return "silent-wrong", f"refused, should work: {type(exc).__name__}: {str(exc)[:160]}"
        if case["names"] not in str(exc):
            return "silent-wrong", f"{type(exc).__name__} not naming {case['names']!r}: {str(exc)[:160]}"
        return "clear", f"{type(exc).__name__}: {str(exc)[:160]}"
    except Hang:
        raise
    except Exception as exc:  # what the campaign counts
        return "traceback", f"{type(exc).__name__}: {str(exc)[:160]}"
    if case["expect"] == "raise":
        return "silent-wrong", "accepted"
    return "clear", "works"


def main() -> None:
    # import tdsim as `python -m tdsim` does: from the working directory first, then PYTHONPATH
    sys.path[0] = os.getcwd()
    cases = json.loads(Path(sys.argv[1]).read_text())
    start = int(sys.argv[2])
    from typer.testing import CliRunner

    from tdsim.cli import app

    runner = CliRunner()
    try:  # compile (or load) the kernels before the first case's clock starts: a cost of startup, not of a case
        from tdsim.model import jit

        if jit.compiled_enabled():
            jit.warm()
    except (ImportError, AttributeError):
        pass
    signal.signal(signal.SIGALRM, _alarm)
    sys.setrecursionlimit(max(sys.getrecursionlimit(), 1000))
    for i in range(start, len(cases)):
        case = cases[i]
        signal.alarm(int(case.get("seconds", 30)))
        try:
            if case["kind"] == "env":
                outcome, note = env_case(case)
            else:
                outcome, note = scenario_case(case, runner, app)
        except Hang:
            outcome, note = "hang", f"more than {case.get('seconds', 30)} s"
        except Exception as exc:  # a check of the worker's failed: tdsim raised
            outcome, note = "traceback", f"{type(exc).__name__}: {str(exc)[:200]}"
        finally:
            signal.alarm(0)
        print(json.dumps({"i": i, "outcome": outcome, "note": note}), flush=True)


if __name__ == "__main__":
    main()
