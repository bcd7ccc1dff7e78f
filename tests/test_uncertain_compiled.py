"""The compiled loops fly the uncertainty: logs equal to the general loop's (the reference).

Each kind of uncertainty alone and all of them together, on the flying wing (the sampled
JSBSim loop), on the F-16 mapping and on the simple example (the polynomial loop):
the same columns, values equal to rounding, a departure on the same row for the same
reason.  ``_loop_for`` is asserted to pick a compiled loop, so a silent fall-back to the
general loop would fail here.
"""

from __future__ import annotations

import numpy as np
import pytest

from bench.flight.build import assemble
from bench.sim.plants import jsbsim_native
from bench.sim.runner import _fly_python, _loop_for, run_closed_loop
from bench.config.scenario import load_scenario

#: Values of the two loops agree to this (absolute, in each column's units, and relative).
TOLERANCE = 1e-12

DELAY = {"uncertainty.transport_delay_s": 0.01}
GAIN = {"uncertainty.input_gain": 0.7}
NOISE = {"uncertainty.sensor.noise_std": [0.0009, 0.0017], "uncertainty.sensor.seed": 3}
BIAS = {"uncertainty.sensor.bias": [0.002, -0.001]}
TURBULENCE = {"uncertainty.turbulence.severity": 3, "uncertainty.turbulence.seed": 2}
GUST = {"uncertainty.gust.magnitude_fps": 20.0, "uncertainty.gust.start_s": 1.5}
ALL = {**DELAY, **GAIN, **NOISE, **BIAS, **TURBULENCE, **GUST}

needs_native = pytest.mark.skipif(not jsbsim_native.available(),
                                  reason="JSBSim's C++ entry points are not usable here")


def _both(name: str, overrides: dict):
    """(general loop, compiled loop) results of one scenario, each on freshly built parts."""
    scenario, _ = load_scenario(name, overrides)
    runs = []
    for compiled in (False, True):
        parts = assemble(scenario)
        if compiled:
            n = int(round(scenario.duration_s / scenario.dt_s)) + 1
            assert _loop_for(parts.plant, parts.controller, n) is not _fly_python
        runs.append(run_closed_loop(parts.plant, parts.controller, parts.command, scenario.duration_s,
                                    compiled=compiled))
    return runs


def _assert_same(ref, got):
    assert got.columns == ref.columns
    assert got.data.shape == ref.data.shape
    np.testing.assert_allclose(got.data, ref.data, rtol=TOLERANCE, atol=TOLERANCE)
    assert (got.departed, got.departure_time_s, got.departure_reason) == \
        (ref.departed, ref.departure_time_s, ref.departure_reason)


@needs_native
@pytest.mark.parametrize("overrides", [DELAY, GAIN, NOISE, BIAS, TURBULENCE, GUST, ALL],
                         ids=["delay", "gain", "noise", "bias", "turbulence", "gust", "all"])
def test_the_sampled_loop_flies_each_uncertainty_as_the_general_loop_does(overrides):
    ref, got = _both("flying_wing_600_augmented", {"duration_s": 4.0, **overrides})
    _assert_same(ref, got)
    assert not ref.departed


@needs_native
def test_the_sampled_loop_departs_on_the_same_row_with_uncertainty():
    # the gust pitches the wing past a tightened |q| bound, after it starts
    ref, got = _both("flying_wing_600_baseline", {"duration_s": 6.0, **ALL,
                                                  "plant.departure.q_max_deg_s": 3.0})
    assert ref.departed and ref.departure_time_s > GUST["uncertainty.gust.start_s"]
    _assert_same(ref, got)


@needs_native
def test_the_f16_mapping_flies_every_uncertainty_on_the_sampled_loop():
    ref, got = _both("f16_600_augmented", {"duration_s": 3.0, **ALL,
                                           "uncertainty.sensor.noise_std": [0.0009, 0.0017],
                                           "uncertainty.sensor.bias": [0.002, -0.001]})
    _assert_same(ref, got)


@pytest.mark.parametrize("overrides", [DELAY, GAIN, NOISE, BIAS, {**DELAY, **GAIN, **NOISE, **BIAS}],
                         ids=["delay", "gain", "noise", "bias", "all"])
def test_the_polynomial_loop_flies_each_uncertainty_as_the_general_loop_does(overrides):
    over = {"duration_s": 10.0, **overrides}
    if "uncertainty.transport_delay_s" in over:
        over["uncertainty.transport_delay_s"] = 0.005
    ref, got = _both("simple_augmented", over)
    _assert_same(ref, got)


def test_the_polynomial_loop_departs_on_the_same_row_with_uncertainty():
    ref, got = _both("simple_augmented", {"duration_s": 10.0, **NOISE, "uncertainty.input_gain": 40.0,
                                          "uncertainty.transport_delay_s": 0.05})
    assert ref.departed
    _assert_same(ref, got)
