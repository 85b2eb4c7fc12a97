"""Evaluation of outside policies (tdsim.studies.learned): per-trial capture fractions through the
environment, the same trials as `tdsim run`, and the paired difference with its interval."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tdsim.studies.learned import paired_comparison, policy_capture_fractions, rule_capture_fractions
from tests.envs.test_envs import scenario


def test_first_capturable_policy_is_earliest_breach_trial_by_trial() -> None:
    sc = scenario(replan="arrival")
    sc["run"]["horizon"] = 40
    trials = range(2)
    got = policy_capture_fractions(lambda obs, mask: int(np.flatnonzero(mask)[0]), sc, trials, seed=4)
    ref = rule_capture_fractions(sc, trials, seed=4)  # the scenario's strategy: earliest_breach
    assert got.tolist() == ref.tolist() and got.shape == (2,)
    idle = policy_capture_fractions(lambda obs, mask: len(mask) - 1, sc, trials, seed=4)
    cmp = paired_comparison(idle, ref)
    assert cmp.mean < 0 and cmp.losses >= 1 and cmp.wins == 0  # only the first-intruder rule captures


def test_paired_comparison_numbers_and_errors() -> None:
    a = np.array([0.5, 0.25, 0.75, 0.5])
    b = np.array([0.25, 0.25, 0.5, 0.75])
    cmp = paired_comparison(a, b)
    d = [0.25, 0.0, 0.25, -0.25]
    sd = math.sqrt(sum((x - 0.0625) ** 2 for x in d) / 3)
    assert (cmp.n, cmp.mean, cmp.wins, cmp.losses) == (4, 0.0625, 2, 1)
    assert cmp.sd == pytest.approx(sd, rel=1e-15) and cmp.ci95 == pytest.approx(1.96 * sd / 2, rel=1e-15)
    assert cmp.lo < cmp.mean < cmp.hi and "difference +0.0625" in str(cmp)
    with pytest.raises(ValueError, match=r"shapes \(4,\) and \(3,\)"):
        paired_comparison(a, b[:3])
