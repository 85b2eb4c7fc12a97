"""The switch and the tools of the model's compiled kernels (numba).

``TDSIM_KERNELS`` selects the solver path at import: ``compiled`` (default) runs the numba
kernels of `tdsim.model.solver`; ``python`` runs the same functions interpreted (`kernel` binds each
name to its plain function), the reference the compiled path is tested against; `use_compiled`
switches it inside one process (paired benchmarks, tests).

Every kernel is compiled with ``cache=True``: the machine code is written on first use and loaded
by every later process, so compilation is paid once per machine, not once per process or worker.
numba checks a cached kernel only against its own source file, not against the kernels and
constants it calls from other files (a kernel of `solver.search` inlines `brent`'s), so the cache
lives in a folder named after a hash of every model source file and the numba version,
``<base>/kernels-<hash>``: an edit anywhere in the model starts a fresh cache instead of loading
stale machine code. The base is ``NUMBA_CACHE_DIR`` when that is set, else the user's cache folder
(``$XDG_CACHE_HOME/tdsim``, ``~/.cache/tdsim``; ``%LOCALAPPDATA%\\tdsim`` on Windows), never a folder
of the installed package; when it is not writable the kernels are compiled without a cache (said
once on stderr), never cached elsewhere without the hash. This sets numba's process-wide cache
directory (tdsim is its only user in a tdsim process).

numba saves cache entries without a lock, and two processes saving two signatures of one kernel at
once can give both the same file; so every kernel has exactly one signature (no literal or omitted
arguments; tests/test_kernel_cache.py checks), and `warm` compiles them all once, under a file lock,
before worker processes start (the runner and the test session's controller call it) and before any
trial's clock starts (`warm_if_compiled`, called when a game is built): compile time is never part
of a trial's ``wall_seconds``. The first compile in a cache folder says so on stderr (`COMPILE_NOTICE`).

`libm_pow`: the C library's ``pow``, which is what Python's ``float ** 2`` calls. numba (and
LLVM) turn ``x ** 2`` into ``x * x``, which differs from ``pow(x, 2.0)`` in the last bit for
about one x in 1200; the kernels call ``pow`` through a symbol LLVM does not recognise, so
they round exactly as the Python path does.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import hashlib
import math
import os
import sys
import tempfile
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager, suppress
from pathlib import Path
from typing import Any, TypeVar, cast

import llvmlite.binding as llvm
import numba
from llvmlite import ir
from numba.core import cgutils
from numba.extending import intrinsic, overload

try:
    import fcntl
except ImportError:  # not POSIX: no lock around the first compile
    fcntl = None  # type: ignore[assignment]

ENV_VAR = "TDSIM_KERNELS"
CHOICES = ("compiled", "python")

_F = TypeVar("_F", bound=Callable[..., Any])


def _from_environment() -> bool:
    value = os.environ.get(ENV_VAR, "compiled").strip().lower() or "compiled"
    if value not in CHOICES:
        raise ValueError(f"{ENV_VAR}={value!r}: must be one of {', '.join(CHOICES)}")
    return value == "compiled"


_state = {"compiled": _from_environment()}


def compiled_enabled() -> bool:
    """Does the solver run its compiled kernels (True) or the pure-Python reference (False)?"""
    return _state["compiled"]


def use_compiled(flag: bool) -> bool:
    """Select the compiled (True) or pure-Python (False) solver path; returns the previous choice.

    Every module that defines kernels then holds, under each kernel's name, the compiled dispatcher or
    its plain function (``py_func``): the same source, run compiled or interpreted, callers and callees
    alike (see `kernel`)."""
    previous = _state["compiled"]
    _state["compiled"] = bool(flag)
    if _state["compiled"] != previous:
        _bind_kernels()
    return previous


@contextmanager
def solver_path(compiled: bool) -> Iterator[None]:
    """Run the block on the compiled (True) or pure-Python (False) solver path, then restore the choice."""
    previous = use_compiled(compiled)
    try:
        yield
    finally:
        use_compiled(previous)


_numba_config: Any = numba.core.config  # its settings are module attributes read at run time

CACHE_NOTICE = "tdsim: no writable cache folder for the compiled kernels ({tried}); compiling them without a cache"


def _kernels_folder_name() -> str:
    """``kernels-<hash>``: a hash of every model source file (subfolders included) and the numba version."""
    digest = hashlib.sha256(numba.__version__.encode())
    for path in sorted(Path(__file__).resolve().parent.rglob("*.py")):
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    return "kernels-" + digest.hexdigest()[:16]


def cache_bases() -> list[Path]:
    """Where the kernels' cache may live: ``NUMBA_CACHE_DIR`` when it is set, else the user's cache folder,
    ``$XDG_CACHE_HOME/tdsim`` (an absolute XDG_CACHE_HOME only, as the XDG rules say), ``%LOCALAPPDATA%\\tdsim``
    on Windows, else ``~/.cache/tdsim``. Never a folder of the package: an installed package's folder may be
    shared, read-only, or wiped by a reinstall. Empty when there is no home directory to find."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return [Path(os.environ["NUMBA_CACHE_DIR"])]
    xdg = os.environ.get("XDG_CACHE_HOME", "")
    if xdg and os.path.isabs(xdg):
        return [Path(xdg) / "tdsim"]
    if os.name == "nt" and os.environ.get("LOCALAPPDATA"):
        return [Path(os.environ["LOCALAPPDATA"]) / "tdsim"]
    with suppress(RuntimeError):  # no home directory to find
        return [Path.home() / ".cache" / "tdsim"]
    return []


def choose_cache_directory(bases: Sequence[Path], name: str) -> str | None:
    """``base / name`` of the first base where that folder can be made and written (numba's own test:
    make it, open a temporary file in it), or None when none can."""
    for base in bases:
        path = base / name
        try:
            os.makedirs(path, exist_ok=True)
            tempfile.TemporaryFile(dir=path).close()
        except OSError:
            continue
        return str(path)
    return None


def _configure_cache() -> str | None:
    # numba's own locators, when the folder it is given cannot be written, silently move to another
    # folder (next to each source file) checked only against that kernel's own file: the hash in the
    # folder's name would be lost. So the folder is chosen here, always with the hash, or caching is off.
    bases = cache_bases()
    chosen = choose_cache_directory(bases, _kernels_folder_name())
    if chosen is None:
        print(CACHE_NOTICE.format(tried=", ".join(map(str, bases))), file=sys.stderr)
    else:
        _numba_config.CACHE_DIR = chosen
    return chosen


CACHE_DIRECTORY: str | None = _configure_cache()
"""The folder of the kernels' machine code (``<base>/kernels-<hash>``), or None: compiled without a cache."""


_PLAIN: dict[int, Callable[..., Any]] = {}
"""id of each kernel's dispatcher -> its plain function."""
_COMPILED: dict[int, Any] = {}
"""id of each kernel's plain function -> its dispatcher."""
_NAMESPACES: list[dict[str, Any]] = []
"""The globals of every module that defines kernels (where `use_compiled` rebinds them)."""
KERNELS: list[Any] = []
"""Every kernel's dispatcher, in definition order."""


def kernel(fn: _F) -> _F:
    """``numba.njit`` with the project's settings: cached on disk (in `CACHE_DIRECTORY`, when there is one),
    IEEE arithmetic (no fastmath; x / 0 gives inf or NaN as in C, not an exception).

    Returns the dispatcher on the compiled path and the plain function itself on the pure-Python path, and
    `use_compiled` rebinds the name in the defining module when the path changes: a kernel calls the other
    kernels by their module-level names, so one source runs wholly compiled or wholly interpreted. Python
    callers name kernels through their module (``module.kernel(...)``), never by a copied reference."""
    cache = CACHE_DIRECTORY is not None
    dispatcher = numba.njit(cache=cache, nogil=True, error_model="numpy")(fn)
    _PLAIN[id(dispatcher)] = fn
    _COMPILED[id(fn)] = dispatcher
    KERNELS.append(dispatcher)
    namespace = sys._getframe(1).f_globals  # the module that defines the kernel
    if not any(ns is namespace for ns in _NAMESPACES):
        _NAMESPACES.append(namespace)
    return cast(_F, dispatcher if _state["compiled"] else fn)


def _bind_kernels() -> None:
    """Bind every kernel name to its dispatcher (compiled path) or its plain function (pure-Python path)."""
    table = _COMPILED if _state["compiled"] else _PLAIN
    for namespace in _NAMESPACES:
        for name, value in list(namespace.items()):
            other = table.get(id(value))
            if other is not None:
                namespace[name] = other


_ENTRY_POINTS: dict[int, Callable[..., Any]] = {}


def entry_point(fn: Any) -> Callable[..., Any]:
    """The cheapest way to call kernel ``fn`` as bound now: once its one signature is compiled, the
    compiled code's entry point, which skips the dispatcher's typing of every argument (half the cost of
    a call with a dozen arguments); else ``fn`` itself (the plain function, or the dispatcher that
    compiles it). The caller passes exactly the kernel's argument types."""
    fast = _ENTRY_POINTS.get(id(fn))
    if fast is not None:
        return fast
    overloads = getattr(fn, "overloads", None)
    if not overloads or len(overloads) != 1:
        return cast(Callable[..., Any], fn)
    fast = next(iter(overloads.values())).entry_point
    _ENTRY_POINTS[id(fn)] = fast
    return fast


@contextmanager
def _compile_lock() -> Iterator[None]:
    """An exclusive lock on a file of the cache folder: processes warming at once compile one at a time,
    so the later ones load what the first saved (numba writes its cache files without a lock)."""
    if CACHE_DIRECTORY is None or fcntl is None:
        yield
        return
    with open(os.path.join(CACHE_DIRECTORY, "compile.lock"), "a") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


COMPILE_SECONDS = 25
"""About how long the first compile takes (seconds; measured on a 2-core machine): said in `COMPILE_NOTICE`."""

COMPILE_NOTICE = (
    "tdsim: compiling the solver kernels, once per machine and tdsim version (about {seconds} s); "
    "later runs load them from {where}"
)
NO_CACHE_COMPILE_NOTICE = "tdsim: compiling the solver kernels (about {seconds} s; no cache folder: every run compiles)"

WARM_MARKER = "warm.done"
"""A file of the cache folder, written after a complete warm-up: its absence means the next warm compiles."""

_warm_state: dict[str, float | None] = {"seconds": None, "compiled": None}


def _compile_notice(directory: str | None) -> str | None:
    """The line to print before warming (None: the kernels are in the cache folder already)."""
    if directory is None:
        return NO_CACHE_COMPILE_NOTICE.format(seconds=COMPILE_SECONDS)
    if os.path.exists(os.path.join(directory, WARM_MARKER)):
        return None
    return COMPILE_NOTICE.format(seconds=COMPILE_SECONDS, where=directory)


def warm() -> float:
    """Compile every kernel (or load it from the cache) in this process, by one tiny solve on the compiled
    path; returns the seconds it took (0.0 once this process has warmed). Call it before starting worker
    processes, so that they load the cache instead of all compiling (and saving) at once, and before
    timing anything. When the cache folder has not been warmed yet, says on stderr that it compiles."""
    if _warm_state["seconds"] is not None:
        return 0.0
    from tdsim.model import engagement  # here: both import this module
    from tdsim.model.params import PAPER_PARAMS
    from tdsim.model.solver import brent

    start = time.perf_counter()
    with _compile_lock(), solver_path(True):
        notice = _compile_notice(CACHE_DIRECTORY)  # under the lock: a process that waited finds the cache warm
        if notice is not None:
            print(notice, file=sys.stderr, flush=True)
        # a detour plan (the sensing-safe solve with the quartic's breaks, the polygon search, the plan's
        # legs) with the infimum's search, the Eq. (8) solve, the reach test alone, and Brent's method
        # called from Python
        plan = engagement.earliest_engagement(PAPER_PARAMS, _WARM_DEFENDER, _WARM_INTRUDER, with_infimum=True)
        engagement.eq8_engagement(PAPER_PARAMS, _WARM_DEFENDER, _WARM_INTRUDER)
        engagement.reach_possible(PAPER_PARAMS, 6.0, (1.0, 1.0))
        brent.brentq(lambda x: x - 1.5, 1.0, 3.0)
        if plan is None:
            raise AssertionError("jit.warm: the warm-up problem has no engagement (it must reach every kernel)")
        if CACHE_DIRECTORY is not None and notice is not None:
            with suppress(OSError):  # no marker: the next process says it compiles, and loads the cache
                Path(CACHE_DIRECTORY, WARM_MARKER).write_text(f"{time.perf_counter() - start:.1f}\n")
    seconds = time.perf_counter() - start
    _warm_state["seconds"], _warm_state["compiled"] = seconds, float(notice is not None)
    return seconds


def compile_needed() -> bool:
    """Would `warm` compile (this process has not warmed, and its cache folder has not been warmed yet)?"""
    if _warm_state["seconds"] is not None or CACHE_DIRECTORY is None:
        return False
    return _compile_notice(CACHE_DIRECTORY) is not None


def warm_compiled() -> bool:
    """Did this process's `warm` compile the kernels (True), or load them from a warm cache folder (False)?"""
    return bool(_warm_state.get("compiled"))


def warm_if_compiled() -> None:
    """`warm` when the compiled path is selected (the pure-Python path compiles nothing); the engine calls
    it before a game's clock starts, so compile time never counts in ``wall_seconds``."""
    if _state["compiled"] and _warm_state["seconds"] is None:
        warm()


_WARM_DEFENDER, _WARM_INTRUDER = (4.5, 0.0), (6.0, 2.0)


_POW_SYMBOL = "tdsim_libm_pow"


def _register_pow() -> None:
    name = ctypes.util.find_library("m") or "libm.so.6"
    libm = ctypes.CDLL(name)
    address = ctypes.cast(libm.pow, ctypes.c_void_p).value
    llvm.add_symbol(_POW_SYMBOL, address)


_register_pow()


@intrinsic
def _libm_pow(typingctx: Any, x: Any, y: Any) -> Any:
    """pow(x, y) of the C library (the same function Python's float ** calls)."""
    sig = numba.types.float64(numba.types.float64, numba.types.float64)

    def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
        fnty = ir.FunctionType(ir.DoubleType(), [ir.DoubleType(), ir.DoubleType()])
        fn = cgutils.get_or_insert_function(builder.module, fnty, _POW_SYMBOL)
        return builder.call(fn, args)

    return sig, codegen


def libm_pow(x: float, y: float) -> float:
    """pow(x, y) of the C library: ``math.pow`` interpreted, the same C function inside kernels."""
    return math.pow(x, y)


@overload(libm_pow)
def _libm_pow_in_kernels(x: Any, y: Any) -> Any:
    def impl(x: Any, y: Any) -> Any:  # the overload's own annotations (numba compares them)
        return _libm_pow(x, y)  # type: ignore[call-arg]

    return impl
