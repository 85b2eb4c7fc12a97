"""Self time of a cProfile run put in categories (solver, plan/Leg objects, contacts, game loop,
decisions, recorder, SimPy, builtins/numpy/stdlib, runner): the rules of `profile_engine.py`.

A function's category follows from its module and name (`category`); model helpers shared by the
solver and the contact rules, and comprehensions, are charged to their callers in proportion to
the time each call site spent in them (`Profile.shares`), as builtins, numpy and the standard
library are on request.
"""

from __future__ import annotations

import pstats
import sys
from collections import defaultdict
from collections.abc import Callable
from pathlib import Path

import simpy.events

SOLVER, LEGS, CONTACTS, LOOP, DECISIONS, RECORDER, SIMPY, LIB, RUNNER = (
    "solver",
    "plan/Leg objects",
    "contacts",
    "game loop",
    "decisions",
    "recorder",
    "SimPy",
    "builtins/numpy/stdlib",
    "runner/io",
)
CATEGORIES = (SOLVER, LEGS, CONTACTS, LOOP, DECISIONS, RECORDER, SIMPY, LIB, RUNNER)

Func = tuple[str, int, str]
"""cProfile's key of a function: (file, line, name)."""

# ---------------------------------------------------------------------------------------------
# attribution of self time to categories
# ---------------------------------------------------------------------------------------------

LEG_FUNCTIONS = {
    ("model/defender_speed.py", "at_defender_speed"),
    ("engine/bodies.py", "segments"),
    ("engine/bodies.py", "bounding_box"),
    ("engine/bodies.py", "leg_geometry"),  # segments and bounding box in one pass
    ("engine/bodies.py", "shifted_geometry"),  # a plan's legs shifted to the clock, with their geometry
    ("engine/bodies.py", "pos"),  # Defender.pos walks the Leg list (Intruder.pos is one line: counted here too)
    ("engine/game.py", "commit"),  # shifts the plan's legs to the clock
    ("engine/game.py", "set_legs"),  # installs legs, segments and box, marks every pair stale
    ("engine/game.py", "_go_idle"),
}
"""Functions whose work is building, shifting or walking `Leg` objects (besides `Leg`'s own methods)."""

CONTACT_FUNCTIONS = {("engine/game.py", "_pair_event")}
DECISION_FUNCTIONS = {
    ("engine/game.py", name)
    for name in ("_epoch", "_candidates", "_views", "_choose", "solve", "_commit_choice", "_first_rule")
}  # before the decisions moved to engine/epochs.py (categorised by module)
COMPREHENSIONS = {"<listcomp>", "<genexpr>", "<dictcomp>", "<setcomp>", "<lambda>"}
SOLVER_FUNCTIONS = {("engine/game.py", "_solve"), ("engine/game.py", "solve")}  # the engine's wrapper around one solve

SHARED_MODEL = {
    ("model/geometry.py", name)
    for name in (
        "classify_contact",
        "apollonius_circle",
        "capture_point",
        "capture_duration",
        "_centre_direction",
        "first_contact_time",
        "exit_time",
        "relative_leg_time",
        "straight_is_safe",
    )
}
"""Model helpers called by both the solver and the contact rules: charged to their callers."""


def _tdsim_path(filename: str) -> str | None:
    """``engine/game.py`` for a file of the tdsim package, else None."""
    norm = filename.replace("\\", "/")
    k = norm.rfind("/tdsim/")
    return norm[k + len("/tdsim/") :] if k >= 0 else None


def _dataclass_module(filename: str) -> tuple[str, str] | None:
    """(module path, class) of a renamed dataclass method (`rename_dataclass_code`)."""
    if not filename.startswith("<dataclass "):
        return None
    dotted = filename[len("<dataclass ") : -1]
    module, _, cls = dotted.rpartition(".")
    return module.removeprefix("tdsim.").replace(".", "/") + ".py", cls


def category(func: Func) -> str | None:
    """The category of a function's self time; None: charge it to its callers (shared helpers)."""
    filename, _, name = func
    dc = _dataclass_module(filename)
    if dc is not None:
        module, cls = dc
        if cls == "Leg":
            return LEGS
        return _module_category(module, name)
    if name in COMPREHENSIONS:
        return None  # a comprehension or lambda is its enclosing function's work
    if "/simpy/" in filename or filename.endswith("tdsim/engine/scheduling.py"):
        return SIMPY  # the engine's own lean SimPy tools (wake-ups, timers, the run loop) too
    if "/numba/" in filename:
        return SOLVER  # the dispatcher's Python side
    if "/pyarrow/" in filename or "/pandas/" in filename:
        return RUNNER
    rel = _tdsim_path(filename)
    if rel is None:
        return LIB  # builtins ("~"), numpy, the standard library (dataclasses.replace, ...), generated code
    if (rel, name) in SHARED_MODEL:
        return None
    return _module_category(rel, name)


def _module_category(rel: str, name: str) -> str:
    key = (rel, name)
    if key in LEG_FUNCTIONS or (rel == "model/engagement.py" and name in ("velocity", "position", "shifted")):
        return LEGS
    if key in CONTACT_FUNCTIONS or rel in ("engine/contacts.py", "engine/rules.py", "engine/intersection_contacts.py"):
        return CONTACTS
    if rel == "model/apollonius_intersection.py":
        return CONTACTS
    if key in SOLVER_FUNCTIONS or rel.startswith("model/"):
        return SOLVER
    if key in DECISION_FUNCTIONS or rel.startswith("strategies/"):
        return DECISIONS
    if rel in ("engine/decisions.py", "engine/assignment.py", "engine/epochs.py"):
        return DECISIONS
    if rel in ("engine/recorder.py", "engine/schema.py"):
        return RECORDER
    if rel.startswith("io/") or rel.startswith("analysis/"):
        return RUNNER
    return LOOP  # engine/game.py, bodies.py (intruders), specification, lockstep


def rename_dataclass_code() -> None:
    """Give the generated methods of tdsim's dataclasses and named tuples (file ``<string>``) a file
    name naming their class, so cProfile tells `Leg.__new__` from `Engagement.__init__`. Only the
    name changes."""
    for modname, module in list(sys.modules.items()):
        if not modname.startswith("tdsim.") or module is None:
            continue
        for obj in vars(module).values():
            if not isinstance(obj, type) or obj.__module__ != modname:
                continue
            if not (hasattr(obj, "__dataclass_fields__") or (issubclass(obj, tuple) and hasattr(obj, "_fields"))):
                continue
            for attr in vars(obj).values():
                fn = getattr(attr, "__func__", attr)  # a named tuple's __new__ is a staticmethod
                code = getattr(fn, "__code__", None)
                if code is not None and code.co_filename == "<string>":
                    # a named tuple's __new__ is an eval'd lambda: cProfile would call it <lambda>
                    name = fn.__name__ if code.co_name == "<lambda>" else code.co_name
                    fn.__code__ = code.replace(co_filename=f"<dataclass {modname}.{obj.__qualname__}>", co_name=name)


class Profile:
    """One cProfile run's self times, by function and by category."""

    def __init__(self, stats: pstats.Stats):
        self.raw: dict[Func, tuple[int, int, float, float, dict[Func, tuple[int, int, float, float]]]]
        self.raw = stats.stats  # type: ignore[attr-defined]
        self.total = sum(v[2] for v in self.raw.values())
        self._memo: dict[Func, dict[str, float]] = {}

    def shares(self, charge_lib: bool) -> dict[str, float]:
        """Self time per category as a fraction of all self time; shared helpers (and, with
        ``charge_lib``, builtins, numpy and the standard library) charged to their callers."""
        out: defaultdict[str, float] = defaultdict(float)
        for func, (_, _, tt, _, callers) in self.raw.items():
            cat = category(func)
            if cat is not None and not (charge_lib and cat == LIB):
                out[cat] += tt
                continue
            for c, part in self._charge(callers, tt, charge_lib, 0).items():
                out[c] += part
        return {c: out[c] / self.total for c in CATEGORIES}

    def _charge(
        self, callers: dict[Func, tuple[int, int, float, float]], tt: float, charge_lib: bool, depth: int
    ) -> dict[str, float]:
        """``tt`` split over the callers in proportion to the time each call site spent here."""
        weight = sum(v[2] for v in callers.values())
        if weight <= 0.0 or depth > 8:
            return {LIB: tt}
        out: defaultdict[str, float] = defaultdict(float)
        for caller, v in callers.items():
            part = tt * v[2] / weight
            cat = category(caller)
            if cat is not None and not (charge_lib and cat == LIB):
                out[cat] += part
            elif caller in self.raw:
                for c, p in self._charge(self.raw[caller][4], part, charge_lib, depth + 1).items():
                    out[c] += p
            else:
                out[LIB] += part
        return dict(out)

    def in_category(self, cat: str, n: int) -> list[tuple[Func, int, float]]:
        """The ``n`` functions of ``cat`` with the most self time: (function, calls, share of the category)."""
        rows = [(f, v[1], v[2]) for f, v in self.raw.items() if category(f) == cat]
        total = sum(r[2] for r in rows) or 1.0
        return [(f, c, t / total) for f, c, t in sorted(rows, key=lambda r: -r[2])[:n]]

    def calls(self, predicate: Callable[[Func], bool]) -> int:
        return sum(v[1] for f, v in self.raw.items() if predicate(f))

    def top(self, n: int) -> list[tuple[Func, int, float]]:
        """The ``n`` functions with the most self time: (function, calls, share of self time)."""
        rows = sorted(self.raw.items(), key=lambda kv: -kv[1][2])[:n]
        return [(f, v[1], v[2] / self.total) for f, v in rows]


TIMEOUT_LINE, INTERRUPTION_LINE, PROCESS_LINE = (
    simpy.events.Timeout.__init__.__code__.co_firstlineno,
    simpy.events.Interruption.__init__.__code__.co_firstlineno,
    simpy.events.Process.__init__.__code__.co_firstlineno,
)


def simpy_init(line: int) -> Callable[[Func], bool]:
    """Matches the ``__init__`` of the SimPy event class defined at ``line`` of simpy/events.py."""
    return lambda f: f[0].endswith("simpy/events.py") and f[1] == line and f[2] == "__init__"


def engine_timer(func: Func) -> bool:
    """Matches `tdsim.engine.scheduling.timer` (a SimPy timeout built without ``Timeout.__init__``)."""
    return func[0].endswith("tdsim/engine/scheduling.py") and func[2] == "timer"


def engine_wakeup(func: Func) -> bool:
    """Matches ``Wakeup.__init__`` (`tdsim.engine.scheduling`: a wake-up delivered as a value, not an interrupt)."""
    return func[0].endswith("tdsim/engine/scheduling.py") and func[2] == "__init__"


def is_leg_init(func: Func) -> bool:
    return func[0].endswith(".Leg>") and func[2] in ("__init__", "__new__")


def short_name(func: Func) -> str:
    filename, line, name = func
    dc = _dataclass_module(filename)
    if dc is not None:
        return f"{dc[1]}.{name}"
    rel = _tdsim_path(filename)
    if rel is not None:
        return f"{rel}:{line}({name})"
    if filename == "~":
        return name
    k = filename.replace("\\", "/").find("/simpy/")
    return f"{filename[k + 1 :] if k >= 0 else Path(filename).name}:{line}({name})"


HEADS = {
    SOLVER: "solver",
    LEGS: "legs",
    CONTACTS: "contct",
    LOOP: "loop",
    DECISIONS: "decis",
    RECORDER: "record",
    SIMPY: "SimPy",
    LIB: "lib",
    RUNNER: "runner",
}


def header(cats: tuple[str, ...], width: int = 6) -> str:
    return " ".join(f"{HEADS[c]:>{width}}" for c in cats)


def row(values: dict[str, float], cats: tuple[str, ...], scale: float, width: int = 6, digits: int = 1) -> str:
    return " ".join(f"{scale * values[c]:{width}.{digits}f}" for c in cats)
