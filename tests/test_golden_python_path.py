"""The golden set on the pure-Python solver path: the stored fingerprints (made on the compiled path)
must come out to the last bit there too, so "bit-identical on either path" is tested, not claimed.

The pure-Python path runs the solver's own functions interpreted (each kernel's plain function), so
this checks numba's semantics against Python's on every solve of the cases. The cheapest cases that
still reach every kind of solve (a short and a long period, the Eq. (8) planner, replanning at
arrivals, the other engine options).
"""

from __future__ import annotations

import pytest
from numba.core.registry import CPUDispatcher

from tdsim.model import jit
from tdsim.model.solver import solve
from tests.golden.cases import CASES, Case, play
from tests.test_golden import _compare

CHEAP = ("periodic-T1", "periodic-T14", "eq8-T2", "replan-arrival-T3", "other-options-T2")
BY_NAME = {case.name: case for case in CASES}


@pytest.mark.parametrize("name", CHEAP)
def test_golden_case_on_the_python_path(name: str) -> None:
    case: Case = BY_NAME[name]
    calls: list[object] = []
    with jit.solver_path(False):
        kernel = solve.solve
        assert not isinstance(kernel, CPUDispatcher)  # the plain function, and so are its callees

        def spy(*args: object) -> object:
            calls.append(args)
            return kernel(*args)

        solve.solve = spy  # restored inside the block: leaving it rebinds the kernels to the compiled path
        try:
            results = play(case, lockstep=True)  # lockstep and alone give the same tables (tests/test_golden.py)
        finally:
            solve.solve = kernel
    assert calls  # the interpreted solver answered the solves
    _compare(case, results)
