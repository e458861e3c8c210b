"""Boltzmann selection (Eq. 5): a distribution at any W, greedy as T -> 0, and the temperature schedule."""

from __future__ import annotations

import numpy as np
import pytest

from aerosurv_fdm.learn.boltzmann import greedy, probabilities, select, temperatures
from aerosurv_fdm.mission import LearnerConfig


def _p(w, t):
    out = np.empty(len(w))
    probabilities(np.asarray(w, float), t, out)
    return out


def test_probabilities_sum_to_one_and_follow_eq5():
    w = np.array([0.0, 10.0, -5.0, 30.0, 1.0])
    p = _p(w, 90.0)
    assert abs(p.sum() - 1.0) < 1e-12
    np.testing.assert_allclose(p, np.exp(w / 90.0) / np.exp(w / 90.0).sum())
    np.testing.assert_allclose(_p(np.zeros(5), 90.0), 0.2)


@pytest.mark.parametrize("scale", [1e6, 1e300, -1e300])
def test_huge_weights_stay_finite(scale):
    p = _p(np.array([1.0, 2.0, 3.0, 0.5, 2.5]) * scale, 90.0)
    assert np.all(np.isfinite(p)) and abs(p.sum() - 1.0) < 1e-12


def test_low_temperature_is_greedy():
    w = np.array([0.3, 0.1, 0.35, 0.2, 0.34])
    assert _p(w, 1e-4)[2] > 1 - 1e-12
    assert greedy(w) == 2 and greedy(np.array([1.0, 1.0])) == 0
    scratch = np.empty(5)
    assert all(select(w, 0.0, u, scratch) == 2 for u in (0.0, 0.5, 0.999))


def test_select_draws_with_the_probabilities():
    w = np.array([0.0, 50.0, -50.0, 100.0, 10.0])
    scratch = np.empty(5)
    u = np.random.default_rng(0).random(200_000)
    counts = np.bincount([select(w, 90.0, x, scratch) for x in u], minlength=5) / len(u)
    np.testing.assert_allclose(counts, _p(w, 90.0), atol=4e-3)


def test_temperature_schedules():
    assert np.all(temperatures(LearnerConfig(), 0, 3, 10) == 90.0)
    lin = LearnerConfig(schedule="linear", temperature_final=10.0)
    np.testing.assert_allclose(temperatures(lin, 0, 3, 3), [90.0, 50.0, 10.0])
    exp = LearnerConfig(schedule="exponential", temperature_final=10.0)
    np.testing.assert_allclose(temperatures(exp, 1, 2, 3), [30.0, 10.0])
