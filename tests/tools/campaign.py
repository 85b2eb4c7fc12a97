"""Fuzz-and-fault campaign: hostile scenario files, environment misuses and injected faults,
each counted as clear, traceback, hang, silent-wrong or lost.

Run: ``python tests/tools/campaign.py [--quick] [--files N] [--seed S] [--keep DIR]`` (or
``make campaign``). This script does not import tdsim: it drives ``python -m tdsim`` and the
worker beside it (`campaign_worker.py`, the one file that imports tdsim), so it measures
whichever tdsim the interpreter imports (set PYTHONPATH to measure another checkout).

* Fuzzed scenario files: valid scenarios mutated one to three times (values at the edges, wrong
  types, deleted and misspelled keys, duplicate keys, control characters, deep nesting, huge
  lists and files, near-equal list values, signed zeros, ``1e6``-style numbers, byte damage).
  Each file is validated through the command line; some of the accepted ones are run (one
  trial, a short horizon). Mutations that must be refused, or must be read as written, are
  silent-wrong when they are not; a refusal longer than a summary is silent-wrong too.
* Environment misuses: bad arguments to the environments' constructors, ``reset`` and ``step``
  (each must be a ValueError or TypeError naming the argument), copies after ``reset``.
* Injected faults: damage to one results folder (chunks, records, the manifest, the lock,
  loads during a live run, a kill of the driver); each is judged by ``tdsim verify``, a load, a
  rerun of ``tdsim run`` and a comparison of every table with a clean run. A fault is clear when
  it was reported and nothing was lost, silent-wrong when it was not reported (or a load returned
  other data without a word), lost when a table differs after the rerun.

Exit 1 if any count other than tried and clear is not zero.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections import Counter
from collections.abc import Callable
from pathlib import Path
from typing import Any

import yaml

HERE = Path(__file__).resolve().parent
WORKER = HERE / "campaign_worker.py"
TDSIM = [sys.executable, "-m", "tdsim"]
OUTCOMES = ("clear", "traceback", "hang", "silent-wrong", "lost")

# --------------------------------------------------------------------------------------
# fuzzed scenario files
# --------------------------------------------------------------------------------------

BASES: list[dict[str, Any]] = [
    {
        "name": "fuzz",
        "game": {"target_radius": 4, "sensing_radius": 1, "tsr_width": 5, "speed_ratio": 0.75},
        "arrivals": {"process": "periodic", "period": 2},
        "defender": {"strategy": "weighted_distance", "weight": 0.25},
        "run": {"horizon": 200, "trials": 2, "seed": 7},
    },
    {
        "name": "fuzz-poisson",
        "arrivals": {"process": "poisson", "rate": 0.5, "angles": {"distribution": "von_mises", "mu": 1.0, "kappa": 2}},
        "defender": {"strategy": "earliest_breach"},
        "run": {"horizon": 100, "trials": 3, "seed": 1, "chunk": 2},
        "record": ["trials", "intruders", "events"],
    },
    {
        "name": "fuzz-team",
        "game": {"target_radius": 4, "sensing_radius": 1, "tsr_width": 5, "speed_ratio": 0.75},
        "arrivals": {"process": "periodic", "period": 3},
        "defender": {"strategy": "weighted_distance", "weight": 0.25},
        "team": {"size": 2, "assignment": "independent", "contact": "pair"},
        "run": {"horizon": 100, "trials": 2, "seed": 3},
    },
    {
        "name": "fuzz-seq",
        "arrivals": {"process": "sequential", "count": 5},
        "defender": {"strategy": "nearest_agent", "idle_stop": "center"},
        "intruders": {"speed_ratio": {"distribution": "choice", "values": [0.5, 0.75], "p": [0.5, 0.5]}},
        "run": {"horizon": 100, "trials": 2, "seed": 5},
    },
]

EDGES: list[Any] = [
    0, -1, 1, 0.5, 2, 1e-300, 1e300, 1e-9, 10**6, 2**63, 2**70, -0.0, float("nan"), float("inf"),
    "abc", "", True, False, None, [], {}, [1, "x"], [0.5, 0.6], {"a": 1},
]  # fmt: skip


def _leaves(d: dict[str, Any], prefix: str = "") -> list[str]:
    out = []
    for k, v in d.items():
        p = f"{prefix}{k}"
        if isinstance(v, dict):
            out.extend(_leaves(v, p + "."))
        else:
            out.append(p)
    return out


def _set(d: dict[str, Any], dotted: str, value: Any) -> None:
    *head, last = dotted.split(".")
    for h in head:
        d = d.setdefault(h, {})
    d[last] = value


def _delete(d: dict[str, Any], dotted: str) -> None:
    *head, last = dotted.split(".")
    for h in head:
        d = d[h]
    del d[last]


def _dump(d: dict[str, Any]) -> str:
    return yaml.safe_dump(d, sort_keys=False, default_flow_style=False)


def _wide(d: dict[str, Any]) -> str:
    return yaml.safe_dump(d, sort_keys=False, default_flow_style=None, width=10**9)


Mutation = Callable[[random.Random, dict[str, Any]], tuple[str | bytes, dict[str, Any]]]


def m_edge(r: random.Random, d: dict[str, Any]) -> tuple[str, dict[str, Any]]:
    path = r.choice([p for p in _leaves(d) if p != "name"])
    v = r.choice(EDGES)
    _set(d, path, v)
    case: dict[str, Any] = {"why": f"{path} = {v!r}"}
    # a number accepted must be read as written
    if isinstance(v, (int, float)) and not isinstance(v, bool) and v == v:
        case["values"] = {path: v}
    return _dump(d), case


def m_delete(r: random.Random, d: dict[str, Any]) -> tuple[str, dict[str, Any]]:
    path = r.choice(_leaves(d))
    _delete(d, path)
    return _dump(d), {"why": f"deleted {path}"}


def m_misspell(r: random.Random, d: dict[str, Any]) -> tuple[str, dict[str, Any]]:
    path = r.choice([p for p in _leaves(d) if len(p.split(".")[-1]) > 3])
    *head, last = path.split(".")
    i = r.randrange(len(last) - 1)
    wrong = last[:i] + last[i + 1] + last[i] + last[i + 2 :]
    if wrong == last:
        wrong = last + "x"
    node = d
    for h in head:
        node = node[h]
    node[wrong] = node.pop(last)
    return _dump(d), {"expect": "refuse", "why": f"misspelled {path} as {wrong}"}


def m_duplicate(r: random.Random, d: dict[str, Any]) -> tuple[str, dict[str, Any]]:
    lines = _dump(d).splitlines()
    candidates = [i for i, line in enumerate(lines) if ":" in line and not line.lstrip().startswith("-")]
    i = r.choice(candidates)
    line = lines[i]
    key = line.split(":")[0].strip()
    indent = line[: len(line) - len(line.lstrip())]
    if line.rstrip().endswith(":"):  # a section: repeat it whole
        block = [line]
        j = i + 1
        while j < len(lines) and lines[j].startswith(indent + " "):
            block.append(lines[j])
            j += 1
        lines[j:j] = block
    else:
        lines.insert(i + 1, f"{indent}{key}: {r.choice(['0.5', '3', 'x', '[1, 2]'])}")
    return "\n".join(lines) + "\n", {"expect": "refuse", "why": f"duplicate key {key}", "message": key}


def m_control(r: random.Random, d: dict[str, Any]) -> tuple[str, dict[str, Any]]:
    text = _dump(d)
    c = chr(r.choice([*range(0, 9), 11, 12, *range(14, 32), 0x7F]))
    where = r.choice(["comment", "value", "anywhere"])
    if where == "comment":
        text = f"# a comment {c} here\n" + text
    elif where == "value":
        text = text.replace("name: ", f"description: 'a{c}b'\nname: ", 1)
    else:
        i = r.randrange(len(text))
        text = text[:i] + c + text[i:]
    return text, {"expect": "refuse", "why": f"control character {ord(c):#x} in {where}"}


def m_deep(r: random.Random, d: dict[str, Any]) -> tuple[str, dict[str, Any]]:
    n = r.choice([200, 450, 600, 1000, 5000, 20000])
    style = r.choice(["flow-list", "flow-map", "block"])
    if style == "flow-list":
        deep = "[" * n + "]" * n
    elif style == "flow-map":
        deep = "{a: " * n + "1" + "}" * n
    else:
        n = min(n, 2000)
        deep = "\n" + "".join("  " * k + "a:\n" for k in range(1, n)) + "  " * n + "1"
    return _dump(d) + f"description: {deep}\n", {"expect": "refuse", "why": f"{n} levels of {style}"}


def m_huge_list(r: random.Random, d: dict[str, Any]) -> tuple[str, dict[str, Any]]:
    n = r.choice([10_001, 20_000, 100_000])
    values = [2.0 + k / n for k in range(n)]
    if r.random() < 0.5:
        values[r.randrange(n)] = -1.0
    d["arrivals"] = {"process": "periodic", "period": values}
    return _wide(d), {"expect": "refuse", "why": f"a list of {n} periods", "seconds": 60}


def m_breaking_sweep(r: random.Random, d: dict[str, Any]) -> tuple[str, dict[str, Any]]:
    n = r.choice([2_000, 10_000])
    d["game"] = {"target_radius": 4, "sensing_radius": 1, "tsr_width": 0.5,
                 "speed_ratio": [0.5 + 0.49 * k / n for k in range(n)]}  # fmt: skip
    d["arrivals"] = {"process": "periodic", "period": 2}
    d["defender"] = {"strategy": "earliest_breach"}
    d.pop("team", None)
    d.pop("intruders", None)
    return _wide(d), {"expect": "refuse", "why": f"{n} cells breaking Assumption (2)", "seconds": 60}


def m_million_cells(r: random.Random, d: dict[str, Any]) -> tuple[str, dict[str, Any]]:
    d["game"] = {"target_radius": [4 + k / 100 for k in range(100)],
                 "sensing_radius": [1 + k / 1000 for k in range(100)],
                 "tsr_width": [5 + k / 10 for k in range(100)], "speed_ratio": 0.75}  # fmt: skip
    d["run"] = {**d.get("run", {}), "max_cells": 10**7}
    return _wide(d), {"why": "10^6 cells with run.max_cells raised", "seconds": 60}


def m_near_equal(r: random.Random, d: dict[str, Any]) -> tuple[str, dict[str, Any]]:
    x = r.choice([2.0, 3.5, 1.25])
    eps = r.choice([1e-6, 1e-7, 1e-9, 1e-12])
    d.pop("team", None)
    d.pop("intruders", None)
    d["arrivals"] = {"process": "periodic", "period": [x, x * (1 + eps)]}
    d["defender"] = {"strategy": "earliest_breach"}
    return _dump(d), {"expect": "accept", "why": f"periods {x} and {x * (1 + eps)!r}", "cells": 2}


def m_signed_zero(r: random.Random, d: dict[str, Any]) -> tuple[str, dict[str, Any]]:
    d.pop("team", None)
    d.pop("intruders", None)
    d["defender"] = {"strategy": "weighted_distance", "weight": [0.0, -0.0]}
    d["arrivals"] = {"process": "periodic", "period": 2}
    # one value written twice: a repeated cell, refused
    return _dump(d), {"expect": "refuse", "why": "weights 0.0 and -0.0 (one value)"}


def m_exponent(r: random.Random, d: dict[str, Any]) -> tuple[str, dict[str, Any]]:
    written, value = r.choice([("1e2", 100.0), ("2.5E2", 250.0), ("1e+2", 100.0), ("5e1", 50.0), ("1E2", 100.0)])
    d.setdefault("run", {})["horizon"] = "HORIZON"
    text = _dump(d).replace("'HORIZON'", written).replace("HORIZON", written)
    return text, {"expect": "accept", "why": f"horizon: {written}", "values": {"run.horizon": value}}


def m_bytes(r: random.Random, d: dict[str, Any]) -> tuple[bytes, dict[str, Any]]:
    b = bytearray(_dump(d).encode())
    for _ in range(r.randint(1, 4)):
        what = r.random()
        i = r.randrange(len(b))
        if what < 0.3:
            del b[i]
        elif what < 0.6:
            b.insert(i, r.choice(b"{}[]:,-'\"&*!|>%@` \t\n#?"))
        elif what < 0.8:
            b[i] = r.randrange(256)
        else:
            b[i:i] = b"\xff\xfe"
    return bytes(b), {"why": "byte damage"}


def m_oversize(r: random.Random, d: dict[str, Any]) -> tuple[str, dict[str, Any]]:
    return _dump(d) + "# " + "x" * 1_100_000 + "\n", {"expect": "refuse", "why": "a 1.1 MB file"}


def m_alias_bomb(r: random.Random, d: dict[str, Any]) -> tuple[str, dict[str, Any]]:
    lines = ['a0: &a0 ["x","x","x","x","x","x","x","x","x"]']
    lines += [f"a{k}: &a{k} [" + ",".join([f"*a{k - 1}"] * 9) + "]" for k in range(1, 9)]
    return _dump(d) + "\n".join(lines) + "\n", {"expect": "refuse", "why": "alias bomb"}


def m_shape(r: random.Random, d: dict[str, Any]) -> tuple[str, dict[str, Any]]:
    text = r.choice([
        "", "---\n", "[1, 2]\n", "42\n", "name: x\n---\nname: y\n", "~\n", "!!python/object:os.system {}\n",
        _dump(d) + "---\n" + _dump(d), _dump(d).replace("  ", "\t", 1), _dump(d)[: r.randrange(1, 60)],
    ])  # fmt: skip
    return text, {"why": "document shape"}


def m_seed(r: random.Random, d: dict[str, Any]) -> tuple[str, dict[str, Any]]:
    v = r.choice([-1, 2**63, 2**64, 1.5, "7"])
    d.setdefault("run", {})["seed"] = v
    return _dump(d), {"expect": "refuse", "why": f"seed {v!r}"}


MUTATIONS: list[tuple[Mutation, int]] = [
    (m_edge, 30), (m_delete, 8), (m_misspell, 8), (m_duplicate, 8), (m_control, 6), (m_deep, 4),
    (m_huge_list, 1), (m_breaking_sweep, 1), (m_million_cells, 1), (m_near_equal, 4), (m_signed_zero, 2),
    (m_exponent, 4), (m_bytes, 10), (m_oversize, 1), (m_alias_bomb, 1), (m_shape, 3), (m_seed, 3),
]  # fmt: skip
HEAVY = {m_huge_list: 3, m_breaking_sweep: 3, m_million_cells: 2, m_oversize: 3}
"""Mutations that take seconds each: at most this many files of each."""
TEXTUAL = {m_duplicate, m_control, m_deep, m_bytes, m_oversize, m_alias_bomb, m_shape, m_exponent}
"""Mutations of the text: a later mutation, which reads the file back and writes it again, undoes them."""
ALONE = {m_huge_list, m_breaking_sweep, m_million_cells, m_near_equal, m_signed_zero, m_oversize, m_shape}
"""Mutations that replace a whole part of the file: applied alone."""


def fuzz_cases(n: int, seed: int, folder: Path, run_every: int, heavy: bool = True) -> list[dict[str, Any]]:
    """``n`` fuzzed files in ``folder`` and what each must do; every ``run_every``-th accepted one is
    also run. ``heavy=False`` leaves out the mutations that take seconds (`HEAVY`)."""
    caps = HEAVY if heavy else dict.fromkeys(HEAVY, 0)
    r = random.Random(seed)
    weights = [w for _, w in MUTATIONS]
    used: Counter[Mutation] = Counter()
    cases = []
    for k in range(n):
        d = json.loads(json.dumps(r.choice(BASES)))
        m = r.choices([m for m, _ in MUTATIONS], weights)[0]
        while m in caps and used[m] >= caps[m]:
            m = r.choices([m for m, _ in MUTATIONS], weights)[0]
        used[m] += 1
        rounds = 1 if m in ALONE else r.choice([1, 1, 2, 3])
        combined: dict[str, Any] = {"why": ""}
        text: str | bytes = ""
        previous: Mutation | None = None
        for j in range(rounds):
            mj = m if j == 0 else r.choices([m for m, _ in MUTATIONS if m not in ALONE])[0]
            if j:
                if not isinstance(text, str) or len(text) > 20_000:
                    break
                try:
                    loaded = yaml.safe_load(text)
                except (yaml.YAMLError, RecursionError, ValueError):
                    break
                if not isinstance(loaded, dict):
                    break
                d = loaded
            try:
                text_j, case = mj(r, d)
            except (RecursionError, IndexError, KeyError, TypeError, AttributeError):
                break  # the mutation does not apply to what the earlier ones left
            text = text_j
            if j == 0:
                combined = case
            else:  # a second mutation can make either outcome right: keep only a refusal that survives
                kept = combined.get("expect") == "refuse" and previous not in TEXTUAL
                refuse = kept or case.get("expect") == "refuse"
                combined = {"why": f"{combined['why']}; {case['why']}", **({"expect": "refuse"} if refuse else {})}
            previous = mj
        path = folder / f"f{k:05d}.yaml"
        if isinstance(text, bytes):
            path.write_bytes(text)
        else:
            path.write_text(text, encoding="utf-8", errors="surrogatepass")
        cases.append({"kind": "scenario", "path": str(path), "run": k % run_every == 0, **combined})
    return cases


# --------------------------------------------------------------------------------------
# environment misuses
# --------------------------------------------------------------------------------------

ENV_SCENARIO = {
    "name": "env-misuse",
    "arrivals": {"process": "periodic", "period": 2},
    "defender": {"strategy": "weighted_distance", "weight": 0.25},
    "run": {"horizon": 40, "trials": 2, "seed": 3},
}
TEAM_SCENARIO = {**ENV_SCENARIO, "team": {"size": 2, "assignment": "independent"}}
G = "env = TargetDefenseEnv(SCENARIO)\n"
P = "env = TargetDefenseParallelEnv(TEAM)\n"
ENV_MISUSES: list[tuple[str, str, str]] = [
    # (code, expect 'raise', 'work' or 'work-or-clear', the name the message must contain)
    ("TargetDefenseEnv(SCENARIO, max_candidates=0)", "raise", "max_candidates"),
    ("TargetDefenseEnv(SCENARIO, max_candidates=-3)", "raise", "max_candidates"),
    ("TargetDefenseEnv(SCENARIO, max_candidates=2.5)", "raise", "max_candidates"),
    ("TargetDefenseEnv(SCENARIO, max_candidates=True)", "raise", "max_candidates"),
    ("TargetDefenseEnv(SCENARIO, max_candidates=10**6)", "raise", "max_candidates"),
    ("TargetDefenseEnv(SCENARIO, max_candidates=np.int64(4)).reset(seed=1)", "work", ""),
    ("TargetDefenseEnv(SCENARIO, cell=-1)", "raise", "cell"),
    ("TargetDefenseEnv(SCENARIO, cell=True)", "raise", "cell"),
    ("TargetDefenseEnv(SCENARIO, cell=np.int64(0)).reset(seed=1)", "work", ""),
    ("TargetDefenseEnv(SCENARIO, reward_weights=(1, float('nan'), 0))", "raise", "reward_weights"),
    ("TargetDefenseEnv(SCENARIO, render_mode='human')", "raise", "render_mode"),
    (G + "env.reset(seed=1.5)", "raise", "seed"),
    (G + "env.reset(seed=-1)", "raise", "seed"),
    (G + "env.reset(seed=2**63)", "raise", "seed"),
    (G + "env.reset(seed=2**64)", "raise", "seed"),
    (G + "env.reset(seed=True)", "raise", "seed"),
    (G + "env.reset(seed='1')", "raise", "seed"),
    (G + "env.reset(seed=np.int64(3))", "work", ""),
    (G + "env.reset(seed=np.uint8(3))", "work", ""),
    (G + "env.reset(seed=2**63 - 1)", "work", ""),
    (G + "env.reset(seed=0, options={'trial': True})", "raise", "trial"),
    (G + "env.reset(seed=0, options={'trial': -1})", "raise", "trial"),
    (G + "env.reset(seed=0, options={'trial': 1.5})", "raise", "trial"),
    (G + "env.reset(seed=0, options={'trial': '1'})", "raise", "trial"),
    (G + "env.reset(seed=0, options={'trial': np.int64(1)})", "work", ""),
    (G + "env.reset(seed=0, options={'trial': np.int32(1)})", "work", ""),
    (G + "env.reset(seed=0, options={'trial': 2**63})", "raise", "trial"),
    (G + "env.reset(seed=0, options=[1])", "raise", "options"),
    (G + "env.reset(seed=0)\nenv.step(float('inf'))", "raise", "action"),
    (G + "env.reset(seed=0)\nenv.step(float('nan'))", "raise", "action"),
    (G + "env.reset(seed=0)\nenv.step(1.5)", "raise", "action"),
    (G + "env.reset(seed=0)\nenv.step(-1)", "raise", "action"),
    (G + "env.reset(seed=0)\nenv.step(10**30)", "raise", "action"),
    (G + "env.reset(seed=0)\nenv.step('0')", "raise", "action"),
    (G + "env.reset(seed=0)\nenv.step(None)", "raise", "action"),
    (G + "env.reset(seed=0)\nenv.step(True)", "raise", "action"),
    (G + "env.reset(seed=0)\nenv.step(np.int64(env.idle))", "work", ""),
    (G + "env.reset(seed=0)\nenv.step(np.array(env.idle))", "work", ""),
    (G + "env.reset(seed=0)\nc = pickle.loads(pickle.dumps(env))\nc.step(c.idle)", "work-or-clear", "pickle"),
    (G + "env.reset(seed=0)\nc = copy.deepcopy(env)\nc.step(c.idle)", "work-or-clear", "cop"),
    (P + "env.reset(seed=1.5)", "raise", "seed"),
    (P + "env.reset(seed=2**64)", "raise", "seed"),
    (P + "env.reset(seed=np.int64(2))", "work", ""),
    (P + "env.reset(seed=0, options={'trial': True})", "raise", "trial"),
    (P + "env.reset(seed=0, options={'trial': np.int64(1)})", "work", ""),
    (P + "env.reset(seed=0)\nenv.step({a: float('inf') for a in env.agents})", "raise", "action"),
    (P + "env.reset(seed=0)\nenv.step({a: 1.5 for a in env.agents})", "raise", "action"),
    ("TargetDefenseParallelEnv(TEAM, max_candidates=10**6)", "raise", "max_candidates"),
    ("TargetDefenseParallelEnv(TEAM, max_candidates=0)", "raise", "max_candidates"),
    (P + "env.reset(seed=0)\nc = copy.deepcopy(env)", "work-or-clear", "cop"),
]


def env_cases() -> list[dict[str, Any]]:
    out = []
    for code, expect, names in ENV_MISUSES:
        out.append({"kind": "env", "code": code, "expect": "raise" if expect == "raise" else "work",
                    "lenient": expect == "work-or-clear", "names": names, "why": code.splitlines()[-1],
                    "scenario": ENV_SCENARIO, "team_scenario": TEAM_SCENARIO})  # fmt: skip
    return out


# --------------------------------------------------------------------------------------
# playing cases in the worker
# --------------------------------------------------------------------------------------


def play(cases: list[dict[str, Any]], work: Path) -> list[dict[str, Any]]:
    """Every case's outcome; a worker that dies or hangs past the case's limit is restarted after it."""
    path = work / "cases.json"
    path.write_text(json.dumps(cases))
    results: dict[int, dict[str, Any]] = {}
    start = 0
    while start < len(cases):
        p = subprocess.Popen([sys.executable, str(WORKER), str(path), str(start)], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)  # fmt: skip
        assert p.stdout is not None
        for line in p.stdout:
            try:
                row = json.loads(line)
            except ValueError:
                continue
            results[row["i"]] = row
            start = row["i"] + 1
        p.wait()
        if start < len(cases) and start not in results:
            err = (p.stderr.read() if p.stderr else "").strip().splitlines()
            last = err[-1][:160] if err else ""
            results[start] = {
                "i": start,
                "outcome": "traceback",
                "note": f"the worker died (exit {p.returncode}): {last}",
            }
            start += 1
    out = []
    for i, case in enumerate(cases):
        row = results[i]
        if case.get("lenient") and row["outcome"] == "silent-wrong" and "refused, should work" in row["note"]:
            # copying may be refused, with a message that says so
            row = {**row, "outcome": "clear" if case["names"] in row["note"] else "silent-wrong"}
        out.append({**row, "why": case.get("why", "")})
    return out


# --------------------------------------------------------------------------------------
# injected faults
# --------------------------------------------------------------------------------------

SCENARIO = """\
name: campaign
arrivals: {process: periodic, period: [2, 3]}
defender: {strategy: [earliest_breach, nearest_agent]}
run: {horizon: 120, trials: 6, seed: 11, chunk: 2}
record: [trials, intruders, defender_path, events]
"""
OTHER = SCENARIO.replace("period: [2, 3]", "period: [2, 4]")
TABLES = ("trials", "intruders", "defender_path", "events")
SLOW = """\
name: campaign-slow
arrivals: {process: periodic, period: 1}
defender: {strategy: earliest_breach}
run: {horizon: 3000, trials: 40, seed: 3, chunk: 1}
record: [trials]
"""
SLOW_TABLES = ("trials",)
LOADER = """\
import sys, json, warnings
import pandas as pd
from tdsim.analysis import load
out, tables, n = sys.argv[1], sys.argv[2].split(","), int(sys.argv[3])
for _ in range(n):
    for table in tables:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                df = load(out, table)
            except Exception as exc:
                print(json.dumps({"table": table, "error": type(exc).__name__, "message": str(exc)[:300]}), flush=True)
                continue
        df = df.drop(columns=["wall_seconds"], errors="ignore")
        df = df.sort_values(list(df.columns), kind="stable").reset_index(drop=True)
        print(json.dumps({"table": table, "rows": len(df),
                          "hash": int(pd.util.hash_pandas_object(df, index=False).sum() % 2**61),
                          "warned": [str(w.message)[:200] for w in caught],
                          "partial": bool(df.attrs.get("partial"))}), flush=True)
"""


def tdsim(*args: str | Path, timeout: float = 600) -> subprocess.CompletedProcess[str]:
    return subprocess.run([*TDSIM, *map(str, args)], capture_output=True, text=True, timeout=timeout, check=False)


def load_rows(out: Path, tables: str, n: int = 1) -> list[dict[str, Any]]:
    """``n`` rounds of loads of each of the comma-separated ``tables``, one result each."""
    r = subprocess.run([sys.executable, "-c", LOADER, str(out), tables, str(n)], capture_output=True, text=True,
                       timeout=600, check=False)  # fmt: skip
    rows = [json.loads(x) for x in r.stdout.splitlines() if x.startswith("{")]
    if r.returncode != 0 and not rows:
        last = r.stderr.strip().splitlines()[-1] if r.stderr.strip() else ""
        rows = [{"table": tables.split(",")[0], "error": "crash", "message": last}]
    return rows


def digest(out: Path, names: tuple[str, ...]) -> dict[str, Any]:
    """Each table's row count and content hash (or the error a load raised), in one process."""
    got = {
        r.get("table"): {k: v for k, v in r.items() if k in ("rows", "hash", "error")}
        for r in load_rows(out, ",".join(names))
    }
    return {t: got.get(t, {"error": "crash"}) for t in names}


def nth(out: Path, table: str, i: int = 1) -> Path:
    return sorted((out / table).glob("*.parquet"))[i]


def record(out: Path, i: int) -> Path:
    return sorted((out / "_tdsim_chunks").glob("*.json"))[i]


def truncate(p: Path) -> None:
    p.write_bytes(p.read_bytes()[: p.stat().st_size // 2])


def flip(p: Path) -> None:
    b = bytearray(p.read_bytes())
    b[len(b) // 3] ^= 0x10
    p.write_bytes(bytes(b))


def _swap(a: Path, b: Path) -> None:
    tmp = a.with_name("swap.tmp")
    a.rename(tmp)
    b.rename(a)
    tmp.rename(b)


def _append(p: Path) -> None:
    with p.open("ab") as f:
        f.write(b"garbage")


def _edit_json(p: Path, edit: Callable[[dict[str, Any]], None]) -> None:
    d = json.loads(p.read_text())
    edit(d)
    p.write_text(json.dumps(d))


def _rename_task(man: dict[str, Any]) -> None:
    man["tasks"][0] = man["tasks"][0][:-1] + "9"


def _wrong_type(rec: dict[str, Any]) -> None:
    rec["files"]["trials"] = []


def _wrong_rows(rec: dict[str, Any]) -> None:
    rec["files"]["trials"]["rows"] = 999


def _overwrite_chunk(out: Path) -> None:
    """Another chunk's file in place of one, its record rewritten to match, the manifest gone:
    only the file's own rows can tell (the trial numbers of the other chunk)."""
    a, b = nth(out, "trials", 0), nth(out, "trials", 1)
    shutil.copyfile(a, b)

    def edit(d: dict[str, Any]) -> None:
        d["files"]["trials"]["sha256"] = hashlib.sha256(b.read_bytes()).hexdigest()
        d["files"]["trials"]["bytes"] = b.stat().st_size

    _edit_json(out / "_tdsim_chunks" / f"{b.stem}.json", edit)
    (out / "_tdsim_run.json").unlink()


def file_faults() -> dict[str, Callable[[Path], None]]:
    faults: dict[str, Callable[[Path], None]] = {}
    for t in TABLES:
        faults[f"truncate a {t} chunk"] = lambda out, t=t: truncate(nth(out, t))
        faults[f"delete a {t} chunk"] = lambda out, t=t: nth(out, t).unlink()
        faults[f"flip a bit in a {t} chunk"] = lambda out, t=t: flip(nth(out, t, 2))
    faults["empty a trials chunk (0 bytes)"] = lambda out: nth(out, "trials", 3).write_bytes(b"")
    faults["swap two intruders chunks"] = lambda out: _swap(nth(out, "intruders", 0), nth(out, "intruders", 1))
    faults["delete a chunk record"] = lambda out: record(out, 0).unlink()
    faults["garble a chunk record"] = lambda out: record(out, 1).write_text("{")
    faults["a record's trials entry of the wrong type ([])"] = lambda out: _edit_json(record(out, 2), _wrong_type)
    faults["a record's rows field corrupted"] = lambda out: _edit_json(record(out, 3), _wrong_rows)
    faults["delete a whole table folder"] = lambda out: shutil.rmtree(out / "events")
    faults["leave a stale temporary file"] = lambda out: (out / "trials" / ".x.parquet.1.tmp").write_text("half")
    faults["append garbage to a defender_path chunk"] = lambda out: _append(nth(out, "defender_path", 4))
    faults["delete the manifest"] = lambda out: (out / "_tdsim_run.json").unlink()
    faults["truncate the manifest"] = lambda out: truncate(out / "_tdsim_run.json")
    faults["rename a task in the manifest"] = lambda out: _edit_json(out / "_tdsim_run.json", _rename_task)
    faults["another chunk's file in place of one, manifest gone"] = _overwrite_chunk
    return faults


QUICK_FAULTS = ("a record's trials entry of the wrong type ([])",)


def _wait_for_files(p: subprocess.Popen[str], out: Path, n: int = 1) -> None:
    while p.poll() is None and not ((out / "trials").is_dir() and len(list((out / "trials").glob("*.parquet"))) >= n):
        time.sleep(0.005)


def faults(work: Path, quick: bool, live_only: bool = False) -> list[dict[str, Any]]:
    scn = work / "campaign.yaml"
    scn.write_text(SCENARIO)
    ref = work / "reference"
    shutil.rmtree(ref, ignore_errors=True)
    workers = "1" if quick else "2"  # one worker: no pool to start, for the seconds of the quick form
    r = tdsim("run", scn, "--out", ref, "--workers", workers, "--no-progress")
    if r.returncode != 0:
        raise SystemExit(f"the reference run failed: {r.stderr}")
    want = digest(ref, TABLES)
    rows: list[dict[str, Any]] = []

    def judge(name: str, out: Path, reported: bool, did: str, silent_load: bool = False) -> None:
        r = tdsim("run", scn, "--out", out, "--workers", workers, "--no-progress")
        reported = reported or "re-running" in r.stderr or "rebuil" in r.stderr or r.returncode != 0
        final = tdsim("verify", out)
        same = digest(out, TABLES) == want if r.returncode == 0 else False
        ok = r.returncode == 0 and final.returncode == 0 and same
        first = r.stderr.strip().splitlines()[0] if r.stderr.strip() else "(nothing on stderr)"
        if "Traceback" in r.stderr or "Traceback" in final.stderr:
            outcome = "traceback"
        elif not ok:
            outcome = "lost"
        elif silent_load or (not reported and name != "leave a stale temporary file"):
            outcome = "silent-wrong"
        else:
            outcome = "clear"
        rows.append({"outcome": outcome, "why": name, "note": f"{did}; rerun: {first[:110]}"})

    chosen = {k: v for k, v in file_faults().items() if (not quick or k in QUICK_FAULTS) and not live_only}
    for i, (name, inject) in enumerate(chosen.items()):
        out = work / f"f{i:02d}"
        shutil.rmtree(out, ignore_errors=True)
        shutil.copytree(ref, out)
        inject(out)
        v = tdsim("verify", out)
        problems = [x for x in v.stdout.splitlines() if x.startswith("problem:")]
        loaded = load_rows(out, "trials")[0]
        # a load is right when it refuses, or returns exactly the reference table
        silent_load = "error" not in loaded and {k: loaded.get(k) for k in ("rows", "hash")} != want["trials"]
        did = (f"verify exit {v.returncode}, {len(problems)} problem(s); load: "
               f"{loaded.get('error') or 'returned the table'}{' OTHER DATA' if silent_load else ''}")  # fmt: skip
        judge(name, out, v.returncode != 0 or bool(problems) or "error" in loaded, did, silent_load)
    if quick:
        return rows

    for sig in () if live_only else (signal.SIGKILL, signal.SIGTERM):
        out = work / f"kill-{sig.name}"
        shutil.rmtree(out, ignore_errors=True)
        p = subprocess.Popen([*TDSIM, "run", str(scn), "--out", str(out), "--workers", "2", "--no-progress"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)  # fmt: skip
        _wait_for_files(p, out)
        os.kill(p.pid, sig)
        _, err = p.communicate()
        judge(f"{sig.name} the driver mid-run", out, True, f"exit {p.returncode}: {err.strip()[-60:]!r}")

    if not live_only:
        out = work / "other-scenario"
        shutil.rmtree(out, ignore_errors=True)
        shutil.copytree(ref, out)
        other = work / "other.yaml"
        other.write_text(OTHER)
        r = tdsim("run", other, "--out", out, "--workers", "1", "--no-progress")
        names = "arrivals.period" in r.stderr
        rows.append({"outcome": "clear" if r.returncode != 0 and digest(out, TABLES) == want else "lost",
                     "why": "run another scenario into the folder",
                     "note": f"exit {r.returncode}, names the setting: {names}: {r.stderr.strip()[:120]}"})  # fmt: skip

    slow = work / "slow.yaml"
    slow.write_text(SLOW)
    slow_ref = work / "slow-reference"
    shutil.rmtree(slow_ref, ignore_errors=True)
    assert tdsim("run", slow, "--out", slow_ref, "--workers", "2", "--no-progress").returncode == 0
    slow_want = digest(slow_ref, SLOW_TABLES)
    for deleted in (False, True):
        out = work / f"second-writer{'-lock-deleted' if deleted else ''}"
        shutil.rmtree(out, ignore_errors=True)
        p = subprocess.Popen([*TDSIM, "run", str(slow), "--out", str(out), "--workers", "1", "--no-progress"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)  # fmt: skip
        _wait_for_files(p, out)
        if deleted:
            (out / "_tdsim.lock").unlink(missing_ok=True)
        first_alive = p.poll() is None  # when the second starts: it must then be refused
        second = tdsim("run", slow, "--out", out, "--workers", "1", "--no-progress", "--overwrite")
        p.communicate()
        v = tdsim("verify", out)
        ok = p.returncode == 0 and v.returncode == 0 and digest(out, SLOW_TABLES) == slow_want
        err = second.stderr.strip().splitlines()[-1] if second.stderr.strip() else ""
        rows.append({
            "outcome": "lost" if not ok else "silent-wrong" if second.returncode == 0 and first_alive else "clear",
            "why": f"a second run with --overwrite while one writes{' (lock file deleted)' if deleted else ''}",
            "note": f"first still writing: {first_alive}; second exit {second.returncode}: {err[:100]}",
        })  # fmt: skip

    # loads while a run writes: each must return the whole table, or say that it is partial
    out = work / "live-loads"
    shutil.rmtree(out, ignore_errors=True)
    p = subprocess.Popen([*TDSIM, "run", str(slow), "--out", str(out), "--workers", "1", "--no-progress"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)  # fmt: skip
    _wait_for_files(p, out)
    live = load_rows(out, "trials", 12)
    p.communicate()
    counts: Counter[str] = Counter()
    for x in live:
        if "error" in x:
            counts["said partial" if "partial" in x["message"] else f"misleading error ({x['message'][:60]})"] += 1
        elif {k: x[k] for k in ("rows", "hash")} == slow_want["trials"]:
            counts["whole table"] += 1
        elif x["warned"] or x["partial"]:
            counts["partial, said so"] += 1
        else:
            counts["partial, silently"] += 1
    bad = sum(v for k, v in counts.items() if k.startswith(("misleading", "partial, silently")))
    rows.append({"outcome": "silent-wrong" if bad else "clear", "why": f"{len(live)} loads while a run writes",
                 "note": ", ".join(f"{v} {k}" for k, v in counts.items())})  # fmt: skip
    return rows


# --------------------------------------------------------------------------------------


def table(groups: dict[str, list[dict[str, Any]]]) -> str:
    head = f"{'':<18}{'tried':>7}" + "".join(f"{o:>14}" for o in OUTCOMES)
    lines = [head]
    for name, rows in groups.items():
        c = Counter(r["outcome"] for r in rows)
        lines.append(f"{name:<18}{len(rows):>7}" + "".join(f"{c.get(o, 0):>14}" for o in OUTCOMES))
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="seconds' worth: 30 files, the misuses, one fault")
    ap.add_argument("--files", type=int, help="fuzzed scenario files (default 1200; quick 30)")
    ap.add_argument("--seed", type=int, default=2026, help="the fuzzer's seed")
    ap.add_argument("--no-faults", action="store_true", help="skip the injected faults")
    ap.add_argument("--live-only", action="store_true", help="only the faults against a live run (and no files)")
    ap.add_argument("--keep", type=Path, help="work folder to keep (default: a temporary one)")
    ap.add_argument("--details", action="store_true", help="print every case that was not clear")
    args = ap.parse_args(argv)
    n_files = args.files if args.files is not None else 30 if args.quick else 1200
    work = args.keep or Path(tempfile.mkdtemp(prefix="tdsim-campaign-"))
    work.mkdir(parents=True, exist_ok=True)
    (work / "files").mkdir(exist_ok=True)
    t0 = time.perf_counter()
    groups: dict[str, list[dict[str, Any]]] = {}
    if not args.live_only:
        fuzz = fuzz_cases(n_files, args.seed, work / "files", run_every=20 if args.quick else 6, heavy=not args.quick)
        played = play([*fuzz, *env_cases()], work)
        groups = {"scenario files": played[: len(fuzz)], "env misuses": played[len(fuzz) :]}
    if not args.no_faults:
        groups["injected faults"] = faults(work, args.quick, args.live_only)
    print(table(groups))
    for r in groups.get("injected faults", []):
        if r["why"].endswith(("while a run writes", "(lock file deleted)")):
            print(f"  {r['why']}: {r['outcome']}: {r['note'][:200]}")
    bad = [(g, r) for g, rows in groups.items() for r in rows if r["outcome"] != "clear"]
    print(f"\n{len(bad)} case(s) not clear; {time.perf_counter() - t0:.0f} s; work folder {work}")
    for g, r in bad if args.details or len(bad) <= 40 else bad[:40]:
        print(f"  [{g}] {r['outcome']}: {r['why'][:90]}: {r['note'][:200]}")
    if not args.keep:
        shutil.rmtree(work, ignore_errors=True)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
