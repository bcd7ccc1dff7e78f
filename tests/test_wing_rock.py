"""Wing rock (scenarios/wing_rock_*.yaml): MRAC with the true regressor recovers the
uncertainty's coefficients under persistent excitation, and its absolute-value terms are
the plant's own (|phi| p, |p| p)."""

import numpy as np
import pytest

from bench.flight.build import assemble
from bench.sim.runner import run_closed_loop
from bench.config.scenario import load_scenario

#: W of the scenario's p_dot = L_delta delta + W' [phi, p, |phi| p, |p| p, phi^3]; L_delta = 3
W = np.array([0.2314, 0.6918, -0.6245, 0.0095, 0.0214])
L_DELTA = 3.0


def test_mrac_with_the_true_regressor_recovers_the_coefficients():
    scenario, _ = load_scenario("wing_rock_mrac")
    parts = assemble(scenario)
    result = run_closed_loop(parts.plant, parts.controller, parts.command, scenario.duration_s)
    assert not result.departed
    theta = parts.controller.field("Theta")[:, 0]
    # u = u0 - Theta' Phi cancels L_delta (Delta/L_delta): Theta -> W / L_delta, the bias -> 0
    np.testing.assert_allclose(L_DELTA * theta[:5], W, atol=0.01)
    assert abs(theta[5]) < 0.01                             # (Theta starts at 0)


def test_the_plant_s_absolute_value_terms():
    """p_dot at phi = -0.5, p = -2, delta = 0: every term's sign from the formula."""
    from bench.flight.build import build_plant
    scenario, _ = load_scenario("wing_rock_baseline", {"plant.x0": [-0.5, -2.0]})
    plant = build_plant(scenario.plant, scenario.dt_s)
    out = np.zeros(len(plant.channel_names))
    plant.reset()
    plant.write_channels(out, np.zeros(1))
    phi, p = -0.5, -2.0
    expected = W @ [phi, p, abs(phi) * p, abs(p) * p, phi ** 3]
    assert out[plant.channel_names.index("delta_wing_rock")] == pytest.approx(expected, rel=1e-12)
