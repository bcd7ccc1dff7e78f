"""The controller interface: one small class a controller implements to be flown.

A controller runs at the fixed step ``dt_s`` of the plant.  Each step the runner
hands it the plant measurement ``x`` (full state, controller units, shape (n,)),
the command ``y_c`` and its time derivative ``y_c_dot`` (shape (k,), one entry per
controlled output); the controller returns the plant input to hold over the next
step (shape (n_plant_inputs,)) and advances its own states (compensators,
response model, NN weights) to the end of that step.

Besides ``u`` it reports the signals every log of the bench carries, in this
order (see :data:`STANDARD_SIGNALS`), followed by signals of its own
(:attr:`Controller.extra_signal_names`)::

    y_model, u_nominal, u_adaptive, u_robust, u

``y_model`` has one entry per controlled output (``k``), the ``u_*`` entries one per
control (``m``); vector signals are flattened with suffixes ``_0, _1, ...``.
Signals are written into a preallocated array, so a step allocates nothing that
could be kept.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod

import numpy as np

#: Names of the signals every controller reports, in order.  ``u_*`` entries
#: have one column per control input.
STANDARD_SIGNALS = ("y_model", "u_nominal", "u_adaptive", "u_robust", "u")


def vector_names(base: str, size: int) -> tuple[str, ...]:
    """Column names for a vector signal: ``base`` for a scalar, ``base_0..`` otherwise."""
    if size == 1:
        return (base,)
    return tuple(f"{base}_{i}" for i in range(size))


class Controller(ABC):
    """A discrete-time controller flown at a fixed step.

    Attributes
    ----------
    n_commands : int
        Number of commands / controlled outputs ``k``.
    n_controls : int
        Number of controls ``m`` (the ``u_*`` signals).
    n_plant_inputs : int
        Size of what :meth:`update` returns (``m`` unless the controller maps ``u``
        onto other plant inputs).
    dt_s : float
        The step the controller advances by, s: the plant's (``bench.flight.build`` checks).
    signals : numpy.ndarray, shape (len(signal_names),)
        The signals of the last :meth:`update`, in :attr:`signal_names` order.
    control_label : str
        Name and unit of ``u`` (plots).
    z_labels : list of str or None
        Names and units of the entries of the closed-loop state ``z`` (plots), if it has one.
    """

    n_commands: int
    n_controls: int
    n_plant_inputs: int
    dt_s: float
    signals: np.ndarray
    control_label: str = "u"
    z_labels: list[str] | None = None

    @property
    def extra_signal_names(self) -> tuple[str, ...]:
        """Names of the controller's own logged signals (after the standard ones)."""
        return ()

    @property
    def signal_names(self) -> tuple[str, ...]:
        """All logged signal names: the standard ones, then :attr:`extra_signal_names`."""
        names: list[str] = list(vector_names("y_model", self.n_commands))
        for base in ("u_nominal", "u_adaptive", "u_robust", "u"):
            names.extend(vector_names(base, self.n_controls))
        names.extend(self.extra_signal_names)
        return tuple(names)

    @abstractmethod
    def reset(self, x: np.ndarray, y_c: np.ndarray) -> None:
        """Set the controller's states for a run starting at measurement ``x``."""

    @abstractmethod
    def update(self, x: np.ndarray, y_c: np.ndarray, y_c_dot: np.ndarray) -> np.ndarray:
        """Return the plant input for the coming step and advance internal states by ``dt_s``."""

    def update_logged(self, x: np.ndarray, y_c: np.ndarray, y_c_dot: np.ndarray, k: int,
                      log: np.ndarray, columns: slice) -> tuple[np.ndarray, bool]:
        """:meth:`update` for step ``k`` of a run, writing :attr:`signals` into ``log[k, columns]``.

        ``y_c`` and ``y_c_dot`` are the whole run's commands, shape (n_steps, k).  Returns
        the plant input and whether every entry of it is finite.  The runner calls this;
        a compiled controller overrides it to do all of it in one call.
        """
        u = self.update(x, y_c[k], y_c_dot[k])
        log[k, columns] = self.signals
        return u, all(map(math.isfinite, u))

    def info(self) -> dict:
        """Plain-data facts about the design (gains, matrices, Eq. 25 measure...)."""
        return {}
