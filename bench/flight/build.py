"""Scenario -> plant + controller + command: the only place that knows both sides.

Controller builders take the validated scenario sections and return a
:class:`controllers.interface.Controller` plus the plain-data design facts
(gains, matrices, the Eq. 25 measure) that go into the run summary.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from bench.config.command_signals import CommandVector
from bench.sim.plant import Plant
from bench.config.scenario import (AlphaAutopilotConfig, Scenario, SimpleControllerConfig,
                            StateSpaceControllerConfig)
from bench.sim.uncertainty import wrap_plant
from controllers.alpha_autopilot import (AlphaLoopDesign, PitchRateInversion,
                                         ShortPeriodDerivatives, alpha_autopilot)
from controllers.adaptive.interface import AdaptiveDesign, AdaptiveLaw
from controllers.augmented import AugmentedLinearController
from controllers.closed_loop import ClosedLoopModel, assemble_closed_loop, contraction_measure
from controllers.interface import Controller
from controllers.linear import NominalController, pi_compensator, state_feedback_compensator


@dataclass
class Assembly:
    """Everything a run needs, built from one scenario."""

    scenario: Scenario
    plant: Plant
    controller: Controller
    command: CommandVector
    design: dict


def adaptive_law(model: ClosedLoopModel, law_cfg, dt_s: float) -> AdaptiveLaw | None:
    """The adaptive law of a scenario's enabled section (``Scenario.adaptive``) for a closed
    loop, or None (the baseline): ``P`` from the section's ``q_diag``."""
    if law_cfg is None:
        return None
    design = AdaptiveDesign.from_model(model, law_cfg.q_diag, dt_s,
                                       q_key=f"{law_cfg.section}.q_diag")
    return law_cfg.build_law(design)


def augment(nominal: NominalController, model: ClosedLoopModel, law_cfg,
            dt_s: float, **labels) -> AugmentedLinearController:
    """Wrap any nominal linear controller: baseline if ``law_cfg`` is None.
    ``labels``: ``control_label``, ``z_labels`` of :class:`AugmentedLinearController`."""
    return AugmentedLinearController(nominal, model, dt_s, adaptive_law(model, law_cfg, dt_s),
                                     **labels)


def build_simple_controller(cfg: SimpleControllerConfig, law_cfg, plant_type: str,
                            dt_s: float, input_gain: float = 1.0) -> tuple[Controller, dict]:
    """The simple example's PI + state feedback on the design plant of Eq. (35); the
    contraction of Eq. (25) is judged on the plant as flown, ``input_gain`` (the
    uncertainty's) times its ``f_u``."""
    from bench.sim.plants.simple import A_NOMINAL, B_NOMINAL, C1_NOMINAL, F_U
    inner = state_feedback_compensator([cfg.k_state])
    # g = K_i: the realisation behind the printed A_hat (READING.md).
    outer = pi_compensator(cfg.k_p, cfg.k_i, integrator_gain=cfg.k_i)
    C2 = np.eye(2)
    nominal = NominalController(C1_NOMINAL, C2, inner, outer)
    model = assemble_closed_loop(A_NOMINAL, B_NOMINAL, C1_NOMINAL, C2, inner, outer)
    bad = model.unstable_eigenvalues()
    if bad.size:      # its reference model (Eq. 11) diverges: nothing to track, for any law
        from bench.errors import ScenarioError
        raise ScenarioError(
            f"controller.k_p, k_i, k_state ({cfg.k_p:g}, {cfg.k_i:g}, {list(cfg.k_state)}): the design "
            f"closed loop A_hat of Eq. (11) on the plant of Eq. (35) is not Hurwitz, so the reference "
            f"model y_model diverges; eigenvalues with real part >= 0: "
            + ", ".join(f"{v.real:.6g}{v.imag:+.6g}j" for v in bad))
    controller = augment(nominal, model, law_cfg, dt_s,
                         z_labels=["phi (integrator)", "x1 (position)", "x2 (velocity)"])
    design = controller.info()
    design["hurwitz"] = model.is_hurwitz()
    design["contraction_measure_eq25"] = contraction_measure(B_NOMINAL, input_gain * F_U[plant_type])
    return controller, design


#: Derivatives computed by another process (a sweep's parent, :func:`known_derivatives`) and
#: handed to this one with its cases (:func:`preset_derivatives`): a worker does not linearise
#: what its parent did.  Keys as in :func:`known_derivatives`.
_PRESET: dict[tuple, ShortPeriodDerivatives] = {}


def preset_derivatives(known: dict[tuple, ShortPeriodDerivatives]) -> None:
    """Take derivatives computed elsewhere by this same code (:func:`known_derivatives`)."""
    _PRESET.update(known)


def known_derivatives(scenario) -> dict[tuple, ShortPeriodDerivatives]:
    """The short-period linearisations a validated ``scenario`` will ask for (its design point
    and its flight condition, for an ``alpha_autopilot`` controller on an aircraft, or a
    ``state_space`` one on the flying wing), computed here: ``{key: derivatives}`` for
    :func:`preset_derivatives`.  A point that cannot be trimmed is left out (the case itself
    reports it)."""
    from bench.errors import TrimError
    plant_cfg, ctrl = scenario.plant, scenario.controller
    if plant_cfg.type == "flying_wing":
        flight = (plant_cfg.speed_fps, plant_cfg.altitude_ft)
    elif plant_cfg.type == "jsbsim" and isinstance(ctrl, AlphaAutopilotConfig):
        flight = (plant_cfg.trim.speed_fps, plant_cfg.trim.altitude_ft)
    else:
        return {}
    points = [flight]
    if isinstance(ctrl, AlphaAutopilotConfig):
        points.insert(0, (ctrl.design_speed_fps, ctrl.design_altitude_ft))
    elif not isinstance(ctrl, StateSpaceControllerConfig):
        return {}
    out = {}
    for speed, altitude in points:
        try:
            out[_derivatives_key(plant_cfg, speed, altitude)] = aircraft_derivatives(plant_cfg, speed, altitude)
        except (TrimError, ValueError):
            continue
    return out


def _derivatives_key(plant_cfg, speed_fps: float, altitude_ft: float) -> tuple:
    """What the derivatives of :func:`aircraft_derivatives` depend on: the flying wing's design
    model is the nominal wing (the point alone); a mapped aircraft's is its whole mapping."""
    if plant_cfg.type == "flying_wing":
        return ("flying_wing", float(speed_fps), float(altitude_ft))
    return ("jsbsim", plant_cfg.model_dump_json(), float(speed_fps), float(altitude_ft))


@functools.lru_cache(maxsize=16)
def design_derivatives(speed_fps: float, altitude_ft: float) -> ShortPeriodDerivatives:
    """Eq. (41) derivatives from linearising the JSBSim flying wing at a trim point (cached)."""
    preset = _PRESET.get(("flying_wing", speed_fps, altitude_ft))
    if preset is not None:
        return preset
    from bench.sim.linearize import linearize_short_period
    return linearize_short_period(speed_fps, altitude_ft).derivatives


@functools.lru_cache(maxsize=16)
def _mapped_derivatives(mapping_json: str, speed_fps: float, altitude_ft: float) -> ShortPeriodDerivatives:
    preset = _PRESET.get(("jsbsim", mapping_json, speed_fps, altitude_ft))
    if preset is not None:
        return preset
    from bench.sim.linearize import short_period_derivatives
    from bench.config.jsbsim import JSBSimPlantConfig
    return short_period_derivatives(JSBSimPlantConfig.model_validate_json(mapping_json),
                                    speed_fps, altitude_ft)


def aircraft_derivatives(plant_cfg, speed_fps: float, altitude_ft: float) -> ShortPeriodDerivatives:
    """Eq. (41) derivatives of the scenario's aircraft (the flying wing or a mapped JSBSim
    model) linearised at (``speed_fps``, ``altitude_ft``), per controller unit of its
    first control (cached per aircraft and point).

    Raises
    ------
    ValueError
        For a plant that is not an aircraft with alpha and q among its states.
    """
    if plant_cfg.type == "flying_wing":
        return design_derivatives(float(speed_fps), float(altitude_ft))
    if plant_cfg.type == "jsbsim":
        return _mapped_derivatives(plant_cfg.model_dump_json(), float(speed_fps), float(altitude_ft))
    raise ValueError(f"plant '{plant_cfg.type}' is not an aircraft: it has no short-period derivatives")


def flight_condition_derivatives(plant_cfg, speed_fps: float, altitude_ft: float,
                                 input_gain: float = 1.0) -> ShortPeriodDerivatives:
    """Eq. (41) derivatives of the aircraft *as flown* at (``speed_fps``, ``altitude_ft``): the
    truth the design is judged against (loop margins, the contraction of Eqs. 25-27, the
    matching condition).  :func:`aircraft_derivatives` but for the flying wing's
    ``plant.aero_scale``, which the true wing carries and its design model, the nominal wing
    the designer knows, does not, and for the scenario's ``uncertainty.input_gain``
    (``input_gain``: the plant receives ``input_gain u``), which scales the control
    derivatives.  The actuator settings do not enter (the derivatives are per unit of
    surface position).

    Raises
    ------
    bench.errors.TrimError, ValueError
        As :func:`aircraft_derivatives`.
    """
    import dataclasses
    from bench.config.flying_wing import AeroScaleConfig
    if plant_cfg.type == "flying_wing" and plant_cfg.aero_scale != AeroScaleConfig():
        d = _scaled_wing_derivatives(tuple(plant_cfg.aero_scale.model_dump().items()),
                                     float(speed_fps), float(altitude_ft))
    else:
        d = aircraft_derivatives(plant_cfg, speed_fps, altitude_ft)
    if input_gain == 1.0:
        return d
    return dataclasses.replace(d, z_delta_over_u0_per_s=input_gain * d.z_delta_over_u0_per_s,
                               m_delta_per_s2=input_gain * d.m_delta_per_s2)


@functools.lru_cache(maxsize=16)
def _scaled_wing_derivatives(aero_scale: tuple, speed_fps: float, altitude_ft: float) -> ShortPeriodDerivatives:
    from bench.config.flying_wing import FlyingWingPlantConfig
    from bench.sim.linearize import linearize_at
    from bench.sim.plants.flying_wing import flying_wing_mapping
    cfg = FlyingWingPlantConfig(type="flying_wing", speed_fps=speed_fps, altitude_ft=altitude_ft,
                                aero_scale=dict(aero_scale))
    return linearize_at(flying_wing_mapping(cfg)).short_period_derivatives()


def linearized_design_plant(plant_cfg, speed_fps: float, altitude_ft: float):
    """``(A, B, C1, C2)`` of Eqs. (2), (4)-(5) from linearising the scenario's aircraft at
    (``speed_fps``, ``altitude_ft``), in the plant's own states, controls and outputs
    (controller units); ``C2 = I`` (full-state inner loop).

    Raises
    ------
    ValueError
        For a plant that is not an aircraft.
    """
    if plant_cfg.type == "flying_wing":            # x = [alpha - alpha_trim, q], u = elevon, y = alpha
        d = design_derivatives(float(speed_fps), float(altitude_ft))
        return d.A, d.B, np.array([[1.0, 0.0]]), np.eye(2)
    if plant_cfg.type == "jsbsim":
        from bench.sim.linearize import linearize_at
        model = linearize_at(plant_cfg, float(speed_fps), float(altitude_ft)).reduced()
        return model.A, model.B, model.C, np.eye(model.A.shape[0])
    raise ValueError(f"controller.design_plant: plant '{plant_cfg.type}' is not an aircraft to "
                     "linearise; give A, B, C1, C2 in controller.matrices")


def actuator_mode(plant) -> tuple[float, float] | None:
    """``(wn_rad_s, zeta)`` of the second-order actuator in front of the aircraft's pitch
    control, for the linear loop margins; None when it has none of that form."""
    plant = getattr(plant, "inner", plant)        # the true plant, not an uncertainty wrapper
    config = getattr(plant, "config", None)       # a mapped JSBSim aircraft's mapping
    return None if config is None else mapping_actuator_mode(config)


def mapping_actuator_mode(mapping) -> tuple[float, float] | None:
    """:func:`actuator_mode` of a JSBSim mapping: its first control's actuator (the bench's,
    or the model's own), when that is second order."""
    control = next(iter(mapping.controls.values()))
    act = control.actuator or control.model_actuator
    if act is None or not hasattr(act, "zeta"):
        return None
    return float(act.wn_rad_s), float(act.zeta)


def build_alpha_autopilot(cfg: AlphaAutopilotConfig, law_cfg, plant_cfg, plant,
                          dt_s: float) -> tuple[Controller, dict]:
    """Fig. 13: PI (Eq. 48, at the design point) + adaptive law on q_c, driving the q inversion, on the
    scenario's aircraft linearised at the design point (never rescheduled)."""
    from bench.analysis.flight_analysis import contraction_analysis, loop_margins
    from bench.errors import TrimError
    try:
        design_d = aircraft_derivatives(plant_cfg, cfg.design_speed_fps, cfg.design_altitude_ft)
    except TrimError as exc:
        raise TrimError(f"controller.design_speed_fps/design_altitude_ft: the design point cannot "
                        f"be trimmed: {exc}") from None
    design = AlphaLoopDesign(design_d, cfg.omega_n_rad_s, cfg.zeta)
    inversion = PitchRateInversion(design_d, design.tau_q_s)
    _, model = design.nominal_controller()
    controller = alpha_autopilot(design, inversion, dt_s, adaptive_law(model, law_cfg, dt_s))
    true_d = flight_condition_derivatives(plant_cfg, plant.speed_fps, plant.altitude_ft,
                                          getattr(plant, "input_gain", 1.0))   # the uncertainty's
    mode = actuator_mode(plant)
    delay_s = getattr(plant, "n_delay", 0) * dt_s          # the uncertainty's transport delay
    facts = {**controller.info(), "alpha_loop": design.as_dict(),
             "design_point": {"speed_fps": cfg.design_speed_fps, "altitude_ft": cfg.design_altitude_ft,
                              "derivatives": design_d.__dict__},
             "flight_condition_derivatives": true_d.__dict__,
             "m_delta_ratio": true_d.m_delta_per_s2 / design_d.m_delta_per_s2,
             "margins": (loop_margins(true_d, design, inversion, *mode, transport_delay_s=delay_s)
                         if mode is not None
                         else "not computed: the pitch control has no second-order actuator"),
             **contraction_analysis(true_d, design, inversion)}
    return controller, facts


def build_state_space_controller(cfg: StateSpaceControllerConfig, law_cfg, plant_cfg,
                                 plant, dt_s: float) -> tuple[Controller, dict]:
    """A user's own controller written as the matrices of Eqs. (2)-(9), NN from Eq. (11)."""
    from bench.config.controller_matrices import check_plant_dimensions
    from controllers.state_space import feedback_lti
    plant_type = plant_cfg.type
    if cfg.design_plant is not None:
        from bench.errors import TrimError
        try:
            linearized = linearized_design_plant(plant_cfg, cfg.design_plant.speed_fps,
                                                 cfg.design_plant.altitude_ft)
        except TrimError as exc:                   # named as the alpha autopilot's design point is
            raise TrimError(f"controller.design_plant: the design point cannot be trimmed: {exc}") from None
        cfg.with_design_plant(*linearized)
    check_plant_dimensions(cfg, plant, plant_type)
    design = cfg.design
    model = design.closed_loop()
    d = design.dims
    z_labels = ([f"xi_{i} (inner-loop state)" for i in range(d["p"])]
                + [f"phi_{i} (outer-loop state)" for i in range(d["q"])]
                + [f"x_{i} (plant state)" for i in range(d["n"])])
    aircraft = plant_type in ("flying_wing", "jsbsim")
    control_label = "pitch control deviation [rad]" if aircraft else "u"
    controller = augment(design.nominal(), model, law_cfg, dt_s, z_labels=z_labels,
                         control_label=control_label)
    facts = {**controller.info(), "hurwitz": model.is_hurwitz(), "dimensions": d,
             "matrices": design.as_dict(),
             "matrix_file": None if cfg.matrix_file is None else str(cfg.matrix_file)}
    f_u = None                   # the true plant's control Jacobian df/du, where it is known
    if plant_type.startswith("simple"):
        from bench.sim.plants.simple import F_U
        f_u = F_U[plant_type]
    elif plant_type == "polynomial":       # its model is known: linearised at the origin
        A_t, B_t = getattr(plant, "inner", plant).model.linearisation()
        B_t = getattr(plant, "input_gain", 1.0) * B_t                    # the uncertainty's
        if A_t.shape == design.A.shape and B_t.shape == design.B.shape:   # every state measured
            f_u = B_t
            facts["true_linearisation"] = {"A": A_t.tolist(), "B": B_t.tolist()}
    elif (aircraft and (plant_type == "flying_wing" or plant_cfg.measures_short_period())
          and actuator_mode(plant) is not None):                        # x = [alpha, q]
        import control
        from bench.analysis.flight_analysis import actuator_model, margins_of_loop, short_period_plant
        true_d = flight_condition_derivatives(plant_cfg, plant.speed_fps, plant.altitude_ft,
                                              getattr(plant, "input_gain", 1.0))
        f_u = true_d.B
        P = control.series(actuator_model(*actuator_mode(plant)), short_period_plant(true_d))
        facts["flight_condition_derivatives"] = true_d.__dict__
        # broken at the elevon command, with the uncertainty's transport delay
        facts["margins_at_elevon"] = margins_of_loop(P, feedback_lti(design), getattr(plant, "n_delay", 0) * dt_s)
    if f_u is not None and f_u.shape == design.B.shape:
        facts["contraction_measure_eq25"] = contraction_measure(design.B, f_u)
    return controller, facts


def build_plant(cfg, dt_s: float) -> Plant:
    """The plant a scenario's ``plant`` section describes, at the step ``dt_s``.

    The configs are schema only (importing them loads neither JSBSim nor numba); this is
    where a section becomes a plant: trimmed, for an aircraft.
    """
    if cfg.type in ("simple_nominal", "simple_true"):
        from bench.sim.plants.simple import simple_plant
        return simple_plant(dt_s, cfg.type == "simple_true", cfg.x0, cfg.state_bound)
    if cfg.type == "polynomial":
        from bench.sim.plants.polynomial import PolynomialModel, PolynomialPlant
        H = np.array(list(cfg.channels.values())) if cfg.channels else None
        model = PolynomialModel(np.array(cfg.exponents), np.array(cfg.F), np.array(cfg.C), H,
                                None if cfg.absolute is None else np.array(cfg.absolute))
        x0 = cfg.x0 if cfg.x0 is not None else (0.0,) * len(cfg.states)
        measured = None if cfg.measured is None else [cfg.states.index(s) for s in cfg.measured]
        return PolynomialPlant(model, dt_s, x0, cfg.state_bound, state_names=cfg.states,
                               channel_names=tuple(cfg.channels), output_labels=cfg.output_labels,
                               info={"plant": "polynomial"}, measured=measured)
    if cfg.type in ("flying_wing", "jsbsim"):       # the wing's mapping, flown by the generic plant
        from bench.sim.plants.flying_wing import flying_wing_mapping
        from bench.sim.plants.jsbsim import JSBSimPlant
        return _inside_its_bounds(JSBSimPlant(flying_wing_mapping(cfg) if cfg.type == "flying_wing"
                                              else cfg, dt_s))
    raise TypeError(f"no plant for plant type {cfg.type!r}")   # the schema admits no other


def _inside_its_bounds(plant):
    """The trimmed aircraft ``plant``, refused if its trim already lies outside its departure
    bounds (``plant.departure``): every run of it would depart at t = 0 and be reported as a
    departure of the loop.  (Checked on the aircraft flown, not on a design point's trim.)

    Raises
    ------
    bench.errors.TrimError
        Naming the aircraft, its condition and the bound it is outside.
    """
    from bench.errors import TrimError
    outside = plant.departure()
    if outside is not None:
        raise TrimError(f"{plant.model_name} trimmed at V = {plant.speed_fps:g} ft/s, h = "
                        f"{plant.altitude_ft:g} ft is outside its departure bounds (plant.departure) "
                        f"already: {outside}; every run would depart at t = 0")
    return plant


def assemble(scenario: Scenario) -> Assembly:
    """Build plant, controller and command for a validated scenario."""
    plant = wrap_plant(build_plant(scenario.plant, scenario.dt_s), scenario.uncertainty,
                       scenario.failures)
    ctrl_cfg = scenario.controller
    if isinstance(ctrl_cfg, SimpleControllerConfig):
        if not scenario.plant.type.startswith("simple"):
            raise ValueError("controller 'simple_pi_state_feedback' flies only the simple plants")
        controller, design = build_simple_controller(ctrl_cfg, scenario.adaptive, scenario.plant.type,
                                                     scenario.dt_s, scenario.uncertainty.input_gain)
    elif isinstance(ctrl_cfg, AlphaAutopilotConfig):
        if scenario.plant.type not in ("flying_wing", "jsbsim"):
            raise ValueError("controller 'alpha_autopilot' flies only aircraft (plant type "
                             f"flying_wing or jsbsim), not '{scenario.plant.type}'")
        controller, design = build_alpha_autopilot(ctrl_cfg, scenario.adaptive, scenario.plant, plant,
                                                   scenario.dt_s)
    elif isinstance(ctrl_cfg, StateSpaceControllerConfig):
        controller, design = build_state_space_controller(ctrl_cfg, scenario.adaptive, scenario.plant,
                                                          plant, scenario.dt_s)
    else:  # pragma: no cover - the schema admits no other controller
        raise TypeError(f"no builder for controller {type(ctrl_cfg).__name__}")
    command = scenario.build_command()
    check_dimensions(plant, controller, command)
    return Assembly(scenario, plant, controller, command, design)


def check_dimensions(plant: Plant, controller: Controller, command: CommandVector) -> None:
    """Refuse a plant, controller and command that do not fit together (never broadcast).

    The step too: the scenario's ``dt_s`` is handed to the plant and to the controller
    builder separately, and a controller integrating over another step than the plant
    flies would be flown at the wrong rate without a sign in the log.

    Raises
    ------
    ValueError
        Naming the sizes (or the steps) that differ.
    """
    problems = []
    if controller.dt_s != plant.dt_s:
        problems.append(f"the controller steps at dt_s = {controller.dt_s!r} s, the plant at "
                        f"dt_s = {plant.dt_s!r} s: both must fly the scenario's one dt_s")
    if command.n_outputs != plant.n_outputs:
        problems.append(f"the command section gives {command.n_outputs} signal(s) but the plant "
                        f"has {plant.n_outputs} controlled output(s): give one per output")
    if controller.n_commands != plant.n_outputs:
        problems.append(f"the controller tracks {controller.n_commands} output(s), the plant "
                        f"has {plant.n_outputs}")
    if controller.n_plant_inputs != plant.n_controls:
        problems.append(f"the controller drives {controller.n_plant_inputs} input(s), the plant "
                        f"has {plant.n_controls}")
    else:
        from collections import Counter
        from bench.sim.runner import log_columns
        twice = [name for name, n in Counter(log_columns(plant, controller)).items() if n > 1]
        if twice:     # the log is written after the flight: Parquet refuses duplicate names
            problems.append(
                f"the log would hold two columns named {', '.join(map(repr, twice))}: the plant's "
                f"channels (plant.channels, and a mapped control's <name>_cmd/_act/_act_rate/_pos_<unit> "
                f"columns) share the log with time_s, y_cmd, y and the controller's signals; rename "
                f"the channel (or set the control's log_channels: false)")
    if problems:
        raise ValueError("; ".join(problems))
