"""Every engagement solve the engine calls, recorded on one run and answered from the table on the
next: the solver ablation of `profile_engine.py` (a monkeypatch of `tdsim.model.engagement`, in the
benchmark only)."""

from __future__ import annotations

import gc
import math
import time
from collections import Counter, defaultdict
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

from tdsim.model import engagement as eng

SOLVES = ("earliest_engagement", "eq8_engagement", "first_intruder_engagement")
"""The engagement solves the engine calls (as ``engagement.<name>``, looked up at call time)."""


class SolveTable:
    """Every engagement solve the engine calls, recorded on one run and answered on the next.

    Keyed by the solve's exact arguments (the game parameters, both positions, the planner
    configuration): a replayed trial makes the same calls, so every one must hit (``misses``
    counts those that did not and were solved).
    """

    def __init__(self) -> None:
        self.answers: dict[tuple[Any, ...], Any] = {}
        self.hits = 0
        self.misses = 0
        self.kinds: dict[tuple[Any, ...], str] = {}
        """Each recorded solve's answer: 'none' (not capturable), 'contact', 'plan', and 'first' (the
        first-intruder rule's solve)."""
        self.asked: Counter[tuple[Any, ...]] = Counter()
        """How often the recording run asked each solve."""

    @contextmanager
    def active(self, replay: bool) -> Iterator[None]:
        originals = {name: getattr(eng, name) for name in SOLVES}
        answers = self.answers

        def wrap(name: str, solve: Callable[..., Any]) -> Callable[..., Any]:
            if replay:

                def answer(*args: Any, **kw: Any) -> Any:
                    key = (name, args, *kw.items())
                    try:
                        out = answers[key]
                    except KeyError:
                        self.misses += 1
                        return solve(*args, **kw)
                    self.hits += 1
                    return out

                return answer

            def record(*args: Any, **kw: Any) -> Any:
                out = solve(*args, **kw)
                key = (name, args, *kw.items())
                answers[key] = out
                if name == "first_intruder_engagement":
                    kind = "first"  # the paper's first-intruder rule: once per trial
                else:
                    kind = "none" if out is None else ("contact" if out.method == "contact" else "plan")
                self.kinds[key] = kind
                self.asked[key] += 1
                return out

            return record

        for name, solve in originals.items():
            setattr(eng, name, wrap(name, solve))
        try:
            yield
        finally:
            for name, solve in originals.items():
                setattr(eng, name, solve)

    def solve_seconds(self, repeats: int = 3) -> dict[str, tuple[int, float]]:
        """The recorded solves played again directly, uninstrumented (best of ``repeats`` passes, each
        weighted by how often the trial asked it): answer kind -> (calls, seconds)."""
        best: dict[str, float] = {}
        calls: Counter[str] = Counter()
        for key, kind in self.kinds.items():
            calls[kind] += self.asked[key]
        for _ in range(repeats):
            spent: defaultdict[str, float] = defaultdict(float)
            gc.collect()
            for key, kind in self.kinds.items():
                fn, args, kw = getattr(eng, key[0]), key[1], dict(key[2:])
                t0 = time.perf_counter()
                fn(*args, **kw)
                spent[kind] += (time.perf_counter() - t0) * self.asked[key]
            for kind, sec in spent.items():
                best[kind] = min(best.get(kind, math.inf), sec)
        return {kind: (calls[kind], best[kind]) for kind in best}

    def lookup_seconds(self) -> float:
        """Seconds one replayed lookup costs (the ablation's own overhead), timed over the table."""
        with self.active(True):
            calls = [(getattr(eng, key[0]), key[1], dict(key[2:])) for key in self.answers]
            t0 = time.perf_counter()
            for _ in range(20):
                for fn, args, kw in calls:
                    fn(*args, **kw)
            return (time.perf_counter() - t0) / (20 * max(1, len(calls)))
