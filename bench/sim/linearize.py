"""Linear models of the JSBSim flying wing at a level-flight trim point.

Method: central finite differences of the accelerations JSBSim itself computes.
At the trim point the aircraft state is set through ``ic/*`` (body velocities
u, w, attitude theta, pitch rate q, altitude h) and the elevon *position*
deviation is written straight into the actuator's position state
(``fcs/elevon-dev-rad``); ``run_ic`` then evaluates the full model with the
integration suspended (dt = 0, so the actuator does not move), and the body
accelerations udot, wdot, qdot give

    V_dot     = (u udot + w wdot) / V
    alpha_dot = (u wdot - w udot) / V^2
    theta_dot = q,   h_dot = V sin(theta - alpha)

This excludes the actuator by construction (derivatives with respect to the
elevon position, not its command) and needs neither an engine nor
``FGLinearization`` (which would also leave dt at 0).  The step sizes keep the
alpha perturbation inside one 1-deg row of the aero tables, where the
piecewise-linear tables are exactly linear, so the central differences are
exact up to the small nonlinear kinematic terms.  Everything is deterministic.

Short-period model, Eq. (41)::

    [alpha_dot]   [Z_alpha/U0  1  ] [alpha]   [Z_delta/U0]
    [  q_dot  ] = [M_alpha    M_q ] [  q  ] + [ M_delta  ] delta

with ``Z_alpha/U0 = d alpha_dot / d alpha`` (V, theta held), ``M_alpha = d qdot /
d alpha``, ``M_q = d qdot / d q``, ``Z_delta/U0 = d alpha_dot / d delta`` and
``M_delta = d qdot / d delta`` (delta = elevon position, rad; + trailing edge
down, so ``M_delta < 0``).

Full longitudinal model: states ``[V (ft/s), alpha (rad), q (rad/s), theta
(rad), h (ft)]``, input elevon position (rad); throttle held at trim.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from bench.sim.jsbsim_linearize import (LINEARIZE_DT_S, STEP_ALPHA_RAD, STEP_H_FT, STEP_Q_RAD_S, STEP_THETA_RAD,
                                    STEP_V_FPS, LongitudinalEvaluator, fg_linearization_matrices)
from bench.sim.plants.flying_wing import (ELEVON_BYPASS, ELEVON_CMD_DEV, ELEVON_DEV, ELEVON_RATE, MODEL_NAME,
                                      flying_wing_plant)
from bench.sim.plants.jsbsim import JSBSimPlant
from controllers.alpha_autopilot import ShortPeriodDerivatives

#: Elevon position perturbation of the central differences (the state steps are
#: bench.sim.jsbsim_linearize's, shared by every JSBSim plant).
STEP_ELEVON_RAD = math.radians(0.1)

LONGITUDINAL_STATES = ("V_fps", "alpha_rad", "q_rad_s", "theta_rad", "h_ft")


@dataclass(frozen=True)
class ShortPeriodModel:
    """Short-period derivatives of Eq. (41) at one trim point (SI-free: ft, s, rad)."""

    z_alpha_over_u0_per_s: float
    m_alpha_per_s2: float
    m_q_per_s: float
    z_delta_over_u0_per_s: float
    m_delta_per_s2: float
    speed_fps: float
    altitude_ft: float
    alpha_trim_rad: float
    elevon_trim_rad: float
    qbar_psf: float
    mach: float
    throttle_trim: float = float("nan")
    #: Full longitudinal model (states LONGITUDINAL_STATES), input elevon position.
    A_long: np.ndarray = field(default=None, repr=False, compare=False)
    B_long: np.ndarray = field(default=None, repr=False, compare=False)

    # --------------------------------------------------------------- Eqs. (41)-(44)
    @property
    def derivatives(self) -> ShortPeriodDerivatives:
        """The five Eq. (41) derivatives, with the transfer-function constants of Eqs. (42)-(44)."""
        return ShortPeriodDerivatives(self.z_alpha_over_u0_per_s, self.m_alpha_per_s2, self.m_q_per_s,
                                      self.z_delta_over_u0_per_s, self.m_delta_per_s2)

    A = property(lambda self: self.derivatives.A, doc="2x2 state matrix of Eq. (41), [alpha, q].")
    B = property(lambda self: self.derivatives.B, doc="2x1 input matrix of Eq. (41), elevon (rad).")
    k_alpha = property(lambda self: self.derivatives.k_alpha, doc="Eq. (42) gain, 1/s.")
    a_alpha = property(lambda self: self.derivatives.a_alpha, doc="Eq. (42) zero, 1/s.")
    k_q = property(lambda self: self.derivatives.k_q, doc="Eq. (43) gain, 1/s^2.")
    a_q = property(lambda self: self.derivatives.a_q, doc="Eq. (43) zero, 1/s.")
    g_alpha_q_gain = property(lambda self: self.derivatives.k_alpha_a_alpha / self.derivatives.k_q,
                              doc="k_alpha a_alpha / k_q of G_alpha,q (Eq. 44), 1/s.")

    @property
    def characteristic(self) -> tuple[float, float]:
        """D(s) = s^2 + c1 s + c0 of Eqs. 42-43: returns (c1, c0)."""
        c1 = -(self.z_alpha_over_u0_per_s + self.m_q_per_s)
        c0 = self.z_alpha_over_u0_per_s * self.m_q_per_s - self.m_alpha_per_s2
        return c1, c0

    @property
    def short_period_wn_rad_s(self) -> float:
        c1, c0 = self.characteristic
        return math.sqrt(c0) if c0 > 0 else float("nan")

    @property
    def short_period_zeta(self) -> float:
        c1, c0 = self.characteristic
        return c1 / (2 * math.sqrt(c0)) if c0 > 0 else float("nan")

    def state_space(self, which: str = "short_period"):
        """The model as a ``control.StateSpace`` with named signals (input: elevon position, rad).

        ``which``: ``"short_period"`` (Eq. 41, states alpha, q; outputs the states) or
        ``"longitudinal"`` (states :data:`LONGITUDINAL_STATES`; outputs the states).
        """
        import control
        if which == "short_period":
            A, B, names = self.A, self.B, ("alpha_rad", "q_rad_s")
        elif which == "longitudinal":
            A, B, names = self.A_long, self.B_long, LONGITUDINAL_STATES
        else:
            raise ValueError(f"which must be 'short_period' or 'longitudinal', got {which!r}")
        n = len(names)
        return control.ss(A, B, np.eye(n), np.zeros((n, 1)), states=list(names), outputs=list(names),
                          inputs=["elevon_rad"], name=f"flying_wing_{which}_{self.speed_fps:g}fps")

    def as_dict(self) -> dict:
        """Plain data (for ``--json`` and run summaries)."""
        return {
            "speed_fps": self.speed_fps, "altitude_ft": self.altitude_ft, "mach": self.mach,
            "qbar_psf": self.qbar_psf, "alpha_trim_rad": self.alpha_trim_rad,
            "elevon_trim_rad": self.elevon_trim_rad, "throttle_trim": self.throttle_trim,
            "z_alpha_over_u0_per_s": self.z_alpha_over_u0_per_s, "m_alpha_per_s2": self.m_alpha_per_s2,
            "m_q_per_s": self.m_q_per_s, "z_delta_over_u0_per_s": self.z_delta_over_u0_per_s,
            "m_delta_per_s2": self.m_delta_per_s2,
            "k_alpha": self.k_alpha, "a_alpha": self.a_alpha, "k_q": self.k_q, "a_q": self.a_q,
            "g_alpha_q_gain": self.g_alpha_q_gain,
            "short_period_wn_rad_s": self.short_period_wn_rad_s,
            "short_period_zeta": self.short_period_zeta,
            "longitudinal_states": list(LONGITUDINAL_STATES),
            "A_long": None if self.A_long is None else self.A_long.tolist(),
            "B_long": None if self.B_long is None else self.B_long.tolist(),
        }


def _evaluator(plant: JSBSimPlant) -> LongitudinalEvaluator:
    """The flying wing's evaluator: the elevon *position* deviation written into the actuator's
    state (``fcs/elevon-dev-rad``, rate 0), so the derivatives exclude the actuator."""
    n, nodes = plant.node, plant.nodes
    cmd, dev, rate = nodes[ELEVON_CMD_DEV], nodes[ELEVON_DEV], nodes[ELEVON_RATE]
    x0 = np.array([n["V_fps"].get_double_value(), plant.alpha_trim_rad, n["q_rad_s"].get_double_value(),
                   plant.theta_trim_rad, n["h_ft"].get_double_value()])

    def write(d: np.ndarray) -> None:
        cmd.set_double_value(float(d[0]))
        dev.set_double_value(float(d[0]))
        rate.set_double_value(0.0)

    get = {"udot": n["udot"].get_double_value, "wdot": n["wdot"].get_double_value,
           "qdot": n["qdot"].get_double_value, "alpha_rad": n["alpha_rad"].get_double_value}
    return LongitudinalEvaluator(plant.fdm, get, x0, write,
                                 realised=lambda: np.array([dev.get_double_value()]),
                                 name=MODEL_NAME, settle=False)


def linearize_plant(plant: JSBSimPlant) -> ShortPeriodModel:
    """Linearise a freshly trimmed plant (its FDM is left re-trimmed afterwards)."""
    from bench.sim import kept_models
    kept_models.spoil(plant.fdm)      # a model that linearised is never lent to a sweep's case
    ev = _evaluator(plant)
    x0 = ev.x0
    steps = np.array([STEP_V_FPS, STEP_ALPHA_RAD, STEP_Q_RAD_S, STEP_THETA_RAD, STEP_H_FT])
    zero, de = np.zeros(1), np.array([STEP_ELEVON_RAD])
    A = np.zeros((5, 5))
    for j, hj in enumerate(steps):
        dx = np.zeros(5)
        dx[j] = hj
        A[:, j] = (ev.f(x0 + dx, zero)[0] - ev.f(x0 - dx, zero)[0]) / (2 * hj)
    B = ((ev.f(x0, de)[0] - ev.f(x0, -de)[0]) / (2 * STEP_ELEVON_RAD)).reshape(5, 1)
    model = ShortPeriodModel(
        z_alpha_over_u0_per_s=float(A[1, 1]), m_alpha_per_s2=float(A[2, 1]), m_q_per_s=float(A[2, 2]),
        z_delta_over_u0_per_s=float(B[1, 0]), m_delta_per_s2=float(B[2, 0]),
        speed_fps=plant.speed_fps, altitude_ft=plant.altitude_ft, alpha_trim_rad=plant.alpha_trim_rad,
        elevon_trim_rad=plant.control_trims[0], qbar_psf=plant.trim_qbar_psf, mach=plant.trim_mach,
        throttle_trim=plant.throttle_trim, A_long=A, B_long=B)
    plant.reset()
    return model


#: FGLinearization's names of the longitudinal states, in LONGITUDINAL_STATES order.
FG_STATE_NAMES = ("Vt", "Alpha", "Q", "Theta", "Alt")


def fg_linearization(plant: JSBSimPlant) -> tuple[np.ndarray, np.ndarray, tuple[str, ...]]:
    """JSBSim's own ``FGLinearization`` of the trimmed wing, for comparison with :func:`linearize_plant`.

    The actuator is set ideal (``fcs/elevon-actuator-bypass`` = 1) while
    FGLinearization runs: it holds no actuator states and differentiates over
    one 1/120-s step, through which a 50-rad/s actuator would pass almost
    nothing (the elevator column would come out 0).  Its input ``DeCmd`` is
    JSBSim's ``fcs/elevator-cmd-norm``, mapped onto the travel: one unit is
    ``position_limit_deg`` of elevon.

    Returns
    -------
    A : ndarray, shape (5, 5)
        Longitudinal block in :data:`LONGITUDINAL_STATES` order.
    B : ndarray, shape (5, 4)
        Its rows for JSBSim's inputs (``ThtlCmd, DaCmd, DeCmd, DrCmd``, normalised commands).
    input_names : tuple of str
        JSBSim's input names.

    The plant is re-trimmed afterwards, with dt restored (FGLinearization leaves it at 0).
    """
    bypass = plant.nodes[ELEVON_BYPASS]
    try:
        bypass.set_double_value(1.0)
        A, B, u_names = fg_linearization_matrices(plant.fdm, FG_STATE_NAMES)
    finally:
        bypass.set_double_value(0.0)
        plant.fdm.set_dt(plant.dt_s)
        plant.reset()
    return A, B, u_names


def linearize_short_period(speed_fps: float, altitude_ft: float) -> ShortPeriodModel:
    """Trim the flying wing in level flight and return its Eq. (41) model.

    Parameters
    ----------
    speed_fps : float
        True airspeed, ft/s.
    altitude_ft : float
        Altitude above sea level, ft.

    Raises
    ------
    bench.errors.TrimError
        If the flight condition cannot be trimmed.
    """
    # At the first trim of the freshly loaded model (the later ones differ in the last bits):
    # where the shipped designs, and the logs flown with them, were always linearised.
    from bench.sim import kept_models
    with kept_models.not_lending():   # a model that linearised is never lent to a sweep's case
        return linearize_plant(flying_wing_plant(LINEARIZE_DT_S, speed_fps, altitude_ft, trims=1))


def state_space(speed_fps: float, altitude_ft: float, which: str = "short_period"):
    """Trim the flying wing and return its linear model as a ``control.StateSpace``.

    Parameters
    ----------
    speed_fps, altitude_ft : float
        Trim condition (true airspeed ft/s, altitude ft).
    which : {"short_period", "longitudinal"}
        Eq. (41) [alpha (rad), q (rad/s)], or the full longitudinal model
        [V (ft/s), alpha (rad), q (rad/s), theta (rad), h (ft)].  Input: elevon
        position, rad (+ trailing edge down); the actuator is excluded.

    Example
    -------
    >>> import control, bench.sim.linearize as bl
    >>> sys = bl.state_space(300, 5000)
    >>> control.damp(sys)        # doctest: +SKIP
    """
    return linearize_short_period(speed_fps, altitude_ft).state_space(which)
