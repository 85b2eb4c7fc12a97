"""How long chunk verification takes on a big folder: 100 chunks of 200 000 intruder rows (20 M
rows), as `tdsim verify` and a resume check them (every file read and hashed).

Run: ``python benchmarks/bench_verify.py [--chunks 100] [--rows 200000]``.
"""

from __future__ import annotations

import argparse
import json
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np

from tdsim import __version__
from tdsim.io import integrity
from tdsim.io.records import to_arrow, write_atomic


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--chunks", type=int, default=100)
    ap.add_argument("--rows", type=int, default=200_000)
    args = ap.parse_args()
    out = Path(tempfile.mkdtemp(prefix="tdsim-verify-"))
    rng = np.random.default_rng(1)
    stems = []
    for i in range(args.chunks):
        stem = f"{i:012x}-t0000000-0000001"
        n = args.rows
        cols = {
            "cell": ["c"] * n,
            "trial": np.arange(n) // 100,
            "intruder": np.arange(n) % 100,
            "t_arrival": rng.random(n),
            "theta_arrival": rng.random(n),
            "outcome": ["captured"] * n,
            "t_end": rng.random(n),
            "x_end": rng.random(n),
            "y_end": rng.random(n),
        }
        entries = {}
        for t, c in (("intruders", cols), ("trials", {"cell": ["c"], "trial": [0]})):
            tab = to_arrow(t, c)
            p = out / t / f"{stem}.parquet"
            write_atomic(tab, p)
            entries[t] = integrity.file_entry(out, p, tab.num_rows)
        integrity.write_record(out, stem, entries)
        stems.append(stem)
    man = {"format": integrity.FORMAT, "tdsim": __version__, "tables": ["trials", "intruders"], "tasks": stems}
    (out / integrity.MANIFEST).write_text(json.dumps(man))
    size = sum(p.stat().st_size for p in out.rglob("*.parquet"))
    for label, hashes in (("sizes only", False), ("sha256 of every file", True)):
        t0 = time.perf_counter()
        res = integrity.verify_folder(out, hashes=hashes)
        dt = time.perf_counter() - t0
        assert res.ok and res.complete == args.chunks
        print(f"verify, {label}: {args.chunks} chunks, {args.chunks * args.rows / 1e6:.0f} M rows, "
              f"{size / 1e6:.0f} MB: {dt:.2f} s")  # fmt: skip
    shutil.rmtree(out)


if __name__ == "__main__":
    main()
