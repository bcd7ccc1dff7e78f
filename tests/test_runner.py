"""The runner flies any controller that implements the small interface, not only the
bench's compiled linear controllers."""

import numpy as np

from bench.config.command_signals import CommandVector, square_wave
from bench.sim.plants.simple import simple_plant
from bench.sim.runner import run_closed_loop
from controllers.interface import Controller


class ProportionalPlusRate(Controller):
    """u = 6 (y_c - x1) - 3 x2 + y_c: written in plain Python, as a user would."""

    n_commands = n_controls = n_plant_inputs = 1

    def __init__(self):
        self.signals = np.zeros(len(self.signal_names))
        self._u = np.zeros(1)

    def reset(self, x, y_c):
        self.signals[:] = 0.0

    def update(self, x, y_c, y_c_dot):
        self._u[0] = 6.0 * (y_c[0] - x[0]) - 3.0 * x[1] + y_c[0]
        self.signals[self.signal_names.index("u")] = self._u[0]
        return self._u


def test_a_python_controller_flies_and_logs_its_signals():
    plant = simple_plant(0.01, true_plant=False)
    command = CommandVector((square_wave(1.0, 1.0, 20.0, 30.0, 2.0),))
    result = run_closed_loop(plant, ProportionalPlusRate(), command, 30.0)
    y, u = result.column("y"), result.column("u")
    x1, x2, y_c = result.column("x1"), result.column("x2"), result.column("y_cmd")
    np.testing.assert_allclose(u, 6.0 * (y_c - x1) - 3.0 * x2 + y_c, atol=1e-12)
    # the nominal plant's DC gain with this loop is 7/7 = 1: y settles on the command
    settled = (result.column("time_s") > 8.0) & (result.column("time_s") < 11.0)
    np.testing.assert_allclose(y[settled], 1.0, atol=0.01)


def test_a_ctrl_c_keeps_the_rows_flown_whole_and_drops_the_one_being_written():
    """KeyboardInterrupt in the plant step of row 100 (rows 0-100 are logged, the step
    that would start row 101 is under way): the result keeps rows 0-99 and says it was
    interrupted; no kept row holds a sample that was never written."""
    plant = simple_plant(0.01, true_plant=False)
    step, calls = plant.step, []

    def step_then_stop(u):
        calls.append(1)
        if len(calls) == 101:
            raise KeyboardInterrupt
        return step(u)

    plant.step = step_then_stop
    command = CommandVector((square_wave(1.0, 1.0, 20.0, 30.0, 2.0),))
    result = run_closed_loop(plant, ProportionalPlusRate(), command, 30.0, compiled=False)
    assert result.interrupted and not result.departed
    assert result.data.shape[0] == 100
    assert np.isfinite(result.data).all()
    np.testing.assert_allclose(result.column("time_s"), np.arange(100) * 0.01)
