"""What a study driver (``tdsim paper``, ``study``, ``teams``) says while it runs: one progress bar over
its steps (on a terminal only), one line per finished step, and the details (the per-cell tables, a line
per trial or task) only when ``verbose``. Every line goes to stderr through `tqdm.write`, so the bars stay
whole; a run's own bar of trials (`tdsim.io.runner.execute`) shows under the steps' bar while it runs."""

from __future__ import annotations

import sys
from types import TracebackType
from typing import Any

from tqdm import tqdm


class Reporter:
    """The steps' bar and the driver's messages; use it as a context manager (it closes the bar)."""

    def __init__(self, desc: str, total: int, verbose: bool = False, progress: bool | None = None) -> None:
        self.verbose = verbose
        self.progress = progress  # for the bars of a step (a run's trials, a study's tasks)
        self.bar: Any = tqdm(
            total=total,
            desc=desc,
            unit="step",
            disable=None if progress is None else not progress,  # None: shown on a terminal only
            dynamic_ncols=True,
            file=sys.stderr,
        )

    def say(self, msg: str) -> None:
        """A line that is always printed (a step's result, where the outputs are)."""
        tqdm.write(msg, file=sys.stderr)

    def detail(self, msg: str) -> None:
        """A line printed only when verbose (per-cell tables, per-task lines, every figure file)."""
        if self.verbose:
            self.say(msg)

    def start(self, step: str) -> None:
        """Name the step now running on the bar."""
        self.bar.set_postfix_str(step, refresh=True)

    def done(self, msg: str | None = None) -> None:
        """One step finished (``msg``: its line, always printed)."""
        if msg is not None:
            self.say(msg)
        self.bar.update(1)

    def close(self) -> None:
        self.bar.close()

    def __enter__(self) -> Reporter:
        return self

    def __exit__(
        self, kind: type[BaseException] | None, exc: BaseException | None, traceback: TracebackType | None
    ) -> None:
        self.close()
