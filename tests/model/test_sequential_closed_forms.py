"""The sequential-arrivals closed forms (tdsim.model.sequential) against the two-state chain itself:
exact enumeration of all 2^N capture/breach paths for small N, and a Monte Carlo of the chain."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from tdsim.model import geometry as geo
from tdsim.model import sequential as seq
from tdsim.model.params import GameParams

FIG5 = GameParams(target_radius=5, sensing_radius=1, tsr_width=10, speed_ratio=0.8)


def enumerate_chain(p: float, n: int) -> float:
    """E[captures] over all 2^n outcome paths of the chain (1 = capture), first game from the centre."""
    total = 0.0
    for path in itertools.product((0, 1), repeat=n):
        prob, on_circle = 1.0, False
        for captured in path:
            chance = p if on_circle else 1.0
            prob *= chance if captured else 1.0 - chance
            on_circle = bool(captured)
        total += prob * sum(path)
    return total


@pytest.mark.parametrize("p", [0.0, 0.1, 0.5, 0.6389435320791844, 0.97, 1.0])
@pytest.mark.parametrize("n", [1, 2, 3, 5, 8, 12])
def test_closed_form_equals_exact_enumeration(p: float, n: int) -> None:
    assert seq.expected_captures(p, n) == pytest.approx(enumerate_chain(p, n), rel=1e-12, abs=1e-12)
    assert seq.expected_percentage(p, n) == pytest.approx(100 * enumerate_chain(p, n) / n, rel=1e-12)


def test_small_counts_by_hand() -> None:
    for p in (0.0, 0.3, 1.0):
        assert seq.expected_percentage(p, 1) == pytest.approx(100.0)
        assert seq.expected_percentage(p, 2) == pytest.approx(50.0 * (1 + p))
    # p = 0: capture, breach, capture, ...: ceil(n/2) captures
    assert seq.expected_captures(0.0, 7) == pytest.approx(4.0)
    assert seq.expected_captures(1.0, 7) == pytest.approx(7.0)


def test_per_game_probabilities_sum_to_expected_captures() -> None:
    p = 0.42
    per_game = [(1.0 - (p - 1.0) ** k) / (2.0 - p) for k in range(1, 31)]  # P(capture in game k), the chain's
    assert per_game[0] == pytest.approx(1.0)
    assert sum(per_game) == pytest.approx(seq.expected_captures(p, 30), rel=1e-13)


def test_infinite_limit() -> None:
    for p in (0.0, 0.25, 0.9):
        assert seq.expected_percentage_infinite(p) == pytest.approx(100 / (2 - p))
        assert seq.expected_percentage(p, 10**6) == pytest.approx(seq.expected_percentage_infinite(p), rel=1e-5)


def test_monte_carlo_of_the_chain() -> None:
    """20,000 chains of 20 games: the mean percentage is within 4 standard errors of eq. 13."""
    p, n, reps = 0.6389435320791844, 20, 20000
    rng = np.random.default_rng(16)
    u = rng.random((reps, n))
    captures = np.zeros(reps)
    on_circle = np.zeros(reps, dtype=bool)
    for k in range(n):
        got = np.where(on_circle, u[:, k] < p, True)
        captures += got
        on_circle = got
    pct = 100 * captures / n
    se = pct.std(ddof=1) / math.sqrt(reps)
    assert abs(pct.mean() - seq.expected_percentage(p, n)) < 4 * se


def test_capture_probability_fig5() -> None:
    t = geo.max_angular_separation(FIG5, FIG5.capture_radius, FIG5.spawn_radius)
    assert t is not None
    assert seq.capture_probability(FIG5) == pytest.approx(t / math.pi, rel=1e-15)
    assert 0.6 < seq.capture_probability(FIG5) < 0.7


def test_assumption() -> None:
    a = seq.sequential_assumption(FIG5)
    assert a["holds"] and a["capture_from_centre"] and a["back_in_time"] and a["reaches_centre"]
    # a wide capture circle and a narrow TSR: after a breach the defender is still at
    # r_c - rho_T/nu = 18.33 - 5.625, far outside the guaranteed radius 0.625
    bad = seq.sequential_assumption(
        GameParams(target_radius=5, sensing_radius=3, tsr_width=4.5, speed_ratio=0.8, check_assumption=False)
    )
    assert bad["capture_from_centre"] and not bad["back_in_time"] and not bad["holds"]
    # rho_T < nu r_T: not even the centre captures every spawn
    worse = seq.sequential_assumption(GameParams(10, 1, 5, 0.8, check_assumption=False))
    assert not worse["capture_from_centre"] and not worse["holds"]


def test_errors_name_the_value() -> None:
    with pytest.raises(ValueError, match="n=0"):
        seq.expected_percentage(0.5, 0)
    with pytest.raises(ValueError, match=r"p=1\.5"):
        seq.expected_percentage(1.5, 3)
    with pytest.raises(ValueError, match=r"2\.5"):
        seq.sequential_table(FIG5, [2.5])


def test_table() -> None:
    rows = seq.sequential_table(FIG5, [5, 20, math.inf])
    assert [r["n"] for r in rows] == [5.0, 20.0, math.inf]
    assert rows[0]["percentage"] > rows[1]["percentage"] > rows[2]["percentage"]


def test_cli_bound_sequential() -> None:
    from typer.testing import CliRunner

    from tdsim.cli import app

    args = ["bound", "--process", "sequential", "--target-radius", "5", "--tsr-width", "10", "--speed-ratio", "0.8"]
    res = CliRunner().invoke(app, [*args, "--counts", "5,200"])
    assert res.exit_code == 0, res.output
    lines = res.output.strip().splitlines()
    assert lines[0].split() == list(seq.SEQUENTIAL_COLUMNS)
    assert [ln.split()[0] for ln in lines[1:]] == ["5.0", "200.0", "inf"]
    assert float(lines[-1].split()[-1]) == pytest.approx(
        seq.expected_percentage_infinite(seq.capture_probability(FIG5)), abs=1e-6
    )
    bad = CliRunner().invoke(app, [*args, "--counts", "0"])
    assert bad.exit_code == 2 and "--counts='0'" in bad.output
    wrong = CliRunner().invoke(app, [*args, "--process", "batch"])
    assert wrong.exit_code == 2 and "--process='batch'" in wrong.output


def test_reexported_from_bounds() -> None:
    import tdsim.model.bounds as b

    assert b.expected_percentage is seq.expected_percentage
