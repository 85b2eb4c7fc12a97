"""Where a run's batches execute: worker processes that end with their driver, a process pool or a
Dask cluster, the kernels compiled once before workers start, and SIGINT/SIGTERM as `RunInterrupted`
in the driver and in every worker (a terminal signals the whole process group)."""

from __future__ import annotations

import ctypes
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator
from concurrent.futures import Executor, ProcessPoolExecutor
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from types import FrameType
from typing import Any, TypeVar

from tdsim.model import jit

__all__ = ["Pool", "RunError", "RunInterrupted", "make_executor", "run_in_worker", "signals_interrupt", "warm_kernels"]


class RunError(RuntimeError):
    """A run cannot start or cannot go on; the message says what failed and what to do."""


class RunInterrupted(KeyboardInterrupt):
    """A run got SIGINT or SIGTERM (in the driver or in a worker); completed chunks are kept.

    Its only argument is the signal's number, so that it can be rebuilt from its arguments, as
    pickling (from a worker) and SimPy (re-raising an exception of a process) rebuild it."""

    def __init__(self, signum: int) -> None:
        super().__init__(int(signum))
        self.signum = int(signum)

    def __str__(self) -> str:
        return signal.Signals(self.signum).name


def _die_with_parent(parent: int) -> None:
    """Pool worker initializer: end this worker when the driver dies, however it dies."""
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            pr_set_pdeathsig = 1
            libc.prctl(pr_set_pdeathsig, signal.SIGKILL, 0, 0, 0)
        except (OSError, AttributeError):  # pragma: no cover - no prctl: the watcher thread remains
            pass
    if os.getppid() != parent:  # the driver died before prctl took effect
        os._exit(1)

    def watch() -> None:  # the portable fallback
        while True:
            time.sleep(1.0)
            if os.getppid() != parent:
                os._exit(1)

    threading.Thread(target=watch, name="tdsim-parent-watch", daemon=True).start()


_worker_state = {"running": False}


def _worker_signal(signum: int, frame: FrameType | None) -> None:
    """A pool worker's SIGINT/SIGTERM: a running batch ends with RunInterrupted (sent back to the driver,
    which reports it); an idle worker ends quietly (no traceback: the driver reports the interruption)."""
    if _worker_state["running"]:
        raise RunInterrupted(signum)
    raise SystemExit(128 + signum)


def _start_worker(parent: int) -> None:
    """Pool worker initializer: end with the driver (`_die_with_parent`), and answer SIGINT and SIGTERM
    as the driver does (a terminal signals the whole process group: workers often see a signal first)."""
    _die_with_parent(parent)
    for s in (signal.SIGINT, signal.SIGTERM):
        signal.signal(s, _worker_signal)


_R = TypeVar("_R")


def run_in_worker(fn: Callable[..., _R], *args: Any) -> _R:
    """``fn(*args)`` in a worker of `make_executor`'s process pool, marked as running for `_worker_signal`
    (submit work as ``pool.executor.submit(run_in_worker, fn, *args)``)."""
    _worker_state["running"] = True
    try:
        return fn(*args)
    finally:
        _worker_state["running"] = False


@dataclass
class Pool:
    """An executor (None: run in this process), how to end it, and how many workers it has now."""

    executor: Executor | None
    workers: int = 1
    close: Callable[[bool], None] = field(default=lambda abort: None)
    workers_alive: Callable[[], int | None] = field(default=lambda: None)


_COMPILE_CHILD = """
import os, signal
for s in (signal.SIGINT, signal.SIGTERM):  # the parent reports an interruption; end at once, quietly
    signal.signal(s, lambda signum, frame: os._exit(128 + signum))
from tdsim.model import jit
jit.warm()
"""


def _compile_in_child() -> None:
    """Compile the kernels into the cache folder in a child process, waiting for it here. A signal then
    reaches the driver while it waits, not inside numba's compiler (where an exception raised by a signal
    handler is lost in a callback and leaves the compiler broken); the child ends at once, and what it
    saved stays valid (numba writes each cache file whole). Failures are left to the in-process warm-up."""
    import subprocess

    root = str(Path(jit.__file__).resolve().parents[2])  # the child imports this tdsim, not another one
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in (root, os.environ.get("PYTHONPATH")) if p)}
    child = subprocess.Popen([sys.executable, "-c", _COMPILE_CHILD], env=env)
    try:
        child.wait()
    finally:
        if child.poll() is None:  # the driver alone was signalled: the child must not outlive the run
            child.kill()
            child.wait()


def warm_kernels() -> float:
    """Compile the kernels here, once, before workers start: they then load the cache instead of all
    compiling and saving it at once (numba saves without a lock). Returns the seconds spent compiling
    (0.0 when they were loaded from a warm cache, or the pure-Python path runs). A signal while they
    compile raises RunInterrupted when `signals_interrupt` is in force (the compile runs in a child)."""
    if not jit.compiled_enabled():
        return 0.0
    in_child = 0.0
    if jit.compile_needed() and threading.current_thread() is threading.main_thread():
        start = time.perf_counter()
        _compile_in_child()
        in_child = time.perf_counter() - start
    seconds = jit.warm()  # loads what the child saved (or compiles, if it could not)
    return in_child + seconds if in_child or jit.warm_compiled() else 0.0


def make_executor(kind: str, workers: int | None, scheduler: str | None, n_batches: int | None = None) -> Pool:
    """The executor of a run, with at most one worker per batch of work."""
    if kind == "process":
        n = workers or os.cpu_count() or 1
        if n_batches is not None:
            n = min(n, n_batches)
        if n <= 1:
            return Pool(None)
        warm_kernels()
        ex = ProcessPoolExecutor(max_workers=n, initializer=_start_worker, initargs=(os.getpid(),))

        def close(abort: bool) -> None:
            if abort:  # do not wait for running chunks: they are re-run on resume
                for proc in list(getattr(ex, "_processes", {}).values()):
                    proc.kill()
            ex.shutdown(wait=not abort, cancel_futures=True)

        return Pool(ex, n, close)
    if kind == "dask":
        try:
            from dask.distributed import Client, LocalCluster
        except ImportError as exc:  # pragma: no cover - depends on the extra
            raise RunError("--executor dask needs the optional extra: pip install 'tdsim[dask]'") from exc
        address = scheduler or os.environ.get("DASK_SCHEDULER_ADDRESS")
        cluster = None
        warm_kernels()
        try:
            if address:
                client = Client(address, timeout="5s")
            else:
                n = workers or os.cpu_count() or 1
                cluster = LocalCluster(
                    n_workers=min(n, n_batches or n),
                    threads_per_worker=1,
                    processes=True,
                    dashboard_address=None,
                    host="127.0.0.1",
                )
                client = Client(cluster)
        except (OSError, TimeoutError) as exc:
            if cluster is not None:
                cluster.close()
            raise RunError(
                f"cannot reach the Dask scheduler at {address!r} ({type(exc).__name__}: {exc}); "
                "check --scheduler / DASK_SCHEDULER_ADDRESS and that `dask scheduler` is running"
            ) from None
        ex = client.get_executor()

        def close_dask(abort: bool) -> None:
            client.close()
            if cluster is not None:
                cluster.close()

        return Pool(ex, len(client.nthreads()), close_dask, lambda: len(client.nthreads()))
    raise RunError(f"executor={kind!r}: must be 'process' or 'dask'")


@contextmanager
def signals_interrupt() -> Iterator[None]:
    """SIGTERM (and SIGINT) raise RunInterrupted in the driver, so that it ends its workers
    (only in the main thread, where Python runs signal handlers; the previous handlers return after)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum: int, frame: FrameType | None) -> None:
        raise RunInterrupted(signum)

    old = {s: signal.signal(s, handler) for s in (signal.SIGTERM, signal.SIGINT)}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)
