"""The adaptive-element seam: what every adaptive law receives and what it returns.

The paper's theory gives every law the same things (Eqs. 11-19), and an adaptive law
is written against them alone::

    z_dot  = A_hat z + B_hat y_c + B_Delta Delta(x, u)          (13)
    z_m    <- Ad_m z_m + Bd_m y_c,   y_m = C z_m                 (15)-(16)
    e      = z_m - z                                             (17)
    u      = u0 - u_c,   u_c = u_ad - u_r                        (19)
    A_hat' P + P A_hat + Q = 0                                   (the Lyapunov P)

A law is one module of :mod:`controllers.adaptive` that builds an
:class:`AdaptiveLaw` from an :class:`AdaptiveDesign` and its own gains.  At run time
its compiled step (see :mod:`controllers.adaptive.dispatch`) reads the error ``e``,
the closed-loop state ``z``, the command ``y_c`` and its derivative ``y_c_dot``, the
nominal control ``u0`` and the step ``dt``, and writes the adaptive part ``u_ad`` and
the robustifying part ``u_r`` of ``u_c`` (Eq. 19), and its own logged signals.

Shapes: ``n_z`` states of ``z = [xi, phi, x]``, ``k`` commands, ``m`` controls.
Everything a law holds lives in one flat float64 buffer with a layout table
(:mod:`controllers.workspace`): its design matrices and gains (never written by the
step) and its state (weights, parameter estimates, filter states), which
:meth:`AdaptiveLaw.reset` sets back to :attr:`AdaptiveLaw.initial` values.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from controllers.closed_loop import ClosedLoopModel, lyapunov_p
from controllers.workspace import Layout


@dataclass(frozen=True)
class AdaptiveDesign:
    """What the paper's framework gives every adaptive law.

    Attributes
    ----------
    model : ClosedLoopModel
        ``A_hat`` (n_z, n_z), ``B_hat`` (n_z, k), ``B_delta`` (n_z, m), ``C`` (k, n_z) of
        Eqs. (11)-(14): the reference model every law tracks.
    Q : (n_z, n_z) ndarray
        The Lyapunov equation's right-hand side (symmetric positive definite).
    P : (n_z, n_z) ndarray
        ``A_hat' P + P A_hat + Q = 0``.
    dt_s : float
        The controller step, s.
    """

    model: ClosedLoopModel
    Q: np.ndarray
    P: np.ndarray
    dt_s: float

    @classmethod
    def from_model(cls, model: ClosedLoopModel, q_diag, dt_s: float,
                   q_key: str = "q_diag") -> "AdaptiveDesign":
        """The design for ``model`` with ``Q = diag(q_diag)`` (identity if None); ``q_key``
        names ``q_diag`` in error messages.

        Raises
        ------
        ValueError
            If ``q_diag`` has the wrong size, or ``A_hat`` is not Hurwitz (no ``P``).
        """
        n_z = model.n_z
        q = np.ones(n_z) if q_diag is None else np.asarray(q_diag, dtype=float)
        if q.shape != (n_z,):
            raise ValueError(f"{q_key} needs {n_z} entries (one per state of z), got {q.size}")
        Q = np.diag(q)
        return cls(model, Q, lyapunov_p(model.A_hat, Q), float(dt_s))

    @property
    def n_z(self) -> int:
        return self.model.n_z

    @property
    def n_commands(self) -> int:
        return self.model.n_commands

    @property
    def n_controls(self) -> int:
        return self.model.B_delta.shape[1]

    @property
    def PB(self) -> np.ndarray:
        """``P B_Delta`` (n_z, m): ``zeta = e' P B_Delta`` (Eq. 33) for every law."""
        return self.P @ self.model.B_delta

    def facts(self) -> dict:
        """The design every law shares, as plain data for ``summary.json`` (``B_delta`` is the
        closed loop's, which the controller reports with ``A_hat`` and ``B_hat``)."""
        return {"Q": self.Q.tolist(),
                "P": self.P.tolist(), "P_B_delta": self.PB.tolist(),
                "pb_norm_2": float(np.linalg.norm(self.PB, 2))}


#: ``law_id`` of the baseline: no adaptive element, ``u_c = 0`` (no law may take it).
NO_LAW = 0


class AdaptiveLaw(ABC):
    """One adaptive law as designed, ready to be flown by the augmented controller.

    Attributes
    ----------
    name : str
        The law's name in scenarios and summaries (``"sharma_calise_nn"``, ``"mrac"``).
    law_id : int
        Its case in the compiled switch (:mod:`controllers.adaptive.dispatch`).
    layout : Layout
        Fields of the law's buffer (design, gains, state).
    buffer : (layout.size,) ndarray
        The law's live buffer: the compiled step reads and moves it.
    initial : dict of field -> ndarray
        The state a run starts from (:meth:`reset` copies it into :attr:`buffer`).
    signal_names : tuple of str
        The law's own logged signals, in the order its step writes them.
    """

    name: str
    law_id: int
    #: ``law_id`` -> the class that took it (:meth:`__init_subclass__`).
    _taken_ids: dict = {}

    def __init_subclass__(cls, **kwargs):
        """Refuse a ``law_id`` another law has (or the baseline's, :data:`NO_LAW`): the compiled
        switch (:mod:`controllers.adaptive.dispatch`) would fly the other law's step on this
        law's buffer, or none, without a sign."""
        super().__init_subclass__(**kwargs)
        law_id = cls.__dict__.get("law_id")
        if law_id is None:
            return
        name = f"{cls.__module__}.{cls.__qualname__}"
        if law_id == NO_LAW:
            raise TypeError(f"{name}: law_id {NO_LAW} is the baseline's (no adaptive law); give the "
                            "law an id of its own")
        taken = AdaptiveLaw._taken_ids.setdefault(law_id, name)
        if taken != name:
            raise TypeError(f"{name}: law_id {law_id} is already {taken}'s; give the law an id of its "
                            "own (and its branch in controllers/adaptive/dispatch.py)")

    def __init__(self, design: AdaptiveDesign, layout: Layout, values: dict, initial: dict):
        self.design = design
        self.layout = layout
        self.buffer = layout.new_buffer()
        for field, value in values.items():
            self.layout.view(self.buffer, field)[...] = value
        self.initial = initial
        self.reset()

    def reset(self) -> None:
        """Put the law's state back to where a run starts."""
        for field, value in self.initial.items():
            self.layout.view(self.buffer, field)[...] = value

    def field(self, name: str) -> np.ndarray:
        """A read-only view of one field of the law's buffer."""
        view = self.layout.view(self.buffer, name).view()
        view.flags.writeable = False
        return view

    def has_field(self, name: str) -> bool:
        return name in self.layout.fields.__members__

    @property
    @abstractmethod
    def signal_names(self) -> tuple[str, ...]:
        """Names of the law's logged signals (log columns after ``u``), units in the name
        or in the law's module docstring."""

    def info(self) -> dict:
        """Plain-data facts about the law as designed, for ``summary.json``."""
        return {"adaptive_law": self.name, **self.design.facts()}

    def checks(self) -> dict:
        """The law's design checks (its theory's assumptions), for ``summary.json``."""
        return {}

    def run_facts(self) -> dict:
        """What the law saw in the steps flown since its last reset (plain data, for
        ``summary.json`` and the assumption checks); read after a run."""
        return {}
