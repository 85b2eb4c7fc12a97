"""The compiled kernels' disk cache (tdsim.model.jit): one signature per kernel, the folder keyed by the
model's sources and chosen among writable bases only, `warm` before worker processes start."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
from numba.core.registry import CPUDispatcher

from tdsim.model import jit
from tdsim.model.solver import brent


def _kernels() -> dict[str, CPUDispatcher]:
    """Every kernel (`jit.KERNELS`), by the module and name of its plain function."""
    return {f"{k.py_func.__module__}.{k.py_func.__name__}": k for k in jit.KERNELS}


def _signatures(kernel: CPUDispatcher) -> set[str]:
    """Signatures compiled in this process and those saved in the kernel's cache index (a kernel a
    cached caller inlines is loaded with it, so only the index shows its signature)."""
    found = {str(tuple(sig)) for sig in kernel.signatures}
    cache_file = getattr(kernel._cache, "_cache_file", None)  # NullCache when compiled without a cache
    if cache_file is not None:
        found |= {str(tuple(key[0])) for key in cache_file._load_index()}
    return found


def test_every_kernel_has_exactly_one_signature_after_warm() -> None:
    """Two signatures of one kernel, saved at once by two processes, can share a cache file (numba saves
    without a lock): so no kernel may have two (a literal argument, an omitted default)."""
    jit.warm()
    seen = {name: _signatures(kernel) for name, kernel in _kernels().items()}
    assert {
        "tdsim.model.solver.plan.build",
        "tdsim.model.solver.solve.solve",
        "tdsim.model.solver.elliptic.ellipeinc",
        "tdsim.model.solver.brent.brent_start",
    } <= set(seen)
    assert len(seen) >= 20, sorted(seen)
    several = {name: sigs for name, sigs in seen.items() if len(sigs) != 1}
    assert not several, several  # none missing (warm reaches every kernel), none with two


def test_brentq_from_python_uses_the_solve_kernels_signature() -> None:
    """The Python bridge passes plain floats and an int64, whatever it is given (ints, numpy floats)."""
    import numpy as np

    assert brent.brentq(lambda x: x - 2, 1, np.float64(3.0), maxiter=50)[0] == 2.0
    assert len(_signatures(brent.brent_start)) == 1


def test_cache_folder_is_the_first_writable_base(tmp_path: Path) -> None:
    blocked = tmp_path / "a-file"
    blocked.write_text("")  # a folder cannot be made under a file (even by root)
    name = jit._kernels_folder_name()
    chosen = jit.choose_cache_directory([blocked / "cache", tmp_path / "home-cache"], name)
    assert chosen == str(tmp_path / "home-cache" / name) and os.path.isdir(chosen)
    assert jit.choose_cache_directory([blocked / "one", blocked / "two"], name) is None


def test_cache_bases(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    """NUMBA_CACHE_DIR when set, else the user's cache folder (an absolute XDG_CACHE_HOME, else ~/.cache)."""
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    monkeypatch.delenv("XDG_CACHE_HOME", raising=False)
    monkeypatch.setenv("HOME", str(tmp_path))
    assert jit.cache_bases() == [tmp_path / ".cache" / "tdsim"]
    monkeypatch.setenv("XDG_CACHE_HOME", "relative/cache")  # the XDG rules: a relative path is ignored
    assert jit.cache_bases() == [tmp_path / ".cache" / "tdsim"]
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert jit.cache_bases() == [tmp_path / "xdg" / "tdsim"]
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "numba"))
    assert jit.cache_bases() == [tmp_path / "numba"]


def test_the_cache_is_never_inside_the_package(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    package = Path(jit.__file__).resolve().parents[1]
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    for xdg in (None, str(tmp_path / "xdg")):
        if xdg is None:
            monkeypatch.delenv("XDG_CACHE_HOME", raising=False)
        else:
            monkeypatch.setenv("XDG_CACHE_HOME", xdg)
        bases = jit.cache_bases()
        assert bases and not [b for b in bases if b.resolve().is_relative_to(package)], bases
    assert jit.CACHE_DIRECTORY is not None and not Path(jit.CACHE_DIRECTORY).resolve().is_relative_to(package)


PROBE = """
import numba
from tdsim.model import jit
from tdsim.model.solver import brent
print(jit.CACHE_DIRECTORY, type(brent.brent_start._cache).__name__, numba.config.CACHE_DIR)
"""


def _probe(code: str, env: dict[str, str]) -> subprocess.CompletedProcess[str]:
    """Python ``code`` in a fresh process importing this checkout's tdsim, with ``env`` added."""
    full = {**os.environ, **env}
    root = str(Path(jit.__file__).resolve().parents[2])
    full["PYTHONPATH"] = root + os.pathsep + full.get("PYTHONPATH", "")
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=full, check=True)


def test_numba_cache_dir_is_honoured(tmp_path: Path) -> None:
    out = _probe(PROBE, {"NUMBA_CACHE_DIR": str(tmp_path / "numba")})
    directory, cache_kind, numba_dir = out.stdout.split()
    assert Path(directory).parent == tmp_path / "numba" and Path(directory).name.startswith("kernels-")
    assert numba_dir == directory and cache_kind != "NullCache"


def test_compile_notice_once_per_cache_folder(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """The first warm-up in a cache folder says on stderr, in one line, that it compiles (what, once per
    machine, about how long); a later process (a fresh warm state) finds the folder warm and says nothing;
    a second warm in one process does no work. (In this process the kernels are compiled already: only the
    notice's logic is timed here, not a real compile.)"""
    monkeypatch.setattr(jit, "CACHE_DIRECTORY", str(tmp_path))
    monkeypatch.setattr(jit, "_warm_state", {"seconds": None})
    jit.warm()
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 1, lines
    assert re.fullmatch(
        r"tdsim: compiling the solver kernels, once per machine and tdsim version \(about \d+ s\); "
        r"later runs load them from .*",
        lines[0],
    ), lines[0]
    assert str(tmp_path) in lines[0] and (tmp_path / jit.WARM_MARKER).exists()
    assert jit.warm() == 0.0 and capsys.readouterr().err == ""
    monkeypatch.setattr(jit, "_warm_state", {"seconds": None})  # as a new process
    jit.warm()
    assert capsys.readouterr().err == ""


def test_compile_notice_text(tmp_path: Path) -> None:
    assert jit._compile_notice(str(tmp_path)) == jit.COMPILE_NOTICE.format(
        seconds=jit.COMPILE_SECONDS, where=str(tmp_path)
    )
    (tmp_path / jit.WARM_MARKER).write_text("20.0\n")
    assert jit._compile_notice(str(tmp_path)) is None
    assert "every run compiles" in str(jit._compile_notice(None))


def test_no_writable_base_compiles_without_a_cache(tmp_path: Path) -> None:
    """numba's own locators would move to a folder without the hash; tdsim turns caching off instead."""
    blocked = tmp_path / "a-file"
    blocked.write_text("")
    env = {**os.environ, "NUMBA_CACHE_DIR": str(blocked / "cache")}
    root = str(Path(jit.__file__).resolve().parents[2])
    env["PYTHONPATH"] = root + os.pathsep + env.get("PYTHONPATH", "")
    out = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, env=env, check=True)
    directory, cache_kind, numba_dir = out.stdout.split()
    assert (directory, cache_kind) == ("None", "NullCache")
    assert "kernels-" not in numba_dir
    assert out.stderr.count("no writable cache folder for the compiled kernels") == 1, out.stderr


def test_runner_warms_the_kernels_before_a_process_pool(monkeypatch: pytest.MonkeyPatch) -> None:
    from tdsim.io import runner

    calls: list[str] = []
    monkeypatch.setattr(jit, "warm", lambda: calls.append("warm") or 0.0)
    with jit.solver_path(True):
        pool = runner.make_executor("process", 2, None, 2)
    try:
        assert pool.executor is not None and calls == ["warm"]
    finally:
        pool.close(False)
    assert runner.make_executor("process", 1, None, 1).executor is None and calls == ["warm"]  # no pool: no warm
