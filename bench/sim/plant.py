"""The plant interface: what the closed-loop runner needs from anything it flies.

A plant is advanced at a fixed step ``dt_s`` with the control held constant over
the step (zero-order hold).  It hands the controller a *measurement* vector in
the controller's own units (the full state ``x`` of Eq. 3, as the paper's
full-state-feedback architecture requires) and reports its controlled outputs
``y`` (``y_phi`` of Eq. 5, one per command) plus a set of logged channels whose
names carry their units (``x1``, ``alpha_deg``, ``q_deg_s``, ...).

The runner calls, in this order::

    x = plant.reset()
    events = plant.events(n_rows)        # bench.sim.loop_events: run before row k of their step
    loop:
        run the events of step k
        u = controller.update(x, y_c, y_c_dot)
        plant.write_channels(row, u)     # channels at time t, u = input about to be held
        x = plant.step(u)                # advance to t + dt
        reason = plant.departure()       # None while in the envelope

Plants never import matplotlib, pandas or the controllers package (save
:mod:`controllers.workspace`, the named-buffer layout both sides share).
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np


class Plant(ABC):
    """A fixed-step plant flown by :func:`bench.sim.runner.run_closed_loop`.

    Attributes
    ----------
    dt_s : float
        Integration (and control) step, seconds.
    n_states, n_controls, n_outputs : int
        Sizes of the measurement ``x``, the input ``u`` and the controlled output ``y``.
    channel_names : tuple of str
        Names of the logged plant channels, units in the names.
    output_labels : tuple of str
        Name and unit of each entry of ``y`` in controller units (plots), e.g. ``"x1"`` or
        ``"alpha - alpha_trim [rad]"``.
    output_display : tuple of (str, float)
        For each entry of ``y``: the label of the unit it is shown in and the factor from
        controller units to it (``("alpha - alpha_trim [deg]", 57.2958)``).
    """

    dt_s: float
    n_states: int
    n_controls: int
    n_outputs: int = 1
    channel_names: tuple[str, ...] = ()
    output_labels: tuple[str, ...] = ("y",)
    output_display: tuple[tuple[str, float], ...] = (("y", 1.0),)

    @abstractmethod
    def reset(self) -> np.ndarray:
        """Return the plant to its initial condition; return the measurement ``x``."""

    @abstractmethod
    def step(self, u: np.ndarray) -> np.ndarray:
        """Advance one step ``dt_s`` with ``u`` held; return the new measurement ``x``."""

    @abstractmethod
    def output(self) -> np.ndarray:
        """Controlled outputs ``y`` at the current time (controller units), shape (n_outputs,)
        (a preallocated array the plant reuses: copy it to keep it)."""

    @property
    def output_matrix(self) -> np.ndarray | None:
        """``C`` of ``y = C x`` (n_outputs x n_states) when the output is linear in the
        measurement, else ``None``.  A controller designed for other outputs (its own C1)
        is refused against it (:func:`bench.config.controller_matrices.check_plant_dimensions`)."""
        return None

    def write_channels(self, out: np.ndarray, u: np.ndarray) -> None:
        """Write the values of :attr:`channel_names` at the current time into ``out`` (1-D,
        in place); ``u`` is the input about to be held over the coming step."""

    def departure(self) -> str | None:
        """Return why the plant has left its envelope, or ``None`` while it is inside."""
        return None

    def sampled_map(self):
        """The plant's per-step reads as data (:class:`bench.sim.plants.sampled.SampledMap`), valid
        until the next :meth:`reset`, or ``None``.  A plant that has one also implements
        ``departure_reason(code)``; the runner then flies the bench's controllers on it with
        one compiled call per step (:mod:`bench.sim.sampled_loop`)."""
        return None

    def events(self, n_rows: int) -> tuple:
        """What happens at given steps of a run of ``n_rows`` rows
        (:class:`bench.sim.loop_events.Event`; every loop runs them before row ``step``).
        Asked after :meth:`reset`; none by default."""
        return ()

    def info(self) -> dict:
        """Plain-data facts about the plant for the run summary (trim point, margins...)."""
        return {}
