"""The benchmark harness: ``python -m benchmarks`` lists the benchmarks, ``python -m benchmarks NAME
[ARGS...]`` runs one (its own options after the name), ``python -m benchmarks all`` runs the set of
``make bench`` one after the other.

Each benchmark runs in a fresh Python process with this checkout first on ``PYTHONPATH`` (so it
measures this checkout's tdsim, whatever is installed) and prints its own figures: ratios against a
baseline measured in the same run. The exit code is the first failing benchmark's, 0 if all passed.
"""

from __future__ import annotations

import ast
import os
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent

BENCHMARKS: dict[str, str] = {
    "solver": "bench_solver.py",
    "medians": "solve_medians.py",
    "kernels": "bench_kernels.py",
    "profile": "profile_engine.py",
    "engine": "bench_engine.py",
    "replay": "bench_replay.py",
    "envs": "bench_envs.py",
    "against": "bench_against.py",
    "teams": "bench_teams.py",
    "verify": "bench_verify.py",
    "clairvoyant": "bench_clairvoyant.py",
    "dominance": "bench_dominance.py",
}
"""name -> file in benchmarks/ (the helpers profile_categories.py and solve_table.py are not benchmarks)"""

ALL = ["solver", "medians", "kernels", "profile", "engine", "replay", "envs", "against"]
"""``make bench``: every benchmark of the single-defender engine, in this order"""


def summary(name: str) -> str:
    """The first sentence of the benchmark's docstring (read from the file, not imported)."""
    doc = ast.get_docstring(ast.parse((HERE / BENCHMARKS[name]).read_text())) or ""
    paragraph = " ".join(doc.strip().split("\n\n")[0].split())
    return paragraph.split(". ")[0].rstrip(".")


def listing() -> str:
    width = max(map(len, BENCHMARKS))
    lines = [f"  {name:<{width}}  {summary(name)}" for name in BENCHMARKS]
    return (
        "usage: python -m benchmarks NAME [ARGS...] | all\n\nbenchmarks:\n"
        + "\n".join(lines)
        + f"\n\nall: {' '.join(ALL)}\n"
    )


def run(name: str, args: list[str]) -> int:
    """Run one benchmark in a fresh process; returns its exit code."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(REPO), *filter(None, [os.environ.get("PYTHONPATH")])])}
    print(f"== {name}: {BENCHMARKS[name]} {' '.join(args)}".rstrip(), flush=True)
    t0 = time.perf_counter()
    code = subprocess.run([sys.executable, str(HERE / BENCHMARKS[name]), *args], env=env, cwd=REPO).returncode
    print(f"== {name}: exit {code}, {time.perf_counter() - t0:.1f} s\n", flush=True)
    return code


def main(argv: list[str]) -> int:
    if not argv or argv[0] in ("-h", "--help", "list"):
        print(listing(), end="")
        return 0
    name, args = argv[0], argv[1:]
    if name == "all":
        if args:
            print("error: `all` takes no options (run a benchmark by name to pass options)", file=sys.stderr)
            return 2
        codes = [run(n, []) for n in ALL]
        return next((c for c in codes if c != 0), 0)
    if name not in BENCHMARKS:
        print(f"error: benchmark {name!r}: unknown; benchmarks: {', '.join(BENCHMARKS)}, or all", file=sys.stderr)
        return 2
    return run(name, args)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
