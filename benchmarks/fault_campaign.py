"""Fault campaign: inject faults into one results folder and report, for each, what
tdsim did and whether anything was lost or silently wrong.

Run: ``python benchmarks/fault_campaign.py [--keep DIR]``. One reference run is made; each fault
is injected into a fresh copy of it (the run-level faults into a fresh run), then ``tdsim verify``
and a rerun of ``tdsim run`` are called through the command line, and every table is compared
with the reference. A fault counts as handled when the damage was reported (verify problem,
refused run, or a "re-running" message) and the final tables equal the reference; "lost" means a
table differs after the rerun, "silent" means the damage was not reported. Exit 1 if any fault
was lost or silent.
"""

from __future__ import annotations

import argparse
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import pandas as pd

TDSIM = [sys.executable, "-m", "tdsim"]
SCENARIO = """\
name: campaign
arrivals: {process: periodic, period: [2, 3]}
defender: {strategy: [earliest_breach, nearest_agent]}
run: {horizon: 120, trials: 6, seed: 11, chunk: 2}
record: [trials, intruders, defender_path, events]
"""
TABLES = ("trials", "intruders", "defender_path", "events")
SLOW = """\
name: campaign-slow
arrivals: {process: periodic, period: 1}
defender: {strategy: earliest_breach}
run: {horizon: 400, trials: 24, seed: 3, chunk: 1}
record: [trials]
"""
SLOW_TABLES = ("trials",)


def tdsim(*args: str | Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([*TDSIM, *map(str, args)], capture_output=True, text=True, timeout=600, check=False)


def tables(out: Path, names: tuple[str, ...] = TABLES) -> dict[str, pd.DataFrame]:
    res = {}
    for t in names:
        df = pd.read_parquet(out / t).drop(columns=["wall_seconds"], errors="ignore")
        res[t] = df.sort_values(list(df.columns), kind="stable").reset_index(drop=True)
    return res


def same(a: dict[str, pd.DataFrame], b: dict[str, pd.DataFrame]) -> bool:
    return a.keys() == b.keys() and all(a[t].equals(b[t]) for t in a)


def nth(out: Path, table: str, i: int = 1) -> Path:
    return sorted((out / table).glob("*.parquet"))[i]


def truncate(p: Path) -> None:
    p.write_bytes(p.read_bytes()[: p.stat().st_size // 2])


def flip(p: Path) -> None:
    b = bytearray(p.read_bytes())
    b[len(b) // 3] ^= 0x10
    p.write_bytes(bytes(b))


def file_faults() -> dict[str, Callable[[Path], None]]:
    faults: dict[str, Callable[[Path], None]] = {}
    for t in TABLES:
        faults[f"truncate a {t} chunk"] = lambda out, t=t: truncate(nth(out, t))
        faults[f"delete a {t} chunk"] = lambda out, t=t: nth(out, t).unlink()
        faults[f"flip a bit in a {t} chunk"] = lambda out, t=t: flip(nth(out, t, 2))
    faults["empty a trials chunk (0 bytes)"] = lambda out: nth(out, "trials", 3).write_bytes(b"")
    faults["swap two intruders chunks"] = lambda out: _swap(nth(out, "intruders", 0), nth(out, "intruders", 1))
    faults["delete a chunk record"] = lambda out: sorted((out / "_tdsim_chunks").glob("*.json"))[0].unlink()
    faults["garble a chunk record"] = lambda out: sorted((out / "_tdsim_chunks").glob("*.json"))[1].write_text("{")
    faults["delete a whole table folder"] = lambda out: shutil.rmtree(out / "events")
    faults["leave a stale temporary file"] = lambda out: (out / "trials" / ".x.parquet.1.tmp").write_text("half")
    faults["append garbage to a defender_path chunk"] = lambda out: _append(nth(out, "defender_path", 4))
    return faults


def _swap(a: Path, b: Path) -> None:
    tmp = a.with_name("swap.tmp")
    a.rename(tmp)
    b.rename(a)
    tmp.rename(b)


def _append(p: Path) -> None:
    with p.open("ab") as f:
        f.write(b"garbage")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--keep", type=Path, help="work folder to keep (default: a temporary one)")
    args = ap.parse_args()
    work = args.keep or Path(tempfile.mkdtemp(prefix="tdsim-faults-"))
    work.mkdir(parents=True, exist_ok=True)
    scn = work / "campaign.yaml"
    scn.write_text(SCENARIO)
    ref = work / "reference"
    shutil.rmtree(ref, ignore_errors=True)
    r = tdsim("run", scn, "--out", ref, "--workers", "2", "--no-progress")
    assert r.returncode == 0, r.stderr
    want = tables(ref)
    rows: list[tuple[str, str, str]] = []

    def judge(name: str, out: Path, reported: bool, did: str) -> None:
        r = tdsim("run", scn, "--out", out, "--workers", "2", "--no-progress")
        reported = reported or "re-running" in r.stderr or r.returncode != 0
        final = tdsim("verify", out)
        ok = r.returncode == 0 and final.returncode == 0 and same(tables(out), want)
        first = r.stderr.strip().splitlines()[0] if r.stderr.strip() else r.stdout.splitlines()[1]
        verdict = "nothing lost" if ok else "LOST"
        if not reported and name != "leave a stale temporary file":
            verdict += ", SILENT"
        rows.append((name, f"{did}; rerun: {first[:110]}", verdict))

    for i, (name, inject) in enumerate(file_faults().items()):
        out = work / f"f{i:02d}"
        shutil.rmtree(out, ignore_errors=True)
        shutil.copytree(ref, out)
        inject(out)
        v = tdsim("verify", out)
        problems = [x for x in v.stdout.splitlines() if x.startswith("problem:")]
        did = f"verify exit {v.returncode}, {len(problems)} problem(s)"
        judge(name, out, v.returncode != 0 or bool(problems), did)

    # run-level faults
    for sig in (signal.SIGKILL, signal.SIGTERM):
        out = work / f"kill-{sig.name}"
        shutil.rmtree(out, ignore_errors=True)
        p = subprocess.Popen([*TDSIM, "run", str(scn), "--out", str(out), "--workers", "2", "--no-progress"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)  # fmt: skip
        while p.poll() is None and not ((out / "trials").is_dir() and any((out / "trials").glob("*.parquet"))):
            time.sleep(0.005)
        os.kill(p.pid, sig)
        _, err = p.communicate()
        judge(f"{sig.name} the driver mid-run", out, True, f"exit {p.returncode}: {err.strip()[-60:]!r}")
    # a second writer needs a first run that is still writing when the second starts
    slow = work / "slow.yaml"
    slow.write_text(SLOW)
    slow_ref = work / "slow-reference"
    shutil.rmtree(slow_ref, ignore_errors=True)
    assert tdsim("run", slow, "--out", slow_ref, "--workers", "2", "--no-progress").returncode == 0
    out = work / "second-writer"
    shutil.rmtree(out, ignore_errors=True)
    p = subprocess.Popen([*TDSIM, "run", str(slow), "--out", str(out), "--workers", "1", "--no-progress"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)  # fmt: skip
    while p.poll() is None and not ((out / "trials").is_dir() and any((out / "trials").glob("*.parquet"))):
        time.sleep(0.005)
    second = tdsim("run", slow, "--out", out, "--workers", "1", "--no-progress", "--overwrite")
    first_alive = p.poll() is None
    p.communicate()
    v = tdsim("verify", out)
    ok = p.returncode == 0 and v.returncode == 0 and same(tables(out, SLOW_TABLES), tables(slow_ref, SLOW_TABLES))
    err = second.stderr.strip().splitlines()[-1] if second.stderr.strip() else ""
    rows.append((
        "a second run with --overwrite while one writes",
        f"first run still writing: {first_alive}; second run exit {second.returncode}: {err[:100]}",
        ("nothing lost" if ok else "LOST") + ("" if second.returncode != 0 or not first_alive else ", SILENT"),
    ))  # fmt: skip

    width = max(len(n) for n, _, _ in rows)
    bad = 0
    for name, did, verdict in rows:
        bad += verdict != "nothing lost"
        print(f"{name:<{width}}  {verdict:<20}  {did}")
    print(f"\n{len(rows)} faults injected; {len(rows) - bad} handled with nothing lost and nothing silently wrong")
    if not args.keep:
        shutil.rmtree(work, ignore_errors=True)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
