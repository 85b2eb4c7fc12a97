"""Healing a results folder whose manifest is missing or damaged, from the scenario and the records.

The manifest (`integrity.MANIFEST`) is derived from the scenario; every chunk file carries the
scenario's text and tdsim's version in its Parquet metadata and is listed, with its sha256, in
its task's chunk record. So a lost or damaged manifest can be rebuilt: the scenario comes from
the run (or from an intact chunk file), the tasks from the scenario, and whether the records
belong to it from their names and the text in their files. Only what the records do not vouch
for is re-run afterwards.

`folder_scenario` reads the recorded scenario back; `differences` says which settings differ
between the scenario of a folder and another one (what a refused folder's message names).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import yaml
from pydantic import ValidationError

from tdsim.io import integrity
from tdsim.io.integrity import CHUNKS, MANIFEST
from tdsim.io.scenario import Scenario, resolved_settings, settings_differences

if TYPE_CHECKING:
    from tdsim.io.scenario import Plan


class FolderMismatch(ValueError):
    """A folder's chunk records are not the scenario's: its manifest cannot be rebuilt from them."""


def _intact_files(out: Path) -> list[Path]:
    """Chunk files whose record vouches for them (size and sha256), one per record at most."""
    found = []
    chunks = out / CHUNKS
    for rec_path in sorted(chunks.glob("*.json")) if chunks.is_dir() else []:
        rec = integrity.read_record(out, rec_path.stem)
        if rec is None:
            continue
        for entry in rec["files"].values():
            p = out / str(entry["path"])
            if p.is_file() and p.stat().st_size == entry["bytes"] and integrity.sha256_file(p) == entry["sha256"]:
                found.append(p)
                break
        if len(found) >= 3:
            break
    return found


def folder_scenario(out: Path) -> tuple[str, str] | None:
    """(scenario text, tdsim version) recorded in an intact chunk file of the folder, or None."""
    import pyarrow.parquet as pq

    for p in _intact_files(out):
        try:
            md = pq.read_schema(p).metadata or {}
        except Exception:
            continue
        text = md.get(b"tdsim.scenario")
        if text:
            return text.decode(), md.get(b"tdsim.version", b"unknown").decode()
    return None


def record_stems(out: Path) -> list[str]:
    """The task names of every chunk record in the folder (parsed or not)."""
    chunks = out / CHUNKS
    return sorted(p.stem for p in chunks.glob("*.json")) if chunks.is_dir() else []


def differences(old_text: str, new: Scenario) -> list[str]:
    """The settings (dotted keys, defaults resolved) that differ between a recorded scenario text and ``new``."""
    try:
        old_data = yaml.safe_load(old_text)
    except yaml.YAMLError:
        return ["the recorded scenario cannot be read"]
    if not isinstance(old_data, dict):
        return ["the recorded scenario is not a mapping"]
    try:
        old = resolved_settings(Scenario.model_validate(old_data))
    except ValidationError:
        old = old_data  # written by a tdsim with other keys: compare as written
    return settings_differences(old, resolved_settings(new))


def manifest_damage(out: Path) -> tuple[dict[str, Any] | None, str | None]:
    """(the manifest, None) when it reads as a JSON object; (None, why) when it is missing or does
    not parse; (None, None) for a folder without manifest and records (a new folder)."""
    path = out / MANIFEST
    if not path.exists():
        return None, ("the manifest is missing" if record_stems(out) else None)
    try:
        man = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        return None, f"the manifest does not parse ({exc})"
    if not isinstance(man, dict):
        return None, f"the manifest is a JSON {type(man).__name__}, not an object"
    return man, None


def derived_fields_damage(have: dict[str, Any], want: dict[str, Any]) -> list[str]:
    """Fields of a manifest that disagree with the scenario it names by digest (damage: the digest
    says it is this scenario, so everything derived from the scenario must be as ``want`` has it)."""
    return [k for k in ("scenario", "cells", "trials", "tables", "tasks", "format") if have.get(k) != want.get(k)]


def _named(diffs: list[str]) -> str:
    return f"{'; '.join(diffs[:8])}{' ...' if len(diffs) > 8 else ''}"


def rebuilt_manifest(
    out: Path, plan: Plan, stems: list[str], damage: str, manifest_of: Callable[[dict[str, Any]], dict[str, Any]]
) -> dict[str, Any]:
    """The manifest of ``plan`` (``manifest_of(code)``; ``stems``: its tasks) for a folder whose
    manifest is lost or damaged, once its chunk records are shown to be this scenario's: their
    names are its tasks, their files hold its text. The code is known by version only (from the
    files). Raises FolderMismatch naming the settings that differ."""
    foreign = sorted(set(record_stems(out)) - set(stems))
    recorded = folder_scenario(out)
    if recorded is not None and recorded[0] != plan.text:
        diffs = differences(recorded[0], plan.scenario) or ["the scenario text"]
        raise FolderMismatch(
            f"output folder {str(out)!r} holds results of a different scenario or settings ({damage}; its files "
            f"were written with {_named(diffs)}); use another --out or pass --overwrite"
        )
    if foreign:
        raise FolderMismatch(
            f"output folder {str(out)!r}: {damage}, and it holds chunk records of tasks this scenario does not have "
            f"({', '.join(foreign[:3])}{' ...' if len(foreign) > 3 else ''}); use another --out or pass --overwrite"
        )
    from tdsim import __version__

    # nothing intact records a version: there is nothing of other code to protect
    version = recorded[1] if recorded is not None else __version__
    return manifest_of({"tdsim": version, "tdsim_source": None, "plugins": {}})


def recorded_text(out: Path, manifest: dict[str, Any]) -> str | None:
    """The scenario text the manifest records, else the one in an intact chunk file."""
    old = manifest.get("scenario_text")
    if isinstance(old, str):
        return old
    recorded = folder_scenario(out)
    return None if recorded is None else recorded[0]


def other_scenario(out: Path, plan: Plan, manifest: dict[str, Any]) -> str:
    """The refusal of a folder of another scenario, naming the settings that differ."""
    old = recorded_text(out, manifest)
    diffs = [] if old is None else differences(old, plan.scenario)
    named = f": {_named(diffs)}" if diffs else ""
    return (
        f"output folder {str(out)!r} holds results of a different scenario or settings "
        f"({manifest.get('scenario')!r}{named}); use another --out or pass --overwrite"
    )
