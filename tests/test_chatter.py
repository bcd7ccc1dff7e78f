"""The chatter measure: direction reversals per second, blind to floating-point noise."""

import numpy as np
import pytest

from bench.analysis.metrics import CHATTER_FLOOR_REL, reversals_per_s

DT = 1e-3


def test_a_sine_reverses_twice_per_period():
    t = np.arange(0.0, 10.0, DT)
    assert reversals_per_s(np.sin(2 * np.pi * 1.5 * t + 0.3), DT) == pytest.approx(3.0, abs=0.1)


def test_a_switching_signal_reverses_every_step():
    x = np.where(np.arange(1000) % 2 == 0, 1.0, -1.0)
    assert reversals_per_s(x, DT) == pytest.approx(998 / (999 * DT))


def test_rounding_noise_on_a_constant_is_not_chatter():
    """A constant with float64 rounding-level jitter (1e-15 relative) has no motion."""
    rng = np.random.default_rng(0)
    x = 3.0 * (1.0 + 1e-15 * rng.standard_normal(5000))
    assert 1e-15 < CHATTER_FLOOR_REL
    assert reversals_per_s(x, DT) == 0.0


def test_jitter_above_the_floor_counts():
    rng = np.random.default_rng(0)
    x = 3.0 * (1.0 + 1e-6 * rng.standard_normal(5000))
    assert reversals_per_s(x, DT) > 0.5 / DT     # random increments reverse about every other step


def test_a_departed_log_is_counted_up_to_its_first_non_finite_sample():
    x = np.where(np.arange(1000) % 2 == 0, 1.0, -1.0)
    x[500:] = np.nan
    assert reversals_per_s(x, DT) == pytest.approx(498 / (499 * DT))
