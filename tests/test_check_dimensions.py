"""bench.flight.build.check_dimensions: a plant, controller and command that do not fit are refused."""

from __future__ import annotations

import pytest

from bench.flight.build import assemble, build_plant, check_dimensions
from bench.config.scenario import load_scenario
from bench.sim.uncertainty import wrap_plant


@pytest.fixture(scope="module")
def parts():
    scenario, _ = load_scenario("simple_baseline", ["duration_s=1", "dt_s=0.01"])
    return scenario, assemble(scenario)


def test_the_assembled_parts_fly_one_step(parts):
    scenario, a = parts
    assert a.plant.dt_s == a.controller.dt_s == scenario.dt_s == 0.01
    check_dimensions(a.plant, a.controller, a.command)      # nothing to refuse


@pytest.mark.parametrize("plant_dt_s", [0.02, 0.01 + 1e-15])
def test_a_plant_stepping_at_another_dt_than_the_controller_is_refused(parts, plant_dt_s):
    scenario, a = parts
    other = build_plant(scenario.plant, plant_dt_s)
    with pytest.raises(ValueError) as info:
        check_dimensions(other, a.controller, a.command)
    assert str(info.value) == (f"the controller steps at dt_s = 0.01 s, the plant at dt_s = "
                               f"{plant_dt_s!r} s: both must fly the scenario's one dt_s")


def test_the_step_of_a_wrapped_plant_is_the_plant_s(parts):
    """The uncertainty wrapper flies its plant's step: a delayed plant at another dt is refused too."""
    scenario, a = parts
    delayed = wrap_plant(build_plant(scenario.plant, 0.02),
                         scenario.uncertainty.model_copy(update={"transport_delay_s": 0.04}))
    assert delayed is not a.plant and delayed.n_delay == 2
    with pytest.raises(ValueError, match=r"the plant at dt_s = 0\.02 s"):
        check_dimensions(delayed, a.controller, a.command)
