"""What makes a results folder trustworthy: chunk records, the folder lock, code fingerprints.

* Every task's files are listed, with their sha256, byte size and row count, in a chunk
  record ``OUT/_tdsim_chunks/<task>.json`` written atomically after the files themselves.
  A task is complete when its record exists and every file it lists exists with that size
  and hash (`check_record`); anything else (missing, truncated, flipped bits, a record that
  does not parse) means the task is re-run.
* One writer per folder: `FolderLock` holds an exclusive ``fcntl.flock`` on ``OUT/_tdsim.lock``
  for the run. The kernel releases it when the holder dies, so a dead run never blocks the
  next one; the file holds the holder's pid for the message a second run prints.
* `code_fingerprint`: sha256 of tdsim's own source files and of each plug-in strategy's
  module, recorded in the manifest so that a resume can notice that the code changed.

Names starting with ``_`` or ``.`` are ignored by Parquet dataset readers, so none of these
files is ever read as data.
"""

from __future__ import annotations

import errno
import fcntl
import hashlib
import json
import os
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

MANIFEST = "_tdsim_run.json"
LOCK = "_tdsim.lock"
CHUNKS = "_tdsim_chunks"
FORMAT = 2
"""Manifest format: 1 = no chunk records (older tdsim versions), 2 = chunk records."""

_HASH_BLOCK = 1 << 20


class IntegrityError(RuntimeError):
    """A results folder's files disagree with what its manifest and chunk records say."""


class FolderBusy(RuntimeError):
    """Another live process holds the folder's lock."""


def sha256_file(path: Path) -> str:
    h = hashlib.sha256()
    with path.open("rb") as f:
        while block := f.read(_HASH_BLOCK):
            h.update(block)
    return h.hexdigest()


def write_text_atomic(path: Path, text: str) -> None:
    """Write a small text file so that it exists complete or not at all."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        tmp.write_text(text)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)  # a failed write leaves the old file, and no temporary beside it
        raise


def file_entry(out: Path, path: Path, rows: int) -> dict[str, Any]:
    """A chunk record's entry for one file (path relative to ``out``)."""
    rel = path.relative_to(out).as_posix()
    return {"path": rel, "sha256": sha256_file(path), "bytes": path.stat().st_size, "rows": rows}


def record_path(out: Path, stem: str) -> Path:
    return out / CHUNKS / f"{stem}.json"


def write_record(out: Path, stem: str, files: Mapping[str, Mapping[str, Any]]) -> None:
    """Write a task's chunk record (call after every file it lists is in place)."""
    write_text_atomic(record_path(out, stem), json.dumps({"task": stem, "files": dict(files)}, sort_keys=True))


def read_record(out: Path, stem: str) -> dict[str, Any] | None:
    """A task's chunk record, or None when it is missing or does not parse."""
    p = record_path(out, stem)
    try:
        rec = json.loads(p.read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(rec, dict) or rec.get("task") != stem or not isinstance(rec.get("files"), dict):
        return None
    return rec


def check_record(out: Path, rec: Mapping[str, Any], tables: Iterable[str], *, hashes: bool = True) -> list[str]:
    """Problems with one task's files (empty: the task is complete and intact).

    ``tables`` are the tables the run records; each must be in the record. With ``hashes``
    every file is read and hashed, otherwise only sizes are compared.
    """
    problems = []
    files: Mapping[str, Any] = rec["files"]
    for t in tables:
        entry = files.get(t)
        if not isinstance(entry, dict):
            problems.append(f"{rec['task']}: no {t} file recorded")
            continue
        p = out / str(entry.get("path", ""))
        if not p.is_file():
            problems.append(f"{entry.get('path')}: missing")
        elif p.stat().st_size != entry.get("bytes"):
            problems.append(f"{entry['path']}: {p.stat().st_size} bytes, recorded {entry.get('bytes')} (truncated?)")
        elif hashes and sha256_file(p) != entry.get("sha256"):
            problems.append(f"{entry['path']}: content does not match its recorded sha256 (corrupted)")
    return problems


# --------------------------------------------------------------------------------------
# one writer per folder
# --------------------------------------------------------------------------------------


@dataclass
class FolderLock:
    """Exclusive lock on ``folder/_tdsim.lock`` (context manager); raises FolderBusy naming the holder."""

    folder: Path
    _file: IO[str] | None = field(default=None, init=False, repr=False)

    def acquire(self) -> None:
        path = self.folder / LOCK
        f = path.open("a+")
        try:
            fcntl.flock(f.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            f.seek(0)
            holder = f.read().strip() or "unknown"
            f.close()
            if exc.errno in (errno.EAGAIN, errno.EACCES, errno.EWOULDBLOCK):
                raise FolderBusy(
                    f"output folder {str(self.folder)!r} is in use by another tdsim run (pid {holder}); "
                    "wait for it to finish, or use another --out"
                ) from None
            raise
        # the lock is ours: a previous holder is dead (the kernel released its lock), so take over
        f.seek(0)
        f.truncate()
        f.write(f"{os.getpid()}\n")
        f.flush()
        self._file = f

    def release(self) -> None:
        if self._file is not None:
            fcntl.flock(self._file.fileno(), fcntl.LOCK_UN)
            self._file.close()
            self._file = None

    def __enter__(self) -> FolderLock:
        self.acquire()
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()


def lock_holder(folder: Path) -> str | None:
    """The pid in the folder's lock file if a live process holds the lock, else None."""
    path = folder / LOCK
    if not path.is_file():
        return None
    with path.open("r") as f:
        try:
            fcntl.flock(f.fileno(), fcntl.LOCK_SH | fcntl.LOCK_NB)
        except OSError:
            return f.read().strip() or "unknown"
        fcntl.flock(f.fileno(), fcntl.LOCK_UN)
    return None


# --------------------------------------------------------------------------------------
# code fingerprints
# --------------------------------------------------------------------------------------


def tdsim_source_fingerprint() -> str:
    """sha256 over tdsim's own .py files (relative path and bytes, in sorted order)."""
    root = Path(__file__).resolve().parents[1]
    h = hashlib.sha256()
    for p in sorted(root.rglob("*.py")):
        h.update(p.relative_to(root).as_posix().encode() + b"\0")
        h.update(p.read_bytes() + b"\0")
    return h.hexdigest()


def code_fingerprint(version: str, plugins: Iterable[str]) -> dict[str, Any]:
    """What the manifest records about the code: tdsim's version and source, each plug-in's source."""
    from tdsim.strategies.registry import plugin_fingerprint

    return {
        "tdsim": version,
        "tdsim_source": tdsim_source_fingerprint(),
        "plugins": {name: plugin_fingerprint(name) for name in sorted(set(plugins))},
    }


def code_changes(have: Mapping[str, Any] | None, want: Mapping[str, Any]) -> list[str]:
    """What differs between the code that wrote a folder and this code (empty: the same)."""
    if not have:
        return ["the folder does not record which code wrote it"]
    out = []
    if have.get("tdsim") != want["tdsim"]:
        out.append(f"tdsim version {have.get('tdsim')} -> {want['tdsim']}")
    elif have.get("tdsim_source") != want["tdsim_source"]:
        out.append(f"tdsim source files changed (version {want['tdsim']} both times)")
    old = have.get("plugins") or {}
    for name, fp in want["plugins"].items():
        if name in old and old[name] != fp:
            out.append(f"plug-in strategy {name} changed (its module's source differs)")
    return out


# --------------------------------------------------------------------------------------
# checking a folder without running anything
# --------------------------------------------------------------------------------------


@dataclass
class Verification:
    """What `verify_folder` found: problems make the folder untrustworthy; incomplete tasks
    are work a resume will do."""

    folder: Path
    tasks: int = 0
    complete: int = 0
    incomplete: list[str] = field(default_factory=list)
    problems: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    bytes_hashed: int = 0

    @property
    def ok(self) -> bool:
        return not self.problems


def read_manifest(folder: Path) -> dict[str, Any]:
    """The folder's manifest; IntegrityError when it is missing, unreadable or too old to check."""
    path = folder / MANIFEST
    if not path.is_file():
        raise IntegrityError(f"{str(folder)!r} is not a tdsim results folder (no {MANIFEST})")
    try:
        man = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise IntegrityError(f"{path}: the manifest cannot be read ({exc})") from None
    if not isinstance(man, dict) or not isinstance(man.get("tasks"), list) or man.get("format") != FORMAT:
        raise IntegrityError(
            f"{path}: written by tdsim {man.get('tdsim') if isinstance(man, dict) else '?'} without chunk "
            "hashes (manifest format 1), so its files cannot be checked"
        )
    return man


def _table_files(folder: Path, table: str) -> list[str]:
    d = folder / table
    if not d.is_dir():
        return []
    return sorted(f"{table}/{p.name}" for p in d.iterdir() if not p.name.startswith((".", "_")))


def verify_folder(folder: Path, *, hashes: bool = True, tables: Iterable[str] | None = None) -> Verification:
    """Check every chunk record of a results folder against the files (nothing is run or written).

    Problems: a file missing, of another size or hash than recorded, a record that does not
    parse, a visible file in a table folder that no record lists. ``tables`` limits the check
    to those tables (default: every table the manifest says the run records).
    """
    folder = Path(folder)
    man = read_manifest(folder)
    recorded = list(man.get("tables", []))
    check = [t for t in (tables if tables is not None else recorded) if t in recorded]
    res = Verification(folder, tasks=len(man["tasks"]))
    listed: set[str] = set()
    for stem in man["tasks"]:
        rec = read_record(folder, str(stem))
        if rec is None:
            if record_path(folder, str(stem)).exists():
                res.problems.append(f"{CHUNKS}/{stem}.json: chunk record does not parse")
            else:
                res.incomplete.append(str(stem))
            continue
        for t in check:
            entry = rec["files"].get(t)
            if isinstance(entry, dict):
                listed.add(str(entry.get("path")))
                p = folder / str(entry.get("path"))
                if hashes and p.is_file():
                    res.bytes_hashed += p.stat().st_size
        problems = check_record(folder, rec, check, hashes=hashes)
        res.problems.extend(problems)
        if not problems:
            res.complete += 1
    for t in check:  # only recorded tables: other folders (figures/, a user's) are not tdsim's
        for name in _table_files(folder, t):
            if name not in listed:
                stem = Path(name).stem
                why = "an interrupted task? rerun to resume" if stem in res.incomplete else "not written by this run"
                res.problems.append(f"{name}: not listed in any chunk record ({why})")
    holder = lock_holder(folder)
    if holder:
        res.notes.append(f"a tdsim run (pid {holder}) is writing this folder now")
    return res


def checked_files(folder: Path, table: str) -> list[Path] | None:
    """The files of ``table`` once they agree with the folder's chunk records (hashes included);
    None for a folder without a format-2 manifest (nothing to check against).

    Raises IntegrityError naming every file that disagrees.
    """
    if not (folder / MANIFEST).is_file():
        return None
    try:
        man = read_manifest(folder)
    except IntegrityError:
        if (folder / MANIFEST).is_file() and '"format"' not in (folder / MANIFEST).read_text():
            return None  # a folder of tdsim before chunk records: readable, not checkable
        raise
    if table not in man.get("tables", []):
        return []
    res = verify_folder(folder, tables=[table])
    if res.problems:
        raise IntegrityError(
            f"results folder {str(folder)!r}: the {table} table disagrees with its manifest:\n  "
            + "\n  ".join(res.problems)
            + "\nrerun the same `tdsim run` to repair it (or `tdsim verify` for the whole folder)"
        )
    return [folder / p for p in sorted(_table_files(folder, table))]
