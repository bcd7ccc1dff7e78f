"""Reuse across a sweep's cases (controllers.design_memo, the parsed base scenarios) changes
nothing: the table with reuse is the table without it, to the bit."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from bench.sweep import comparable, run_sweep
from controllers import design_memo
from controllers.closed_loop import lyapunov_p
from controllers.linear import zoh_discretize

# Four draws of the Monte Carlo's kind (aero, actuator, delay, sensor and turbulence seeds) on
# the 600-ft/s flying wing, both variants, 2-s flights: one design per variant, new draws.
DRAWS = """\
description: reuse test
base: {baseline: flying_wing_600_baseline, augmented: flying_wing_600_augmented}
set: {duration_s: 2, uncertainty.sensor.noise_std: [0.000873, 0.001745]}
random:
  samples: 4
  seed: 5
  ranges:
    plant.aero_scale.cm_alpha: [0.7, 1.3]
    plant.aero_scale.cm_q: [0.5, 1.5]
    plant.actuator.wn_rad_s: [30.0, 75.0]
    uncertainty.transport_delay_s: [0.0, 0.01]
    uncertainty.sensor.seed: [0, 1000]
    uncertainty.turbulence.severity: [-0.499, 3.499]
    uncertainty.turbulence.seed: [0, 1000]
  integer: [uncertainty.sensor.seed, uncertainty.turbulence.severity, uncertainty.turbulence.seed]
  step: {uncertainty.transport_delay_s: 0.0025}
"""


def test_the_sweep_table_with_reuse_is_the_table_without_it(tmp_path):
    path = tmp_path / "draws.yaml"
    path.write_text(DRAWS)
    with design_memo.reuse(False):
        fresh = run_sweep(path, tmp_path / "fresh", workers=1, progress=False)
    hits = zoh_discretize.hits
    reused = run_sweep(path, tmp_path / "reused", workers=1, progress=False)
    assert zoh_discretize.hits > hits              # the designs were reused
    assert set(fresh.table["status"]) <= {"ok", "departed"}
    pd.testing.assert_frame_equal(comparable(reused.table), comparable(fresh.table), check_exact=True)


def test_a_reused_result_is_a_copy_the_caller_may_change():
    A, B = np.array([[0.0, 1.0], [-4.0, -0.4]]), np.array([[0.0], [1.0]])
    first, _ = zoh_discretize(A, B, 0.01)
    first[:] = 0.0
    again, _ = zoh_discretize(A, B, 0.01)
    with design_memo.reuse(False):
        computed, _ = zoh_discretize(A, B, 0.01)
    np.testing.assert_array_equal(again, computed)
    assert np.any(again != 0.0)


def test_other_arguments_are_not_answered_from_the_memo():
    A = np.array([[0.0, 1.0], [-4.0, -0.4]])
    P1 = lyapunov_p(A, np.eye(2))
    P2 = lyapunov_p(A, 2.0 * np.eye(2))
    np.testing.assert_allclose(P2, 2.0 * P1)       # Lyapunov P is linear in Q
    assert not np.array_equal(zoh_discretize(A, A[:, :1], 0.01)[0], zoh_discretize(A, A[:, :1], 0.02)[0])


def test_an_argument_that_cannot_be_keyed_is_refused():
    with pytest.raises(TypeError, match="cannot key"):
        zoh_discretize(np.eye(2), np.eye(2), object())
