"""Linear models of a JSBSim aircraft at its trim point: one linearizer for every mapped
aircraft (``plant.type: jsbsim``), the flying wing included (it is a mapping too).

Method: central finite differences of the accelerations JSBSim itself computes.  At the trim
point the state is set through ``ic/*`` (body velocities u, w, attitude theta, pitch rate q,
altitude h; v, p, r zero, phi the trim's zero) and each mapped control's deviation ``d``
(controller units) is written:

* a control driving the bench's actuator (or none): its command property, as the plant writes
  it (``p_trim + M(v_trim + d) - M(v_trim)``, bypassing the bench actuator);
* a control with a ``model_actuator`` (the model's own FCS actuator, e.g. the flying wing's
  elevon): the command property as above *and* the actuator's position state (its
  ``deviation`` property) set to ``d``, its rate state (``rate``) to 0.  ``run_ic`` advances
  no actuator (dt = 0), so the derivatives are per unit of surface position and exclude the
  model's actuator.

``run_ic`` is then repeated until the accelerations and the surfaces stop changing (kinematic
actuators move, and ``Cm_alphadot`` terms read the previous evaluation's alpha-dot: the fixed
point includes them).  The body accelerations give

    V_dot     = (u udot + w wdot) / V
    alpha_dot = (u wdot - w udot) / V^2
    theta_dot = q,   h_dot = V sin(theta - alpha)

Input columns are divided by the control change *actually realised* (read back from the
control's ``position`` property, or the ``deviation`` state of a model actuator; controller
units): the derivatives are per unit of surface, whatever the model's own stick-to-surface
chain does.  The bench actuator is excluded by construction.  The state steps keep the alpha
perturbation inside one 1-deg row of the aero tables (piecewise linear: exact there up to the
small kinematic nonlinearities); a control's step is :data:`STEP_CONTROL_FRACTION` of its
travel.  Everything is deterministic.

Full longitudinal model: states :data:`LONGITUDINAL_STATES` (named by JSBSim property; V ft/s,
alpha rad, q rad/s, theta rad, h ft), inputs the mapped controls (controller units), outputs
the mapped outputs.  Throttle is held at trim.  :meth:`JSBSimLinearModel.reduced` restricts it
to the mapped states (the other longitudinal states held at trim, the short-period
approximation when they are alpha and q), in controller units.

Short-period model, Eq. (41) (:meth:`JSBSimLinearModel.short_period_derivatives`)::

    [alpha_dot]   [Z_alpha/U0  1  ] [alpha]   [Z_delta/U0]
    [  q_dot  ] = [M_alpha    M_q ] [  q  ] + [ M_delta  ] delta

with ``Z_alpha/U0 = d alpha_dot / d alpha`` (V, theta held), ``M_alpha = d qdot / d alpha``,
``M_q = d qdot / d q``, ``Z_delta/U0 = d alpha_dot / d delta`` and ``M_delta = d qdot / d
delta``.  For the flying wing (:func:`linearize_short_period`, :func:`state_space`) delta is
the elevon position, rad, + trailing edge down, so ``M_delta < 0``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from bench.config.jsbsim import JSBSimPlantConfig
from bench.errors import JSBSimMappingError
from bench.sim.plants.jsbsim import JSBSimPlant
from bench.sim.plants.jsbsim_console import quiet_jsbsim
from controllers.alpha_autopilot import ShortPeriodDerivatives

__all__ = ["JSBSimLinearModel", "LongitudinalEvaluator", "linearize", "linearize_at",
           "short_period_derivatives", "fg_linearization", "ShortPeriodModel", "linearize_short_period",
           "state_space", "LONGITUDINAL_STATES", "FG_STATE_NAMES", "LINEARIZE_DT_S"]

#: Perturbation sizes of the central differences (states in LONGITUDINAL_STATES order).
STEP_V_FPS = 0.5
STEP_ALPHA_RAD = math.radians(0.05)
STEP_Q_RAD_S = 0.002
STEP_THETA_RAD = math.radians(0.05)
STEP_H_FT = 5.0
_STEPS = (STEP_V_FPS, STEP_ALPHA_RAD, STEP_Q_RAD_S, STEP_THETA_RAD, STEP_H_FT)
#: Control perturbation, as a fraction of the control's travel (0.1 % of it).
STEP_CONTROL_FRACTION = 1e-3
#: run_ic repeats until successive accelerations agree to this (relative) and at most this often.
SETTLE_RTOL = 1e-12
SETTLE_MAX_RUNS = 50
#: dt used to load a model for linearisation only (the derivatives do not depend on it).
LINEARIZE_DT_S = 1.0 / 400.0

#: Longitudinal states by JSBSim property, and their units.
LONGITUDINAL_STATES = ("velocities/vt-fps", "aero/alpha-rad", "velocities/q-rad_sec",
                       "attitude/theta-rad", "position/h-sl-ft")
LONGITUDINAL_UNITS = ("ft/s", "rad", "rad/s", "rad", "ft")
#: FGLinearization's names of the longitudinal states, in LONGITUDINAL_STATES order.
FG_STATE_NAMES = ("Vt", "Alpha", "Q", "Theta", "Alt")
#: Mapped-state properties the linear model can express: property -> (state index, units per rad/ft/...).
_EXPRESSIBLE = {"velocities/vt-fps": (0, 1.0), "aero/alpha-rad": (1, 1.0),
                "aero/alpha-deg": (1, math.degrees(1.0)), "velocities/q-rad_sec": (2, 1.0),
                "attitude/theta-rad": (3, 1.0), "attitude/theta-deg": (3, math.degrees(1.0)),
                "position/h-sl-ft": (4, 1.0)}


@dataclass(frozen=True, eq=False)
class JSBSimLinearModel:
    """``x_dot = A x + B u``, ``y = C x + D u`` about a trim point (plain numpy arrays).

    ``state_names`` / ``input_names`` / ``output_names`` name each row/column
    (JSBSim properties for states, the controls' ``position`` properties for
    inputs, the mapping's output names for outputs); ``*_units`` their units.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    state_names: tuple[str, ...]
    state_units: tuple[str, ...]
    input_names: tuple[str, ...]
    input_units: tuple[str, ...]
    output_names: tuple[str, ...]
    trim: dict = field(default_factory=dict, compare=False)
    #: Mapped-state name -> (row of this model, controller units per state unit).
    mapped_states: dict = field(default_factory=dict, compare=False)
    control_names: tuple[str, ...] = ()

    def state_space(self):
        """The model as a ``control.StateSpace`` with named states, inputs and outputs."""
        import control
        return control.ss(self.A, self.B, self.C, self.D, states=list(self.state_names),
                          inputs=list(self.input_names), outputs=list(self.output_names))

    def reduced(self) -> "JSBSimLinearModel":
        """Restricted to the mapped states (others held at trim), in controller units.

        ``x_mapped = S x[idx]``: ``A_r = S A[idx, idx] S^-1``, ``B_r = S B[idx]``,
        ``C_r`` the outputs' weights on the mapped states, ``D_r = 0``.
        """
        names = tuple(self.mapped_states)
        idx = [self.mapped_states[n][0] for n in names]
        s = np.array([self.mapped_states[n][1] for n in names])
        A = (s[:, None] * self.A[np.ix_(idx, idx)]) / s[None, :]
        B = s[:, None] * self.B[idx, :]
        C = self.C[:, idx] / s[None, :]
        return JSBSimLinearModel(A, B, C, np.zeros_like(self.D), names,
                                 tuple("controller units" for _ in names), self.input_names,
                                 self.input_units, self.output_names, dict(self.trim),
                                 {n: (i, 1.0) for i, n in enumerate(names)}, self.control_names)

    def short_period_derivatives(self, control: str | None = None) -> ShortPeriodDerivatives:
        """The Eq. (41) derivatives w.r.t. ``control`` (default: the first), per controller unit.

        Eq. (41) has 1 where this model has ``d alpha_dot / d q`` (``1 + Z_q/U0``;
        0.92 on the F-16, which has a CL_q term): that entry is in
        ``trim["alpha_dot_per_q"]`` and is not part of the returned derivatives.
        """
        if self.state_names[:3] != LONGITUDINAL_STATES[:3]:
            raise ValueError("short-period derivatives need the full longitudinal model (not reduced)")
        j = 0 if control is None else self.control_names.index(control)
        a, q = 1, 2
        return ShortPeriodDerivatives(float(self.A[a, a]), float(self.A[q, a]), float(self.A[q, q]),
                                      float(self.B[a, j]), float(self.B[q, j]))

    def as_dict(self) -> dict:
        """Plain data (for ``--json`` and run summaries)."""
        return {"A": self.A.tolist(), "B": self.B.tolist(), "C": self.C.tolist(), "D": self.D.tolist(),
                "state_names": list(self.state_names), "state_units": list(self.state_units),
                "input_names": list(self.input_names), "input_units": list(self.input_units),
                "output_names": list(self.output_names), "trim": dict(self.trim)}


class LongitudinalEvaluator:
    """The longitudinal state derivative of a trimmed mapped aircraft, by ``run_ic`` (no time passes).

    A control deviation ``d`` (controller units) is written as the plant writes the control
    (``p_trim + M(v_trim + d) - M(v_trim)`` into its command property); a control with a
    ``model_actuator`` also has ``d`` written into the actuator's position state
    (``deviation``) and its rate state (``rate``, when mapped) held at 0, so its derivatives
    exclude the model's actuator (``run_ic`` does not advance it).  Every control's realised
    deviation is read back from its ``position``: per unit of surface.

    ``run_ic`` repeats until the accelerations and the surfaces agree between two runs
    (kinematic actuators move, ``Cm_alphadot`` terms read the previous run's alpha-dot).
    """

    def __init__(self, plant: JSBSimPlant):
        n, nodes = plant.node, plant.nodes
        self.plant, self.fdm, self.name = plant, plant.fdm, plant.model_name
        self.x0 = np.array([n["V_fps"].get_double_value(), n["alpha_rad"].get_double_value(),
                            n["q_rad_s"].get_double_value(), n["theta_rad"].get_double_value(),
                            n["h_ft"].get_double_value()])
        writers = []
        for i, c in enumerate(plant.config.controls.values()):
            node, m, v0, p0 = plant._control_nodes[i], plant.maps[i], plant.control_trims[i], \
                plant.property_trims[i]
            ma = c.model_actuator
            dev = None if ma is None else nodes[ma.deviation]
            rate = None if ma is None or ma.rate is None else nodes[ma.rate]
            writers.append((node, m, v0, p0, m(v0), dev, rate))
        self.writers = tuple(writers)
        self.alpha = n["alpha_rad"].get_double_value
        self.probes = (n["udot"].get_double_value, n["wdot"].get_double_value, n["qdot"].get_double_value,
                       *(g for g, _ in plant._position_getters))

    def write(self, d: np.ndarray) -> None:
        """Set the control deviations ``d`` (controller units) on the model."""
        for (node, m, v0, p0, m0, dev, rate), di in zip(self.writers, d):
            di = float(di)
            node.set_double_value(p0 + (m(v0 + di) - m0))
            if dev is not None:             # a model actuator: its position state d, its rate 0
                dev.set_double_value(di)
            if rate is not None:
                rate.set_double_value(0.0)

    def bypassed_command_gain(self, x0: np.ndarray, i: int, d: np.ndarray) -> float:
        """The surface's move per unit of command of control ``i``, which has a
        ``model_actuator``, with that actuator made ideal through its ``bypass`` (the position
        then follows the command): the path the flown command takes, which the derivatives,
        written through the actuator's ``deviation``, do not.  ``d`` is the probe (zero but
        for entry ``i``), ``x0`` the trimmed state; the bypass is put back as it was."""
        bypass = self.plant.nodes[list(self.plant.config.controls.values())[i].model_actuator.bypass]
        held = bypass.get_double_value()
        bypass.set_double_value(1.0)
        try:
            moved = self.f(x0, d)[1][i] - self.f(x0, -d)[1][i]
        finally:
            bypass.set_double_value(held)
        return float(moved / (2.0 * d[i]))

    def realised(self) -> np.ndarray:
        """The control deviations the model realised (surface positions minus their trims)."""
        p = self.plant
        return np.array([p.position(i) - p.control_trims[i] for i in range(p.n_controls)])

    def f(self, x: np.ndarray, d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(state derivative, realised control deviations) at state ``x`` and control deviations ``d``."""
        V, alpha, q, theta, h = x
        fdm = self.fdm
        # attitude before the body velocities: setting ic/u,v,w last keeps them as given.  phi is
        # the trim's (wings level, 0) and not written: writing it re-derives the attitude, which
        # moves the accelerations in their last bits
        for name, value in (("ic/h-sl-ft", h), ("ic/theta-rad", theta),
                            ("ic/u-fps", V * math.cos(alpha)), ("ic/v-fps", 0.0),
                            ("ic/w-fps", V * math.sin(alpha)), ("ic/p-rad_sec", 0.0),
                            ("ic/q-rad_sec", q), ("ic/r-rad_sec", 0.0)):
            fdm[name] = value
        self.write(d)
        last = None
        for _ in range(SETTLE_MAX_RUNS):
            fdm.run_ic()
            now = np.array([g() for g in self.probes])
            if last is not None and np.all(np.abs(now - last) <= SETTLE_RTOL * (1.0 + np.abs(now))):
                break
            last = now
        else:
            raise RuntimeError(f"{self.name}: run_ic did not settle in {SETTLE_MAX_RUNS} runs "
                               f"(accelerations/surfaces still moving: {now - last})")
        if abs(self.alpha() - alpha) > 1e-9:
            raise RuntimeError(f"{self.name}: JSBSim did not take the perturbed alpha from ic/*")
        u, w = V * math.cos(alpha), V * math.sin(alpha)
        udot, wdot, qdot = now[0], now[1], now[2]
        return (np.array([(u * udot + w * wdot) / V, (u * wdot - w * udot) / V**2, qdot, q,
                          V * math.sin(theta - alpha)]), self.realised())


#: How far the surface's move may be from the command's, as a fraction, in a mapping the
#: linearizer accepts: command and position are both in controller units, so a right
#: ``scale`` (or ``map``) gives 1 (the shipped mappings: 1 to 1e-13).
COMMAND_GAIN_TOLERANCE = 0.05


def _check_command_gain(plant: JSBSimPlant, i: int, gain: float) -> None:
    """Refuse a mapping whose control ``i`` moves its surface by ``gain`` (not 1) per unit of
    command, measured at trim: a reversed or mis-scaled ``scale`` flies a loop of the wrong
    sign or gain, while the derivatives, per unit of surface, look right.

    Raises
    ------
    bench.errors.JSBSimMappingError
        Naming the control's ``scale`` (or ``map``), its ``position`` and the gain measured.
    """
    name, c = list(plant.config.controls.items())[i]
    if abs(gain - 1.0) <= COMMAND_GAIN_TOLERANCE:
        return
    how = f"scale ({c.scale:g})" if c.map is None else "map"
    bypassed = ("" if c.model_actuator is None else
                f" with the model's actuator made ideal (plant.controls.{name}.model_actuator.bypass = 1)")
    raise JSBSimMappingError(
        f"{plant.model_name}: plant.controls.{name}.{how}: a command moves plant.controls.{name}.position "
        f"({c.position.property!r}) by {gain:.4g} times itself at trim{bypassed}, where both are in {c.unit} and "
        f"should move alike (1)" + ("; the sign is reversed" if gain < 0 else "")
        + f": the scale is property units per {c.unit} of the control")


def linearize(plant: JSBSimPlant) -> JSBSimLinearModel:
    """Linearise a plant about its trim point (re-trimmed before, reloaded after).

    Returns the full longitudinal model; the mapped outputs become ``C`` when
    every state they use is expressible in the longitudinal states (else ``C``
    has no rows for them and ``output_names`` leaves them out).

    Raises
    ------
    bench.errors.JSBSimMappingError
        If writing a control does not move its ``position`` (the message names the mapping's
        keys: the command property, or the model actuator's ``deviation``).
    RuntimeError
        If ``run_ic`` does not settle.
    """
    from bench.sim import kept_models
    cfg = plant.config
    kept_models.spoil(plant.fdm)      # a model that linearised is never lent to a sweep's case
    plant.reset()  # linearise about the trim point, whatever the plant flew since
    with quiet_jsbsim():
        ev = LongitudinalEvaluator(plant)
        x0, m = ev.x0, plant.n_controls
        zero = np.zeros(m)
        A = np.zeros((5, 5))
        for j, hj in enumerate(_STEPS):
            dx = np.zeros(5)
            dx[j] = hj
            A[:, j] = (ev.f(x0 + dx, zero)[0] - ev.f(x0 - dx, zero)[0]) / (2 * hj)
        B = np.zeros((5, m))
        for i, c in enumerate(cfg.controls.values()):
            d = np.zeros(m)
            d[i] = STEP_CONTROL_FRACTION * (c.limits[1] - c.limits[0])
            f_plus, r_plus = ev.f(x0, d)
            f_minus, r_minus = ev.f(x0, -d)
            realised = r_plus[i] - r_minus[i]
            if not abs(realised) > 0.01 * 2 * d[i]:
                name = list(cfg.controls)[i]
                wrote = (f"plant.controls.{name}.property ({c.property!r})" if c.model_actuator is None else
                         f"plant.controls.{name}.model_actuator.deviation ({c.model_actuator.deviation!r})")
                raise JSBSimMappingError(
                    f"{plant.model_name}: writing {wrote} did not move plant.controls.{name}.position "
                    f"({c.position.property!r}) while linearising: realised {realised:g} of {2 * d[i]:g}"
                    + ("" if c.model_actuator is not None else
                       f"; the model's own actuator moves the surface only as time passes, and the "
                       f"derivatives are per unit of surface position: describe that actuator under "
                       f"plant.controls.{name}.model_actuator (its deviation, bypass and stop "
                       f"properties; a stock JSBSim <actuator> has none, so copy the model and build "
                       f"the actuator as aircraft/flying_wing does), or remove it from the copy and "
                       f"let plant.controls.{name}.actuator (the bench's) stand in for it"))
            _check_command_gain(plant, i, realised / (2 * d[i]) if c.model_actuator is None
                                else ev.bypassed_command_gain(x0, i, d))
            B[:, i] = (f_plus - f_minus) / realised
        alpha_dot_per_q = float(A[1, 2])
    mapped = {name: _EXPRESSIBLE[s.property][0:1] + (float(s.scale) * _EXPRESSIBLE[s.property][1],)
              for name, s in cfg.states.items() if s.property in _EXPRESSIBLE}
    rows, out_names = [], []
    for name, out in cfg.outputs.items():
        if all(s in mapped for s in out.of):
            row = np.zeros(5)
            for s, w in out.of.items():
                row[mapped[s][0]] += w * mapped[s][1]
            rows.append(row)
            out_names.append(name)
    C = np.array(rows).reshape(len(rows), 5)
    info = plant.info()
    trim = {k: info[k] for k in ("aircraft", "speed_fps", "altitude_ft", "mach", "qbar_psf",
                                 "alpha_trim_deg", "theta_trim_deg", "throttle_trim",
                                 "pitch_trim_cmd_norm", "controls_trim", "trim_residuals")}
    trim["alpha_trim_rad"] = plant.alpha_trim_rad
    trim["alpha_dot_per_q"] = alpha_dot_per_q
    model = JSBSimLinearModel(
        A=A, B=B, C=C, D=np.zeros((len(rows), m)), state_names=LONGITUDINAL_STATES,
        state_units=LONGITUDINAL_UNITS,
        input_names=tuple(c.position.property for c in cfg.controls.values()),
        input_units=tuple(c.unit for c in cfg.controls.values()), output_names=tuple(out_names),
        trim=trim, mapped_states=mapped, control_names=tuple(cfg.controls))
    plant.reload()  # bit-for-bit the plant as constructed (see JSBSimPlant.reload)
    return model


def fg_linearization(plant: JSBSimPlant) -> tuple[np.ndarray, np.ndarray, tuple[str, ...]]:
    """JSBSim's own ``FGLinearization`` at the plant's trim point, for comparison with :func:`linearize`.

    Every model actuator of the mapping is set ideal (its ``bypass`` = 1) while it runs:
    FGLinearization holds no actuator states and differentiates over one step, through which
    an actuator (the flying wing's 50-rad/s elevon) would pass almost nothing.  Its inputs are
    JSBSim's normalised commands, not surfaces (the flying wing's ``DeCmd`` is
    ``fcs/elevator-cmd-norm``: one unit is ``position_limit_deg`` of elevon).

    Returns
    -------
    A : ndarray, shape (5, 5)
        Longitudinal block in :data:`LONGITUDINAL_STATES` order.
    B : ndarray, shape (5, n_inputs)
        Its rows for JSBSim's inputs (``ThtlCmd, DaCmd, DeCmd, DrCmd``).
    input_names : tuple of str
        JSBSim's input names.

    It needs an engine (it perturbs the throttle) and leaves dt at 0: the plant is reloaded
    (dt restored, the same trim point, the actuators back in the loop) before returning.
    """
    import jsbsim

    from bench.sim import kept_models
    if plant.throttle_node is None:
        raise RuntimeError(f"{plant.model_name}: FGLinearization needs an engine (it perturbs the throttle)")
    kept_models.spoil(plant.fdm)      # a model that linearised is never lent to a sweep's case
    bypasses = [plant.nodes[c.model_actuator.bypass] for c in plant.config.controls.values()
                if c.model_actuator is not None]
    try:
        for node in bypasses:
            node.set_double_value(1.0)
        with quiet_jsbsim():
            lin = jsbsim.FGLinearization(plant.fdm)
        names = tuple(lin.x_names)
        idx = [names.index(n) for n in FG_STATE_NAMES]
        return (np.array(lin.system_matrix)[np.ix_(idx, idx)], np.array(lin.input_matrix)[idx, :],
                tuple(lin.u_names))
    finally:
        plant.reload()  # restores dt (FGLinearization leaves it at 0) and the exact trim point


def linearize_at(config: JSBSimPlantConfig, speed_fps: float | None = None,
                 altitude_ft: float | None = None, dt_s: float = LINEARIZE_DT_S) -> JSBSimLinearModel:
    """Build the mapped aircraft trimmed at (``speed_fps``, ``altitude_ft``) (default: the
    mapping's trim) and return its full longitudinal model.

    Raises
    ------
    bench.errors.JSBSimMappingError, bench.errors.TrimError
    """
    trim = config.trim.model_copy(update={k: float(v) for k, v in
                                          (("speed_fps", speed_fps), ("altitude_ft", altitude_ft))
                                          if v is not None})
    from bench.sim import kept_models
    with kept_models.not_lending():   # linearised from a fresh load, as it always was
        return linearize(JSBSimPlant(config.model_copy(update={"trim": trim}), dt_s))


def short_period_derivatives(config: JSBSimPlantConfig, speed_fps: float | None = None,
                             altitude_ft: float | None = None,
                             control: str | None = None) -> ShortPeriodDerivatives:
    """Eq. (41) derivatives of a mapped aircraft at a trim point, per controller unit of ``control``.

    The mapping's states must include alpha (``aero/alpha-rad``) and q
    (``velocities/q-rad_sec``); for the shipped mappings the control is in rad
    of surface, so ``M_delta`` is per rad of elevator.

    Raises
    ------
    ValueError
        If the mapping's states lack alpha or q.
    """
    props = {s.property for s in config.states.values()}
    lacking = [p for p in ("aero/alpha-rad", "velocities/q-rad_sec") if p not in props]
    if lacking:
        raise ValueError(f"short-period derivatives need the mapped states to include {lacking} "
                         f"(plant.states maps {sorted(props)})")
    return linearize_at(config, speed_fps, altitude_ft).short_period_derivatives(control)


# ------------------------------------------------------------ the flying wing (the paper's aircraft)
#: The wing's longitudinal states in :data:`LONGITUDINAL_STATES` order, by the names ``bench
#: linearize --json`` and :func:`state_space` give them.
WING_LONGITUDINAL_STATES = ("V_fps", "alpha_rad", "q_rad_s", "theta_rad", "h_ft")


@dataclass(frozen=True)
class ShortPeriodModel:
    """The flying wing's Eq. (41) model at one trim point (ft, s, rad), with its trim and full
    longitudinal model: a view of :func:`linearize`'s :class:`JSBSimLinearModel`
    (:meth:`of`) for ``bench linearize``, ``--json`` and :func:`state_space`."""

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
    #: Full longitudinal model (states WING_LONGITUDINAL_STATES), input elevon position.
    A_long: np.ndarray = field(default=None, repr=False, compare=False)
    B_long: np.ndarray = field(default=None, repr=False, compare=False)

    @classmethod
    def of(cls, model: JSBSimLinearModel) -> "ShortPeriodModel":
        """The Eq. (41) model of a full longitudinal :func:`linearize` of the wing (its elevon)."""
        d, t = model.short_period_derivatives("elevon"), model.trim
        return cls(d.z_alpha_over_u0_per_s, d.m_alpha_per_s2, d.m_q_per_s, d.z_delta_over_u0_per_s,
                   d.m_delta_per_s2, speed_fps=t["speed_fps"], altitude_ft=t["altitude_ft"],
                   alpha_trim_rad=t["alpha_trim_rad"], elevon_trim_rad=t["controls_trim"]["elevon"]["value"],
                   qbar_psf=t["qbar_psf"], mach=t["mach"], throttle_trim=t["throttle_trim"],
                   A_long=model.A, B_long=model.B[:, [model.control_names.index("elevon")]])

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

    characteristic = property(lambda self: self.derivatives.characteristic,
                              doc="D(s) = s^2 + c1 s + c0 of Eqs. 42-43: (c1, c0).")
    short_period_wn_rad_s = property(lambda self: self.derivatives.short_period_wn_rad_s,
                                     doc="Short-period natural frequency, rad/s.")
    short_period_zeta = property(lambda self: self.derivatives.short_period_zeta,
                                 doc="Short-period damping ratio.")

    def state_space(self, which: str = "short_period"):
        """The model as a ``control.StateSpace`` with named signals (input: elevon position, rad).

        ``which``: ``"short_period"`` (Eq. 41, states alpha, q; outputs the states) or
        ``"longitudinal"`` (states :data:`WING_LONGITUDINAL_STATES`; outputs the states).
        """
        import control
        if which == "short_period":
            A, B, names = self.A, self.B, ("alpha_rad", "q_rad_s")
        elif which == "longitudinal":
            A, B, names = self.A_long, self.B_long, WING_LONGITUDINAL_STATES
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
            "longitudinal_states": list(WING_LONGITUDINAL_STATES),
            "A_long": None if self.A_long is None else self.A_long.tolist(),
            "B_long": None if self.B_long is None else self.B_long.tolist(),
        }


def linearize_short_period(speed_fps: float, altitude_ft: float) -> ShortPeriodModel:
    """Trim the flying wing (its nominal mapping) in level flight and return its Eq. (41) model.

    :func:`linearize_at` of :func:`bench.sim.plants.flying_wing.flying_wing_mapping`: the
    elevon is a model actuator, so the derivatives are per rad of elevon position and exclude
    the actuator.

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
    from bench.config.flying_wing import FlyingWingPlantConfig
    from bench.sim.plants.flying_wing import flying_wing_mapping
    cfg = FlyingWingPlantConfig(type="flying_wing", speed_fps=speed_fps, altitude_ft=altitude_ft)
    return ShortPeriodModel.of(linearize_at(flying_wing_mapping(cfg)))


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
