"""The linearised short period against the nonlinear JSBSim model and against physics."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.signal as ss

from bench.sim.linearize import linearize, linearize_short_period
from bench.sim.plants.flying_wing import flying_wing_plant

DT_S = 1.0 / 400.0
ALT_FT = 5000.0


@pytest.fixture(scope="module")
def models():
    return {V: linearize_short_period(V, ALT_FT) for V in (300.0, 600.0)}


def test_linearisation_is_deterministic(models):
    again = linearize_short_period(300.0, ALT_FT)
    assert again == models[300.0]


@pytest.mark.parametrize("speed_fps", [300.0, 600.0])
def test_short_period_is_stable_with_negative_m_delta(models, speed_fps):
    m = models[speed_fps]
    assert m.m_alpha_per_s2 < 0 and m.m_q_per_s < 0 and m.m_delta_per_s2 < 0
    assert np.all(np.linalg.eigvals(m.A).real < 0)
    assert 0.3 < m.short_period_zeta < 0.9


def test_derivatives_scale_with_dynamic_pressure(models):
    lo, hi = models[300.0], models[600.0]
    qbar_ratio = hi.qbar_psf / lo.qbar_psf
    # Prandtl-Glauert is the upper bound of the lift-slope growth (a low-AR swept wing grows less).
    pg = math.sqrt(1 - lo.mach**2) / math.sqrt(1 - hi.mach**2)
    ratio_md = hi.m_delta_per_s2 / lo.m_delta_per_s2
    ratio_ma = hi.m_alpha_per_s2 / lo.m_alpha_per_s2
    assert qbar_ratio < ratio_md < qbar_ratio * pg
    assert qbar_ratio < ratio_ma < qbar_ratio * pg
    # Z/U0 and M_q scale with qbar/V = rho V / 2: x2 between 300 and 600 ft/s, times the CL_alpha growth
    for a, b in ((hi.z_alpha_over_u0_per_s, lo.z_alpha_over_u0_per_s),
                 (hi.m_q_per_s, lo.m_q_per_s), (hi.z_delta_over_u0_per_s, lo.z_delta_over_u0_per_s)):
        assert 2.0 < a / b < 2.0 * pg


def test_linear_model_predicts_small_doublet():
    p = flying_wing_plant(DT_S, 300.0, ALT_FT)
    m = linearize(p).short_period_derivatives()
    amp = math.radians(0.5)
    n = int(4.0 / DT_S)
    t = np.arange(n + 1) * DT_S
    alpha, q, pos = np.zeros(n + 1), np.zeros(n + 1), np.zeros(n + 1)
    pos[0] = p.fdm["fcs/elevon-pos-rad"] - p.control_trims[0]
    for k in range(n):
        cmd = amp if 0.5 <= t[k] < 1.5 else (-amp if 1.5 <= t[k] < 2.5 else 0.0)
        x = p.step(np.array([cmd]))
        alpha[k + 1], q[k + 1] = x
        pos[k + 1] = p.fdm["fcs/elevon-pos-rad"] - p.control_trims[0]
    sys = ss.StateSpace(m.A, m.B, np.eye(2), np.zeros((2, 1)))
    # the position written at step k acts over [t_k, t_k+1]: drive the model with it as a ZOH
    _, y, _ = ss.lsim(sys, np.r_[pos[1:], pos[-1]], t, interp=False)
    peak_alpha, peak_q = np.max(np.abs(alpha)), np.max(np.abs(q))
    assert np.max(np.abs(y[:, 0] - alpha)) < 0.05 * peak_alpha
    assert np.max(np.abs(y[:, 1] - q)) < 0.05 * peak_q
