"""The whole-loop compiled run of a polynomial plant writes the same log as the general
Python loop, row for row, including how a run ends."""

import numpy as np
import pytest

from bench.flight.build import assemble
from bench.sim.compiled_loop import compiles_whole_loop
from bench.sim.runner import run_closed_loop
from bench.config.scenario import load_scenario

CASES = {
    "augmented": ("simple_augmented", {"duration_s": 12.0}),
    "baseline": ("simple_baseline", {"duration_s": 12.0}),
    "departs": ("simple_baseline", {"duration_s": 12.0, "plant.state_bound": 1.5}),
    "non-finite control": ("simple_baseline", {"duration_s": 2.0, "plant.x0": [1e308, 1e308],
                                               "plant.state_bound": 1.7e308}),
    "several chunks": ("simple_augmented", {"duration_s": 45.0}),
    "two outputs, two controls": ("two_axis_augmented", {"duration_s": 5.0}),
}


def _both(name, overrides):
    scenario, _ = load_scenario(name, overrides)
    parts = assemble(scenario)
    assert compiles_whole_loop(parts.plant, parts.controller)
    runs = [run_closed_loop(parts.plant, parts.controller, parts.command, scenario.duration_s,
                            compiled=c) for c in (True, False)]
    return runs


@pytest.mark.parametrize("case", list(CASES))
def test_compiled_loop_equals_the_python_loop(case):
    compiled, python = _both(*CASES[case])
    assert compiled.columns == python.columns
    np.testing.assert_array_equal(compiled.data, python.data)
    assert (compiled.departed, compiled.departure_time_s, compiled.departure_reason) == \
        (python.departed, python.departure_time_s, python.departure_reason)


def test_the_departing_cases_do_depart():
    """The two ending cases above end as their names say (so the comparison covers them)."""
    assert _both(*CASES["departs"])[0].departure_reason == "|x| exceeded 1.5"
    assert _both(*CASES["non-finite control"])[0].departure_reason == "non-finite control"
