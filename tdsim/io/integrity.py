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
import re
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
    """A task's chunk record, or None when it is missing, does not parse or is malformed
    (`record_shape_problem`: a field of the wrong type is damage, never a crash)."""
    p = record_path(out, stem)
    try:
        rec = json.loads(p.read_text())
    except (OSError, ValueError):
        return None
    if record_shape_problem(rec, stem) is not None:
        return None
    return rec


_ENTRY_TYPES = {"path": str, "sha256": str, "bytes": int, "rows": int}


def record_shape_problem(rec: Any, stem: str) -> str | None:
    """What is malformed in a parsed chunk record (None: every field has its type)."""
    if not isinstance(rec, dict):
        return f"a JSON {type(rec).__name__}, not an object"
    if rec.get("task") != stem:
        return f"names task {rec.get('task')!r}, not {stem!r}"
    files = rec.get("files")
    if not isinstance(files, dict):
        return f"'files' is {type(files).__name__}, not an object"
    for table, entry in files.items():
        if not isinstance(entry, dict):
            return f"files.{table} is {type(entry).__name__}, not an object"
        for key, kind in _ENTRY_TYPES.items():
            value = entry.get(key)
            if not isinstance(value, kind) or isinstance(value, bool):
                return f"files.{table}.{key} is {value!r}, not a{'n' if kind is int else ''} {kind.__name__}"
    return None


def record_problem(out: Path, stem: str) -> str | None:
    """Why a task's record that exists cannot be used (None: it reads and has its shape)."""
    p = record_path(out, stem)
    try:
        rec = json.loads(p.read_text())
    except (OSError, ValueError):
        return f"{CHUNKS}/{stem}.json: chunk record does not parse"
    why = record_shape_problem(rec, stem)
    return None if why is None else f"{CHUNKS}/{stem}.json: chunk record is malformed ({why})"


_STEM = re.compile(r"^(?P<cell>[0-9a-f]{12})-t(?P<start>\d{7})-(?P<stop>\d{7})$")


def stem_range(stem: str) -> tuple[str, int, int] | None:
    """(cell key, first trial, stop) of a task's name, None for another name."""
    m = _STEM.match(stem)
    return None if m is None else (m["cell"], int(m["start"]), int(m["stop"]))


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
        elif hashes and (footer := _footer_problem(p, entry.get("rows"), stem_range(p.stem))):
            problems.append(f"{entry['path']}: {footer}")
    trials = files.get("trials")
    span = stem_range(str(rec["task"]))
    if isinstance(trials, dict) and span is not None and trials.get("rows") != span[2] - span[1]:
        n = span[2] - span[1]
        problems.append(f"{CHUNKS}/{rec['task']}.json: {trials.get('rows')!r} trials rows recorded, the task has {n}")
    return problems


def _footer_problem(path: Path, rows: Any, span: tuple[str, int, int] | None) -> str | None:
    """What a Parquet file's footer contradicts: its recorded row count, or the cell and trial
    range its name says (from the column statistics: no data is read)."""
    import pyarrow.parquet as pq

    try:
        meta = pq.read_metadata(path)
    except Exception:
        return "its Parquet footer cannot be read"
    if meta.num_rows != rows:
        return f"{meta.num_rows} rows, its chunk record says {rows!r}"
    if span is None or meta.num_rows == 0:
        return None
    names = [meta.schema.column(i).name for i in range(meta.num_columns)]
    key, start, stop = span
    for g in range(meta.num_row_groups):
        group = meta.row_group(g)
        for name, ok in (("cell", lambda lo, hi: lo == hi == key), ("trial", lambda lo, hi: start <= lo <= hi < stop)):
            if name not in names:
                continue
            stats = group.column(names.index(name)).statistics
            if stats is not None and stats.has_min_max and not ok(stats.min, stats.max):
                return (
                    f"holds {name} {stats.min!r}..{stats.max!r}, its name says cell {key} trials {start}..{stop - 1} "
                    "(a file copied over another?)"
                )
    return None


# --------------------------------------------------------------------------------------
# one writer per folder
# --------------------------------------------------------------------------------------


@dataclass
class FolderLock:
    """Exclusive lock on the folder itself and on ``folder/_tdsim.lock`` (context manager);
    raises FolderBusy naming the holder.

    The lock that counts is the one on the folder's own directory entry: deleting the lock file
    under a live run does not let a second writer in. The file holds the holder's pid for the
    message a second run prints."""

    folder: Path
    _file: IO[str] | None = field(default=None, init=False, repr=False)
    _dir: int | None = field(default=None, init=False, repr=False)

    def _busy(self) -> FolderBusy:
        return FolderBusy(
            f"output folder {str(self.folder)!r} is in use by another tdsim run (pid {_holder_pid(self.folder)}); "
            "wait for it to finish, or use another --out"
        )

    def acquire(self) -> None:
        fd = os.open(self.folder, os.O_RDONLY)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            os.close(fd)
            if exc.errno in (errno.EAGAIN, errno.EACCES, errno.EWOULDBLOCK):
                raise self._busy() from None
            raise
        path = self.folder / LOCK
        try:
            f = path.open("a+")
            fcntl.flock(f.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            os.close(fd)
            if exc.errno in (errno.EAGAIN, errno.EACCES, errno.EWOULDBLOCK):
                f.close()
                raise self._busy() from None  # an older tdsim, which locks only the file, is writing
            raise
        # the lock is ours: a previous holder is dead (the kernel released its lock), so take over
        f.seek(0)
        f.truncate()
        f.write(f"{os.getpid()}\n")
        f.flush()
        self._file, self._dir = f, fd

    def release(self) -> None:
        if self._file is not None:
            fcntl.flock(self._file.fileno(), fcntl.LOCK_UN)
            self._file.close()
            self._file = None
        if self._dir is not None:
            fcntl.flock(self._dir, fcntl.LOCK_UN)
            os.close(self._dir)
            self._dir = None

    def __enter__(self) -> FolderLock:
        self.acquire()
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()


def _holder_pid(folder: Path) -> str:
    try:
        return (folder / LOCK).read_text().strip() or "unknown"
    except OSError:
        return "unknown, its lock file was deleted"


def lock_holder(folder: Path) -> str | None:
    """The pid in the folder's lock file if a live process holds the folder's lock, else None."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
        except OSError:
            return _holder_pid(folder)
        fcntl.flock(fd, fcntl.LOCK_UN)
    finally:
        os.close(fd)
    path = folder / LOCK
    if not path.is_file():
        return None
    with path.open("r") as f:  # a run of an older tdsim locks only the file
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
    elif have.get("tdsim_source") is not None and have.get("tdsim_source") != want["tdsim_source"]:
        # None: a manifest rebuilt from the records, which know the version only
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
    unlisted_of_incomplete: list[str] = field(default_factory=list)
    """files of tasks without a record (an interrupted task's; among the problems when no run is live)"""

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

    Problems: a file missing, of another size, hash or row count than recorded, a record that
    does not parse or has a field of the wrong type, a trials file with another number of rows
    than its task has trials, a visible file in a table folder that no record lists (files of a
    task that a live run is writing are not problems: the run lists them when they are done).
    ``tables`` limits the check to those tables (default: every table the manifest says the run
    records).
    """
    folder = Path(folder)
    man = read_manifest(folder)
    recorded = list(man.get("tables", []))
    check = [t for t in (tables if tables is not None else recorded) if t in recorded]
    res = Verification(folder, tasks=len(man["tasks"]))
    holder = lock_holder(folder)
    listed: set[str] = set()
    for stem in man["tasks"]:
        rec = read_record(folder, str(stem))
        if rec is None:
            if record_path(folder, str(stem)).exists():
                res.problems.append(record_problem(folder, str(stem)) or f"{CHUNKS}/{stem}.json: unreadable")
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
    incomplete = set(res.incomplete)
    being_written = 0
    for t in check:  # only recorded tables: other folders (figures/, a user's) are not tdsim's
        for name in _table_files(folder, t):
            if name not in listed:
                stem = Path(name).stem
                if stem in incomplete:
                    res.unlisted_of_incomplete.append(name)
                if stem in incomplete and holder:
                    being_written += 1
                    continue
                why = "an interrupted task? rerun to resume" if stem in incomplete else "not written by this run"
                res.problems.append(f"{name}: not listed in any chunk record ({why})")
    if holder:
        res.notes.append(
            f"a tdsim run (pid {holder}) is writing this folder now: {len(res.incomplete)} task(s) to go"
            + (f", {being_written} file(s) of them written so far" if being_written else "")
        )
    return res


class PartialTable(IntegrityError):
    """A table some of whose tasks are not complete yet (a run is writing it, or was interrupted)."""


class TableWarning(UserWarning):
    """A table was read, but something about it the reader should know (partial, no manifest)."""


@dataclass
class CheckedTable:
    """The files of one table that agree with the folder's chunk records, and how complete it is."""

    files: list[Path] | None
    """None: a folder without chunk records (nothing to check against)"""
    tasks: int | None = None
    """tasks of the run (None: unknown, the folder has no readable manifest)"""
    complete: int = 0
    incomplete: list[str] = field(default_factory=list)
    note: str | None = None


def _manifest_damage(folder: Path) -> str | None:
    """Why the folder's manifest cannot be used (None: it reads; IntegrityError: format 1)."""
    try:
        read_manifest(folder)
    except IntegrityError as exc:
        text = (folder / MANIFEST).read_text(errors="replace") if (folder / MANIFEST).is_file() else None
        if text is None:
            return f"the folder has no manifest ({MANIFEST})"
        try:
            parsed = json.loads(text)
        except ValueError:
            return f"its manifest ({MANIFEST}) does not parse"
        if isinstance(parsed, dict) and parsed.get("format") in (None, 1) and "tasks" not in parsed:
            raise  # a folder of tdsim before chunk records: refused by the caller as before
        return f"its manifest ({MANIFEST}) is damaged ({exc})"
    return None


def checked_table(folder: Path, table: str, *, partial: bool = False) -> CheckedTable:
    """The files of ``table`` once they agree with the folder's chunk records (hashes included).

    With a manifest: every task's record is checked; a task not yet complete raises `PartialTable`
    (which tasks, and whether a run is writing them) unless ``partial``, which returns the
    complete tasks' files. Without a usable manifest but with chunk records, every visible file
    must be listed by an intact record (the run's completeness cannot be told: ``note`` says so).
    Raises IntegrityError naming every file that disagrees.
    """
    if not (folder / MANIFEST).is_file() and not (folder / CHUNKS).is_dir():
        return CheckedTable(None)  # plain Parquet files, or a folder of tdsim before chunk records
    try:
        damage = _manifest_damage(folder)
    except IntegrityError:
        return CheckedTable(None)  # manifest format 1: readable, not checkable
    if damage is not None:
        return _checked_by_records(folder, table, damage)
    man = read_manifest(folder)
    if table not in man.get("tables", []):
        return CheckedTable([])
    res = verify_folder(folder, tables=[table])
    # an interrupted task's files are not read: the table is partial, which is said below
    interrupted = set(res.unlisted_of_incomplete)
    problems = [p for p in res.problems if p.split(":")[0] not in interrupted]
    if problems:
        raise IntegrityError(
            f"results folder {str(folder)!r}: the {table} table disagrees with its chunk records:\n  "
            + _first_problems(problems)
            + "\nrerun the same `tdsim run` to re-run the damaged tasks (or `tdsim verify` for the whole folder)"
        )
    holder = lock_holder(folder)
    complete = [str(s) for s in man["tasks"] if str(s) not in set(res.incomplete)]
    if res.incomplete and not partial:
        shown = ", ".join(res.incomplete[:3]) + (" ..." if len(res.incomplete) > 3 else "")
        why = (
            f"a tdsim run (pid {holder}) is writing this folder now: wait for it to finish"
            if holder
            else "the run was interrupted: rerun the same `tdsim run` to finish it"
        )
        raise PartialTable(
            f"results folder {str(folder)!r}: the {table} table is partial: {len(complete)} of {res.tasks} "
            f"task(s) complete, not yet {shown}; {why}, or pass partial=True to read the complete tasks"
        )
    files = []
    for stem in complete:
        rec = read_record(folder, stem)
        entry = None if rec is None else rec["files"].get(table)
        if isinstance(entry, dict):
            files.append(folder / str(entry["path"]))
    note = None
    if res.incomplete:
        note = f"partial {table} table: {len(complete)} of {res.tasks} task(s) complete" + (
            f" (a tdsim run, pid {holder}, is writing the others)" if holder else " (the run was interrupted)"
        )
    return CheckedTable(sorted(files), res.tasks, len(complete), list(res.incomplete), note)


def _first_problems(problems: list[str], shown: int = 10) -> str:
    """The first ``shown`` problems, one per indented line, then how many more there are."""
    more = f"\n  ... and {len(problems) - shown} more" if len(problems) > shown else ""
    return "\n  ".join(problems[:shown]) + more


def _checked_by_records(folder: Path, table: str, damage: str) -> CheckedTable:
    """Without a usable manifest: each visible file of the table must be listed by an intact record."""
    problems: list[str] = []
    by_path: dict[str, dict[str, Any]] = {}
    chunks = folder / CHUNKS
    for rec_path in sorted(chunks.glob("*.json")) if chunks.is_dir() else []:
        rec = read_record(folder, rec_path.stem)
        if rec is None:
            problems.append(record_problem(folder, rec_path.stem) or f"{CHUNKS}/{rec_path.name}: unreadable")
            continue
        entry = rec["files"].get(table)
        if isinstance(entry, dict):
            by_path[str(entry["path"])] = rec
            problems.extend(check_record(folder, {"task": rec["task"], "files": {table: entry}}, [table]))
    holder = lock_holder(folder)
    for name in _table_files(folder, table):
        if name not in by_path and not holder:
            problems.append(f"{name}: not listed in any chunk record")
    if problems:
        raise IntegrityError(
            f"results folder {str(folder)!r}: {damage}, and the {table} table disagrees with its chunk records:\n  "
            + _first_problems(problems)
            + "\nrerun the same `tdsim run` to rebuild the manifest and re-run the damaged tasks"
        )
    files = sorted(folder / p for p in by_path)
    note = (
        f"{damage}: the {len(files)} {table} file(s) agree with their chunk records, but whether every task "
        f"is there cannot be told; `tdsim verify --repair {folder}` rebuilds the manifest"
    )
    return CheckedTable(files, None, len(files), [], note)


def checked_files(folder: Path, table: str) -> list[Path] | None:
    """`checked_table`'s files (a partial table raises `PartialTable`)."""
    return checked_table(folder, table).files
