"""The lean event-queue tools against SimPy's own: the same events, in the same order, at the same times."""

from __future__ import annotations

from typing import Any

import pytest
import simpy
from hypothesis import given, settings
from hypothesis import strategies as st

from tdsim.engine.scheduling import Wakeup, run_until, timer

DELAYS = st.lists(st.lists(st.sampled_from([0.0, 0.25, 0.5, 1.0, 1.5]), min_size=1, max_size=6), min_size=1, max_size=5)


def _trace(delays: list[list[float]], lean: bool, horizon: float) -> tuple[list[tuple[float, int, int]], float]:
    """Processes sleeping on timeouts (SimPy's, or `timer`), each waking the next one at every step
    (an interrupt, or a `Wakeup`), run to ``horizon`` (``env.run``, or `run_until`)."""
    env = simpy.Environment()
    log: list[tuple[float, int, int]] = []
    procs: list[simpy.Process] = []

    def proc(k: int, mine: list[float]) -> Any:
        for step, delay in enumerate(mine):
            try:
                value = yield (timer(env, delay) if lean else env.timeout(delay))
                if value is not None:
                    log.append((env.now, k, -1))  # woken by a Wakeup
                    continue
            except simpy.Interrupt:
                log.append((env.now, k, -1))
                continue
            log.append((env.now, k, step))
            other = procs[(k + 1) % len(procs)]
            if other.is_alive and other is not env.active_process:
                if lean:
                    Wakeup(other, ("wake", k))
                else:
                    other.interrupt(("wake", k))

    procs.extend(env.process(proc(k, mine)) for k, mine in enumerate(delays))
    if lean:
        run_until(env, horizon)
    else:
        env.run(until=horizon)
    return log, env.now


@settings(max_examples=60, deadline=None)
@given(DELAYS, st.sampled_from([0.5, 1.0, 2.0, 10.0]))
def test_lean_tools_keep_simpy_order(delays: list[list[float]], horizon: float) -> None:
    assert _trace(delays, True, horizon) == _trace(delays, False, horizon)


def test_timer_is_queued_as_simpy_timeout() -> None:
    env = simpy.Environment()
    ours, theirs = timer(env, 1.5), env.timeout(1.5)
    (t_a, prio_a, _, ev_a), (t_b, prio_b, _, ev_b) = env._queue
    assert (t_a, prio_a, ev_a) == (t_b, prio_b, ours) and ev_b is theirs
    assert ours.value is None and ours.ok


def test_wakeup_is_the_value_of_the_wait_and_leaves_an_ended_process_alone() -> None:
    env = simpy.Environment()
    got: list[Any] = []

    def once() -> Any:
        got.append((yield env.event()))

    p = env.process(once())
    env.step()  # started: waits on an event that never fires
    Wakeup(p, ("first", 0))
    Wakeup(p, ("second", 0))  # processed after the process ended on the first
    env.run()
    assert got == [("first", 0)]
    assert not p.is_alive


def test_run_until_refuses_a_time_not_ahead() -> None:
    env = simpy.Environment()
    with pytest.raises(ValueError, match=r"until \(0\.0\) must be greater than the current simulation time"):
        run_until(env, 0.0)
