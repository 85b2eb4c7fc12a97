"""A defender's wake-up delivered as the value of its current wait, not as an interrupt.

A `Wakeup` is scheduled like SimPy's interrupt (urgent, at the current instant, in the order sent)
and, when processed, moves the process off whatever it waits on exactly as an interrupt does; but
the process receives the cause as the value of its ``yield`` instead of an `simpy.Interrupt` thrown
into it, so no exception is built, thrown and caught per wake-up. A process that waits on events
whose own value is None (timeouts, the decision's ``answered``) tells the two apart by the value:
a wake-up's cause is never None. Whether a wake-up starts a new epoch is decided by the process on
delivery (the defender's version token, `tdsim.engine.game.Game`), as before.
"""

from __future__ import annotations

from typing import Any

from simpy.events import PENDING, URGENT, Event, Process

__all__ = ["Wakeup"]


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
