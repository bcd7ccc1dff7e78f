"""The flight example's linear analysis, checked against independent facts of the aircraft."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from bench.flight.build import design_derivatives
from bench.analysis.flight_analysis import loop_margins
from controllers.alpha_autopilot import AlphaLoopDesign, PitchRateInversion

WN_ACT, ZETA_ACT = 50.0, 0.7            # the shipped elevon actuator


@pytest.fixture(scope="module")
def design300():
    d = design_derivatives(300.0, 5000.0)
    design = AlphaLoopDesign(d, 3.0, 0.7)
    return d, design, PitchRateInversion(d, design.tau_q_s)


def _scaled_elevon(d, k):
    return dataclasses.replace(d, z_delta_over_u0_per_s=k * d.z_delta_over_u0_per_s,
                               m_delta_per_s2=k * d.m_delta_per_s2)


def test_the_design_point_loop_is_stable_with_positive_margins(design300):
    d, design, inv = design300
    m = loop_margins(d, design, inv, WN_ACT, ZETA_ACT)
    assert m["linear_closed_loop_stable"] and m["gain_margin_db"] > 0 and m["phase_margin_deg"] > 0


def test_the_gain_margin_is_the_elevon_effectiveness_factor_that_destabilises(design300):
    """Sign convention: the loop is broken at the elevon command, so multiplying the elevon's
    effectiveness by 10^(GM/20) must put the closed loop on the stability boundary, and a
    little less must leave it stable."""
    d, design, inv = design300
    k = 10 ** (loop_margins(d, design, inv, WN_ACT, ZETA_ACT)["gain_margin_db"] / 20.0)
    at = loop_margins(_scaled_elevon(d, k), design, inv, WN_ACT, ZETA_ACT)
    below = loop_margins(_scaled_elevon(d, 0.9 * k), design, inv, WN_ACT, ZETA_ACT)
    # on the boundary: the least-damped pole's real part is ~0 next to its ~15-rad/s frequency
    assert abs(at["max_closed_loop_real_part_per_s"]) < 1e-3 * at["phase_crossover_rad_s"]
    assert below["linear_closed_loop_stable"]


@pytest.mark.parametrize("delay_s", [0.001, 0.03, 0.08])
def test_a_transport_delay_takes_phase_w_tau_and_moves_the_phase_crossover(design300, delay_s):
    """The delayed loop's margins against ``L(jw) e^(-j w tau)`` evaluated exactly: the gain
    crossover stays, the phase margin loses ``w_gc tau``, and at the new phase crossover the
    exact delayed loop is at -180 deg with the reported gain margin (so the Pade
    approximant that computes them is not what is measured)."""
    import control
    from bench.analysis.flight_analysis import baseline_loop
    d, design, inv = design300
    free = loop_margins(d, design, inv, WN_ACT, ZETA_ACT)
    m = loop_margins(d, design, inv, WN_ACT, ZETA_ACT, transport_delay_s=delay_s)
    assert m["transport_delay_s"] == delay_s
    w_gc, w_pc = m["gain_crossover_rad_s"], m["phase_crossover_rad_s"]
    assert w_gc == pytest.approx(free["gain_crossover_rad_s"], rel=1e-9)
    assert m["phase_margin_deg"] == pytest.approx(free["phase_margin_deg"] - np.degrees(w_gc * delay_s),
                                                  abs=1e-6)
    L, _, _ = baseline_loop(d, design, inv, WN_ACT, ZETA_ACT)
    h = complex(np.squeeze(control.frequency_response(L, [w_pc]).complex)) * np.exp(-1j * w_pc * delay_s)
    assert abs(np.degrees(np.angle(h))) == pytest.approx(180.0, abs=1e-5)
    assert -20 * np.log10(abs(h)) == pytest.approx(m["gain_margin_db"], abs=1e-6)
    assert w_pc < free["phase_crossover_rad_s"] and m["gain_margin_db"] < free["gain_margin_db"]


def test_reversed_elevon_makes_the_loop_unstable(design300):
    """Positive feedback where the design expects negative: the margins' sign convention
    must call it unstable."""
    d, design, inv = design300
    assert not loop_margins(_scaled_elevon(d, -1.0), design, inv, WN_ACT, ZETA_ACT)["linear_closed_loop_stable"]


def test_the_flying_wing_linearisation_matches_jsbsims_fglinearization():
    """The bench's central differences (bench/sim/linearize.py) against JSBSim's own FGLinearization
    at the same trim point: the short-period block [alpha, q] agrees to 1e-4 relative (two
    finite-difference schemes with different steps; tests/test_jsbsim_plant.py finds 1e-5 on
    the F-16)."""
    import jsbsim
    from bench.sim.linearize import FG_STATE_NAMES, LINEARIZE_DT_S, linearize
    from bench.sim.plants.flying_wing import flying_wing_plant
    ours = linearize(flying_wing_plant(LINEARIZE_DT_S, 300.0, 5000.0))
    plant = flying_wing_plant(LINEARIZE_DT_S, 300.0, 5000.0)      # FGLinearization leaves dt at 0
    lin = jsbsim.FGLinearization(plant.fdm)
    names = tuple(lin.x_names)
    idx = [names.index(n) for n in FG_STATE_NAMES]
    A_fg = np.array(lin.system_matrix)[np.ix_(idx, idx)]
    np.testing.assert_allclose(ours.A[1:3, 1:3], A_fg[1:3, 1:3], rtol=1e-4)


def test_an_unstable_plant_has_a_lower_gain_margin_where_less_gain_destabilises():
    """P = 1/(s - 1) closed by K = -4 (L = 4/(s - 1), closed-loop pole -3): any gain below
    1/4 at the plant input leaves the pole in the right half plane, a lower margin of
    20 log10(1/4) = -12.04 dB at the phase crossover w = 0; no gain above 1 destabilises."""
    import control
    from bench.analysis.flight_analysis import margins_of_loop
    m = margins_of_loop(control.ss(control.tf([1.0], [1.0, -1.0])), control.ss([], [], [], [[-4.0]]))
    assert m["linear_closed_loop_stable"] and m["gain_margin_db"] is None
    assert m["gain_margin_down_db"] == pytest.approx(20.0 * np.log10(0.25), abs=1e-9)
    assert m["gain_margin_down_crossover_rad_s"] == pytest.approx(0.0, abs=1e-9)


def test_the_design_point_loop_has_no_lower_gain_margin(design300):
    """The wing's short period is stable: no gain reduction destabilises its loop."""
    d, design, inv = design300
    m = loop_margins(d, design, inv, WN_ACT, ZETA_ACT)
    assert m["gain_margin_down_db"] is None and m["gain_margin_db"] > 0
