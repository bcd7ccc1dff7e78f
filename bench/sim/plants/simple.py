"""The paper's simple example: the nominal plant (Eq. 35) and the true plant (Eq. 38).

States ``x = [x1, x2]`` (position, velocity; dimensionless as in the paper),
one control ``u``, controlled output ``y = x1``.

Nominal plant, Eq. (35)::

    x1_dot = x2,   x2_dot = -x1 - 2 x2 + u

True plant, Eq. (38) (unstable, with a limit cycle)::

    x1_dot = x2,   x2_dot = -x1 + 2 x2 - x1^2 x2 + u/2

so that, written as Eq. (3), the model error is Eq. (39):
``Delta(x, u) = 4 x2 - x1^2 x2 - u/2``.

Both are :class:`bench.sim.plants.polynomial.PolynomialPlant` instances (RK4 at the
fixed step ``dt_s``, ``u`` held), so the closed loop runs in one compiled loop.
RK4's local error is O(dt^5) in the smooth vector field; the step the controller's
robustifying term needs for stability (READING.md: dt <= 0.002) is far below the
plant's own time scales (~1 s), so the plant integration error is negligible next
to the sampled-control effects being studied.
"""

from __future__ import annotations

import numpy as np

from bench.sim.plants.polynomial import PolynomialModel, PolynomialPlant

#: Design model of Eq. (35): x_dot = A x + B u, y = C1 x.
A_NOMINAL = np.array([[0.0, 1.0], [-1.0, -2.0]])
B_NOMINAL = np.array([[0.0], [1.0]])
C1_NOMINAL = np.array([[1.0, 0.0]])

#: Monomials of both plants, exponents of (x1, x2, u): x1, x2, x1^2 x2, u.
EXPONENTS = np.array([[1, 0, 0], [0, 1, 0], [2, 1, 0], [0, 0, 1]])
#: Eq. (35): x1_dot = x2, x2_dot = -x1 - 2 x2 + u.
F_NOMINAL = np.array([[0.0, 1.0, 0.0, 0.0], [-1.0, -2.0, 0.0, 1.0]])
#: Eq. (38): x1_dot = x2, x2_dot = -x1 + 2 x2 - x1^2 x2 + u/2.
F_TRUE = np.array([[0.0, 1.0, 0.0, 0.0], [-1.0, 2.0, -1.0, 0.5]])
#: Eq. (39): Delta(x, u) = 4 x2 - x1^2 x2 - u/2, the true plant's model error.
H_DELTA = np.array([[0.0, 4.0, -1.0, -0.5]])

#: Control Jacobians df/du of the two plants (Eq. 25 uses the true one).
F_U = {"simple_nominal": np.array([[0.0], [1.0]]), "simple_true": np.array([[0.0], [0.5]])}


def simple_plant(dt_s: float, true_plant: bool, x0=(0.0, 0.0),
                 state_bound: float = 100.0) -> PolynomialPlant:
    """The nominal (Eq. 35) or true (Eq. 38) plant; logs ``x1``, ``x2`` and ``delta`` (Eq. 39,
    zero for the nominal plant)."""
    model = PolynomialModel(EXPONENTS, F_TRUE if true_plant else F_NOMINAL, C1_NOMINAL,
                            H_DELTA if true_plant else np.zeros_like(H_DELTA))
    kind = "simple_true" if true_plant else "simple_nominal"
    return PolynomialPlant(model, dt_s, x0, state_bound, state_names=("x1", "x2"),
                           channel_names=("delta",), output_labels=("x1",), info={"plant": kind})
