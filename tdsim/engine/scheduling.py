"""The game's use of SimPy's event queue, kept lean: wake-ups as values, timers, the run loop.

A `Wakeup` is scheduled like SimPy's interrupt (urgent, at the current instant, in the order sent)
and, when processed, moves the process off whatever it waits on exactly as an interrupt does; but
the process receives the cause as the value of its ``yield`` instead of an `simpy.Interrupt` thrown
into it, so no exception is built, thrown and caught per wake-up. A process that waits on events
whose own value is None (timeouts, the decision's ``answered``) tells the two apart by the value:
a wake-up's cause is never None. Whether a wake-up starts a new epoch is decided by the process on
delivery (the defender's version token, `tdsim.engine.game.Game`), as before.

`timer` is SimPy's timeout without its checks and calls (the game sets one per intruder event), and
`run_until` is ``env.run(until=...)`` with SimPy's step inlined: the same events in the same order,
the same clock at the end.
"""

from __future__ import annotations

from heapq import heappop, heappush
from typing import Any

from simpy import Environment
from simpy.events import NORMAL, PENDING, URGENT, Event, Process, Timeout

__all__ = ["Wakeup", "run_until", "timer"]


class Wakeup(Event):
    """Resume ``process`` at this instant with ``cause`` (not None) as the value of its current ``yield``.

    Sent to a process that is alive and not the active one (the caller checks); one that has ended by
    the time the wake-up is processed is left alone, as SimPy's interrupt leaves it."""

    __slots__ = ("process",)

    def __init__(self, process: Process, cause: Any) -> None:
        # Event.__init__ inlined, as simpy's own Interruption does
        self.env = process.env
        self.callbacks = [self._deliver]
        self._value = cause
        self._ok = True
        self.process = process
        self.env.schedule(self, URGENT)

    def _deliver(self, _event: Event) -> None:
        process = self.process
        if process._value is not PENDING:
            return
        # the process waits on its target: take it off, as an interrupt does, and resume it with the cause
        process._target.callbacks.remove(process._resume)
        process._resume(self)


def timer(env: Environment, delay: float) -> Timeout:
    """SimPy's ``env.timeout(delay)`` (value None), for a ``delay >= 0`` the caller guarantees."""
    event = Timeout.__new__(Timeout)
    event.env = env
    event.callbacks = []
    event._value = None
    event._delay = delay
    event._ok = True
    heappush(env._queue, (env._now + delay, NORMAL, next(env._eid), event))
    return event


def run_until(env: Environment, until: float) -> None:
    """``env.run(until=until)`` for a time ``until`` later than now: process every event before ``until``, in
    SimPy's order, then set the clock to ``until`` (an event failed and not defused raises, as SimPy's step does)."""
    at = float(until)
    if at <= env.now:
        raise ValueError(f"until ({at}) must be greater than the current simulation time")
    queue = env._queue
    while queue and queue[0][0] < at:
        env._now, _, _, event = heappop(queue)
        callbacks = event.callbacks
        event.callbacks = None  # type: ignore[assignment]  # processed, as SimPy marks it
        for callback in callbacks:
            callback(event)
        if not event._ok and not hasattr(event, "_defused"):
            exc = type(event._value)(*event._value.args)
            exc.__cause__ = event._value
            raise exc
    env._now = at
