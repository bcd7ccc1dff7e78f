"""The compiled flight loop (JSBSim called from compiled code) writes the same log as the
general Python loop through jsbsim's Python API, row for row, including how a run ends."""

import numpy as np
import pytest

from bench.flight.build import assemble
from bench.sim.plants import jsbsim_native
from bench.sim.plants.flying_wing import flying_wing_plant
from bench.sim.runner import run_closed_loop
from bench.config.scenario import load_scenario

CASES = {
    "wing, augmented, 600 ft/s": ("flying_wing_600_augmented", {"duration_s": 6.0}),
    "wing, baseline, 300 ft/s": ("flying_wing_300_baseline", {"duration_s": 6.0}),
    "wing, alpha bound": ("flying_wing_600_augmented", {"duration_s": 20.0,
                                                        "plant.departure.alpha_max_deg": 2.0}),
    "wing, q bound": ("flying_wing_300_augmented", {"duration_s": 20.0,
                                                    "plant.departure.q_max_deg_s": 1.0}),
    "wing, several chunks": ("flying_wing_600_baseline", {"duration_s": 12.0}),
    # a mapped JSBSim aircraft (the F-16: linear control map, bench actuator) in the same loop
    "F-16, augmented, second-order bench actuator": ("f16_600_augmented", {"duration_s": 5.0}),
    "F-16, baseline, 300 ft/s": ("f16_300_baseline", {"duration_s": 5.0}),
    "F-16, first-order bench actuator": ("f16_600_augmented", {
        "duration_s": 5.0, "plant.controls.elevator.actuator": {
            "type": "first_order", "time_constant_s": 0.05, "rate_limit_per_s": 0.5}}),
    "F-16, no bench actuator": ("f16_600_augmented", {"duration_s": 5.0,
                                                       "plant.controls.elevator.actuator": None}),
    "F-16, alpha bound": ("f16_600_augmented", {"duration_s": 20.0,
                                                 "plant.departure.alpha.max": 2.0}),
}

needs_native = pytest.mark.skipif(not jsbsim_native.available(),
                                  reason="JSBSim's C++ entry points are not usable here")


def _both(name, overrides):
    scenario, _ = load_scenario(name, overrides)
    parts = assemble(scenario)
    assert parts.plant.sampled_map().native() is not None       # the compiled loop flies it
    return [run_closed_loop(parts.plant, parts.controller, parts.command, scenario.duration_s,
                            compiled=c) for c in (True, False)]


@needs_native
@pytest.mark.parametrize("case", list(CASES))
def test_compiled_flight_loop_equals_the_python_loop(case):
    compiled, python = _both(*CASES[case])
    assert compiled.columns == python.columns
    np.testing.assert_array_equal(compiled.data, python.data)
    assert (compiled.departed, compiled.departure_time_s, compiled.departure_reason) == \
        (python.departed, python.departure_time_s, python.departure_reason)


@needs_native
def test_the_bound_cases_depart_on_their_bound():
    """The two ending cases above end as their names say (so the comparison covers them)."""
    assert _both(*CASES["wing, alpha bound"])[0].departure_reason.startswith("alpha ")
    assert "outside [-10, 2] deg" in _both(*CASES["wing, alpha bound"])[0].departure_reason
    assert _both(*CASES["wing, q bound"])[0].departure_reason.endswith("above 1 deg/s")
    assert _both(*CASES["F-16, alpha bound"])[0].departure_reason.startswith(
        "alpha: aero/alpha-deg = ")


@needs_native
def test_native_handles_read_what_the_python_api_reads():
    plant = flying_wing_plant(0.0025, 300.0, 5000.0)
    smap = plant.sampled_map()
    handles = smap.native()
    assert handles.reads.size == len(smap.reads) and handles.writes.size == 1
    assert len(set(handles.reads.tolist())) == len(smap.reads)           # one node each


def test_native_handles_refuse_objects_of_another_layout():
    """An object that is not a jsbsim wrapper of the measured size gets no address (and is
    never dereferenced)."""
    plant = flying_wing_plant(0.0025, 300.0, 5000.0)
    node = plant.node["alpha_rad"]

    class NotANode:
        def get_double_value(self):
            return node.get_double_value()

        def get_fully_qualified_name(self):
            return node.get_fully_qualified_name()

    assert jsbsim_native.native_handles(object(), (node,), ()) is None
    assert jsbsim_native.native_handles(plant.fdm, (NotANode(),), ()) is None


def test_switched_off_the_python_api_flies_the_same_log(monkeypatch):
    scenario, _ = load_scenario("flying_wing_600_augmented", {"duration_s": 3.0})
    parts = assemble(scenario)
    default = run_closed_loop(parts.plant, parts.controller, parts.command, 3.0)
    monkeypatch.setenv("BENCH_JSBSIM_NATIVE", "0")
    assert not jsbsim_native.available()
    assert parts.plant.sampled_map().native() is None
    off = run_closed_loop(parts.plant, parts.controller, parts.command, 3.0)
    np.testing.assert_array_equal(default.data, off.data)


def test_a_flying_wing_seen_through_uncertainty_is_flown_by_the_compiled_loop():
    """The compiled loop carries the delay as data (bench.sim.loop_uncertainty): the wrapped
    plant is flown by it, and its log carries the delayed command it flew (the equality
    with the general loop: tests/test_uncertain_compiled.py)."""
    from bench.sim.runner import _fly_python, _loop_for
    scenario, _ = load_scenario("flying_wing_600_augmented",
                                {"duration_s": 1.0, "uncertainty.transport_delay_s": 0.0075})
    parts = assemble(scenario)
    assert _loop_for(parts.plant, parts.controller, 401) is not _fly_python
    result = run_closed_loop(parts.plant, parts.controller, parts.command, 1.0)
    applied, commanded = result.column("u_applied"), result.column("elevon_cmd_dev_rad")
    np.testing.assert_array_equal(applied[3:], commanded[:-3])


def test_a_piecewise_control_map_is_flown_through_the_python_api():
    """The A-4's elevator map is piecewise linear, which the compiled loop does not take yet."""
    from bench.sim.plants.jsbsim import JSBSimPlant, JSBSimPlantConfig
    from bench.sim.plants.flying_wing import PROJECT_ROOT
    from bench.config.scenario import load_yaml_mapping
    mapping = load_yaml_mapping(PROJECT_ROOT / "scenarios" / "aircraft" / "a4.yaml")["plant"]
    plant = JSBSimPlant(JSBSimPlantConfig.model_validate(mapping), 0.0025)
    assert plant.sampled_map() is None
