"""The paper's simple example: the nominal plant (Eq. 35) and the true plant (Eq. 38).

States ``x = [x1, x2]`` (position, velocity; dimensionless as in the paper),
one control ``u``, controlled output ``y = x1``.

Nominal plant, Eq. (35)::

    x1_dot = x2,   x2_dot = -x1 - 2 x2 + u

True plant, Eq. (38) (unstable, with a limit cycle)::

    x1_dot = x2,   x2_dot = -x1 + 2 x2 - x1^2 x2 + u/2

so that, written as Eq. (3), the model error is Eq. (39):
``Delta(x, u) = 4 x2 - x1^2 x2 - u/2``.

Integration: classical fourth-order Runge-Kutta at the fixed step ``dt_s`` with
``u`` held over the step (the controller's zero-order hold).  RK4's local error
is O(dt^5) in the smooth vector field; the step the controller's robustifying
term needs for stability (READING.md: dt <= 0.002) is far below the plant's own
time scales (~1 s), so the plant integration error is negligible next to the
sampled-control effects being studied.
"""

from __future__ import annotations

import numba
import numpy as np

from bench.plant import Plant

#: Design model of Eq. (35): x_dot = A x + B u, y = C1 x.
A_NOMINAL = np.array([[0.0, 1.0], [-1.0, -2.0]])
B_NOMINAL = np.array([[0.0], [1.0]])
C1_NOMINAL = np.array([[1.0, 0.0]])


@numba.njit(cache=True)
def dynamics(x, u, true_plant):
    """Eq. (38) when ``true_plant`` else Eq. (35)."""
    if true_plant:
        return np.array([x[1], -x[0] + 2.0 * x[1] - x[0] * x[0] * x[1] + 0.5 * u])
    return np.array([x[1], -x[0] - 2.0 * x[1] + u])


def model_error(x: np.ndarray, u: float) -> float:
    """Eq. (39): ``Delta(x, u)`` of the true plant relative to Eq. (35)."""
    return 4.0 * x[1] - x[0] * x[0] * x[1] - 0.5 * u


#: Control Jacobians df/du of the two plants (Eq. 25 uses the true one).
F_U = {"simple_nominal": np.array([[0.0], [1.0]]), "simple_true": np.array([[0.0], [0.5]])}


@numba.njit(cache=True)
def rk4_step(x, u, dt, true_plant):
    """One classical Runge-Kutta step of :func:`dynamics` with ``u`` held."""
    k1 = dynamics(x, u, true_plant)
    k2 = dynamics(x + 0.5 * dt * k1, u, true_plant)
    k3 = dynamics(x + 0.5 * dt * k2, u, true_plant)
    k4 = dynamics(x + dt * k3, u, true_plant)
    return x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


class SimplePlant(Plant):
    """The nominal (``true_plant=False``) or true (``True``) plant of the simple example.

    Parameters
    ----------
    dt_s : float
        Step, seconds.
    true_plant : bool
        Fly Eq. (38) instead of Eq. (35).
    x0 : sequence of 2 floats
        Initial state.
    state_bound : float
        The run departs when ``|x1|`` or ``|x2|`` exceeds this (or a state is not finite).
    """

    n_states, n_controls, n_outputs = 2, 1, 1
    channel_names = ("x1", "x2", "delta")
    output_labels = ("x1",)
    output_display = (("x1", 1.0),)

    def __init__(self, dt_s: float, true_plant: bool, x0=(0.0, 0.0), state_bound: float = 100.0):
        self.dt_s = float(dt_s)
        self.true_plant = bool(true_plant)
        self._x0 = np.asarray(x0, dtype=float)
        self.state_bound = float(state_bound)
        self.x = self._x0.copy()
        self._y = np.zeros(1)

    @property
    def kind(self) -> str:
        return "simple_true" if self.true_plant else "simple_nominal"

    def reset(self) -> np.ndarray:
        self.x = self._x0.copy()
        return self.x

    def step(self, u: np.ndarray) -> np.ndarray:
        self.x = rk4_step(self.x, u[0], self.dt_s, self.true_plant)
        return self.x

    def output(self) -> np.ndarray:
        self._y[0] = self.x[0]
        return self._y

    def write_channels(self, out: np.ndarray, u: np.ndarray) -> None:
        out[0] = self.x[0]
        out[1] = self.x[1]
        out[2] = model_error(self.x, float(u[0])) if self.true_plant else 0.0

    def departure(self) -> str | None:
        x1, x2 = self.x[0], self.x[1]
        if abs(x1) <= self.state_bound and abs(x2) <= self.state_bound:
            return None                      # also False for NaN: falls through
        if not (np.isfinite(x1) and np.isfinite(x2)):
            return "non-finite state"
        return f"|x| exceeded {self.state_bound:g}"

    def info(self) -> dict:
        return {"plant": self.kind, "x0": self._x0.tolist()}
