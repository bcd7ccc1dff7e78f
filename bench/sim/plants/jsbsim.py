"""Any JSBSim aircraft as a bench plant, flown through a scenario's mapping.

The mapping (:class:`bench.config.jsbsim.JSBSimPlantConfig`) names the
model, the trim condition, the controls, the states, the outputs, extra logged
channels and the departure bounds.  The plant loads the model on a spherical
non-rotating planet (the flying wing's planet), point-mass gravity, frozen
fuel, gear up, terrain far below, console quiet; checks every property name
of the mapping; trims in level, wings-level flight; and advances the model at
the fixed step ``dt_s``.

Conventions (binding for the controllers)
-----------------------------------------
* ``u[i]`` (controls in YAML order, controller units) is the *deviation from
  the trimmed control*.  JSBSim's trim leaves its answer in the model's own
  trim input (``fcs/pitch-trim-cmd-norm``, ``fcs/throttle-cmd-norm``), not in
  the command property the bench writes.  The plant reads back, after trim,
  the command property's value ``p_trim`` and the realised control
  ``v_trim`` (``position``, e.g. the elevator surface in rad), and then writes
  ``property = p_trim + M(v_trim + e) - M(v_trim)`` where ``e`` is the bench
  actuator's output (or ``u`` clipped to the travel when there is no bench
  actuator) and ``M`` the control's map (``scale * v`` or piecewise linear).
  ``u = 0`` thus writes ``p_trim`` exactly and holds the trimmed surface; the
  trim input stays where JSBSim left it.  The map must describe how the model
  turns (command + trim) into the surface for a piecewise map to be exact.
* ``x[j]`` (states in YAML order) ``= scale_j (property_j - property_j at trim)``,
  a preallocated array reused every step (copy it if you keep it); zeros at reset.
* ``y = C x`` (outputs in YAML order, ``C`` from the outputs' ``of`` weights),
  a preallocated array of shape ``(n_outputs,)``.
* throttle is held at its trim value (no autothrottle).

Bench actuator (optional, per control), in deviation coordinates ``e`` with
the control's absolute travel ``limits`` as its position limit: the command
``u`` is clipped to the travel; the linear part (second order ``wn^2 / (s^2 +
2 zeta wn s + wn^2)`` or first order ``1 / (tau s + 1)``) is advanced by its
exact zero-order-hold transition over ``dt_s``; then the step ``e_new - e``
is clipped to ``rate_limit * dt_s`` and ``e_new`` to the travel, the rate state
is clipped to the rate limit and zeroed where it pushes into a stop (no
wind-up).  In the linear regime the response is exact at any ``dt_s``; the
limits are honoured exactly at every step.  The model's own actuators (the
F-16's kinematic elevator, for example) stay in series behind it.

Errors: an unknown model or property raises
:class:`bench.errors.JSBSimMappingError` (a ``ValueError``)
naming the scenario key; a failed trim raises
:class:`bench.errors.TrimError` naming the flight condition.
"""

from __future__ import annotations

import bisect
import math
import os
import re
import tempfile
import xml.etree.ElementTree as ET
from typing import Callable

import jsbsim
import numpy as np
import scipy.linalg

from bench.errors import JSBSimMappingError, TrimError
from bench.sim.plant import Plant
from bench.config.jsbsim import (BoundConfig, ControlConfig, FirstOrderActuatorConfig, JSBSimPlantConfig,
                                        SecondOrderActuatorConfig, resolve_model)
from bench.sim.plants.jsbsim_console import quiet_jsbsim
from bench.sim.plants.sampled import (FIRST_ORDER, SECOND_ORDER, A, M, SampledMap, actuator_step,
                                  no_actuator_row)
from bench.sim.plants.trim_tolerances import (TERRAIN_CLEARANCE_FT, TERRAIN_ELEVATION_FT, TRIM_SATURATION_MARGIN,
                                          TRIM_TOL_QDOT_RAD_S2, TRIM_TOL_UDOT_FT_S2, TRIM_TOL_WDOT_FT_S2)
from bench.resources import RESOURCE_ROOT, shipped_label

__all__ = ["JSBSimPlant", "JSBSimPlantConfig", "BenchActuator",
           "load_fdm", "PLANET_SOURCE"]

#: The planet every mapped aircraft flies on: the flying wing's spherical, non-rotating Earth
#: (one definition, in the generated model file; extracted and handed to ``load_planet``).
PLANET_SOURCE = RESOURCE_ROOT / "aircraft" / "flying_wing" / "flying_wing.xml"

#: Properties the plant itself needs (trim, residuals, departure, info); all must exist.
_BUILTIN = {
    "V_fps": "velocities/vt-fps", "alpha_rad": "aero/alpha-rad", "q_rad_s": "velocities/q-rad_sec",
    "theta_rad": "attitude/theta-rad", "phi_rad": "attitude/phi-rad", "beta_rad": "aero/beta-rad",
    "h_ft": "position/h-sl-ft", "mach": "velocities/mach", "qbar_psf": "aero/qbar-psf",
    "udot": "accelerations/udot-ft_sec2", "wdot": "accelerations/wdot-ft_sec2",
    "qdot": "accelerations/qdot-rad_sec2", "pitch_trim_norm": "fcs/pitch-trim-cmd-norm",
    "gear_cmd_norm": "gear/gear-cmd-norm", "gear_pos_norm": "gear/gear-pos-norm",
}
#: The departure every JSBSim run has besides its mapping's: the CG within
#: :data:`TERRAIN_CLEARANCE_FT` of the terrain the bench sets (on ``position/h-sl-ft``, which the
#: flat terrain turns into the height above it; a height-above-ground read would query the
#: terrain every step).
TERRAIN_FLOOR_FT = TERRAIN_ELEVATION_FT + TERRAIN_CLEARANCE_FT
TERRAIN_BOUND = ("terrain", BoundConfig(
    property="position/h-sl-ft", min=TERRAIN_FLOOR_FT, unit="ft",
    message=(f"flew into the terrain: altitude {{value:.0f}} ft, within {TERRAIN_CLEARANCE_FT:g} ft of "
             f"the ground the bench flies over ({TERRAIN_ELEVATION_FT:g} ft above sea level)")))

#: What each axis of JSBSim's longitudinal trim (``do_trim(0)``) is zeroed with, for its "not
#: trimmable" message: the throttle zeroes udot, alpha wdot, the pitch trim qdot.
_TRIM_AXES = {
    "udot": "udot (the throttle's range cannot balance thrust against drag)",
    "wdot": "wdot (no alpha in the model's trim range makes the lift that balances the weight: "
            "too slow or too high for its maximum lift)",
    "qdot": "qdot (the pitch trim's range cannot balance the pitching moment)",
}

#: Present only on models with an engine.
_THROTTLE = "fcs/throttle-cmd-norm"
_THRUST = "propulsion/engine/thrust-lbs"


# ------------------------------------------------------------------ console, loading
def _planet_file(directory: str) -> str:
    """Write the flying wing's ``<planet>`` element as a stand-alone planet file; return its path."""
    planet = ET.parse(PLANET_SOURCE).getroot().find("planet")
    if planet is None:
        raise RuntimeError(f"{PLANET_SOURCE} has no <planet> element")
    path = os.path.join(directory, "planet.xml")
    ET.ElementTree(planet).write(path, xml_declaration=True, encoding="utf-8")
    return path


def load_fdm(model: str, dt_s: float) -> tuple[jsbsim.FGFDMExec, str]:
    """Load ``model`` (stock name or directory) quietly on the non-rotating planet.

    Returns the FDM and the model's name.  ``dt_s`` is set before loading (the
    FCS components fix their step at load).
    """
    aircraft_dir, name = resolve_model(model)
    with quiet_jsbsim() as log, tempfile.TemporaryDirectory() as tmp:
        fdm = jsbsim.FGFDMExec(jsbsim.get_default_root_dir())
        fdm.set_debug_level(0)
        fdm.set_aircraft_path(str(aircraft_dir))
        fdm.set_dt(dt_s)
        if not fdm.load_planet(_planet_file(tmp), False):
            raise RuntimeError("JSBSim could not load the spherical non-rotating planet")
        try:
            loaded = fdm.load_model(name)
        except Exception as exc:   # jsbsim's own exceptions (an XML parse error) are not exported
            reason = " ".join(str(exc).split())
            raise JSBSimMappingError(f"model {model!r}: JSBSim could not load "
                                     f"{aircraft_dir / name}: {reason}") from None
        if not loaded:         # JSBSim says why in the last line it logged
            lines = [line.strip() for line in "".join(log.parts).splitlines() if line.strip()]
            raise JSBSimMappingError(f"model {model!r}: JSBSim could not load {aircraft_dir / name}"
                                     + (f": {lines[-1]}" if lines else ""))
    fdm["simulation/gravity-model"] = 0   # point-mass gravity of the spherical planet
    fdm["propulsion/fuel_freeze"] = 1     # constant mass: the pitch-plane study assumes it
    return fdm, name


# ------------------------------------------------------------------ maps, actuator
def _control_map(cfg: ControlConfig) -> Callable[[float], float]:
    """The control's map ``M``: controller value -> property value (clamped at a map's ends)."""
    if cfg.scale is not None:
        k = float(cfg.scale)
        return lambda v: k * v
    xs = [float(b[0]) for b in cfg.map]
    ys = [float(b[1]) for b in cfg.map]
    last = len(xs) - 2

    def piecewise(v: float) -> float:
        if v <= xs[0]:
            return ys[0]
        if v >= xs[-1]:
            return ys[-1]
        i = min(bisect.bisect_right(xs, v) - 1, last)
        return ys[i] + (ys[i + 1] - ys[i]) * (v - xs[i]) / (xs[i + 1] - xs[i])
    return piecewise


class BenchActuator:
    """The optional bench actuator of one control, in deviation coordinates (see module doc).

    Its parameters are one row of :class:`bench.sim.plants.sampled.A` and its state ``(e, rate)``
    a pair, stepped by the compiled :func:`bench.sim.plants.sampled.actuator_step` (the one the
    compiled flight loop uses).

    Parameters
    ----------
    cfg : SecondOrderActuatorConfig, FirstOrderActuatorConfig or None
        ``None``: no dynamics, the command clipped to the travel.
    dt_s : float
        Step, s.
    """

    def __init__(self, cfg, dt_s: float):
        self.cfg = cfg
        self.dt_s = dt_s
        p = no_actuator_row()              # travel set by set_travel()
        p[A.dt] = dt_s
        if isinstance(cfg, SecondOrderActuatorConfig):
            wn, z = cfg.wn_rad_s, cfg.zeta
            a = np.array([[0.0, 1.0, 0.0], [-wn * wn, -2 * z * wn, wn * wn], [0.0, 0.0, 0.0]])
            phi = scipy.linalg.expm(a * dt_s)   # exact ZOH of [e, rate] with the command held
            p[A.kind], p[A.rate_limit] = SECOND_ORDER, cfg.rate_limit_per_s
            p[[A.p0, A.p1, A.p2, A.p3, A.p4, A.p5]] = (phi[0, 0], phi[0, 1], phi[0, 2],
                                                       phi[1, 0], phi[1, 1], phi[1, 2])
        elif isinstance(cfg, FirstOrderActuatorConfig):
            p[A.kind], p[A.rate_limit] = FIRST_ORDER, cfg.rate_limit_per_s
            p[A.decay] = math.exp(-dt_s / cfg.time_constant_s)
        self.params = p
        self.state = np.zeros(2)           # [e, rate]

    @property
    def lo(self) -> float:
        return float(self.params[A.lo])

    @property
    def hi(self) -> float:
        return float(self.params[A.hi])

    @property
    def rate_limit(self) -> float:
        return float(self.params[A.rate_limit])

    @property
    def e(self) -> float:
        """Output (deviation from trim), controller units."""
        return float(self.state[0])

    @property
    def rate(self) -> float:
        """Rate state, controller units per second."""
        return float(self.state[1])

    def set_travel(self, lo: float, hi: float) -> None:
        """Position limits in deviation coordinates (absolute travel minus the trimmed value)."""
        self.params[A.lo], self.params[A.hi] = float(lo), float(hi)

    def reset(self) -> None:
        self.state[:] = 0.0

    def step(self, u: float) -> float:
        """Advance one step with the deviation command ``u`` held; return the new output ``e``."""
        return actuator_step(self.params, self.state, float(u))


# ------------------------------------------------------------------ the plant
class JSBSimPlant(Plant):
    """A mapped JSBSim aircraft trimmed in level flight (see the module docstring).

    Parameters
    ----------
    config : JSBSimPlantConfig
        The mapping.
    dt_s : float
        Step, s (JSBSim's integration step and the control period).

    Raises
    ------
    JSBSimMappingError
        Unknown model or property (the message names the scenario key).
    TrimError
        If the aircraft cannot be trimmed at the flight condition.
    """

    def __init__(self, config: JSBSimPlantConfig, dt_s: float):
        if not dt_s > 0:
            raise ValueError(f"dt_s must be > 0, got {dt_s}")
        self.config = config
        self.dt_s = float(dt_s)
        self.speed_fps = float(config.trim.speed_fps)
        self.altitude_ft = float(config.trim.altitude_ft)

        self.control_names = tuple(config.controls)
        self.state_names = tuple(config.states)
        self.n_controls = len(config.controls)
        self.n_states = len(config.states)
        self.n_outputs = len(config.outputs)
        self.output_names = tuple(config.outputs)
        self.output_labels = tuple(o.label for o in config.outputs.values())
        self.output_label = self.output_labels[0]
        self.output_display = tuple((o.display_label or o.label, float(o.display_scale))
                                    for o in config.outputs.values())
        C = np.zeros((self.n_outputs, self.n_states))
        for i, out in enumerate(config.outputs.values()):
            for state, w in out.of.items():
                C[i, self.state_names.index(state)] = w
        self.C = C
        self._x = np.zeros(self.n_states)
        self._y = np.zeros(self.n_outputs)

        self.maps = tuple(_control_map(c) for c in config.controls.values())
        self.actuators = tuple(BenchActuator(c.actuator, self.dt_s) for c in config.controls.values())
        #: The controls whose cmd, act, act_rate and pos columns are logged (after the channels).
        self._logged_controls = tuple(i for i, c in enumerate(config.controls.values()) if c.log_channels)
        self.channel_names = tuple(config.channels) + tuple(
            f"{name}_{part}_{c.unit}{suffix}" for name, c in config.controls.items() if c.log_channels
            for part, suffix in (("cmd", ""), ("act", ""), ("act_rate", "_s"), ("pos", "")))
        self.reload()

    def reload(self) -> np.ndarray:
        """Load the model afresh and trim it: the plant exactly as constructed; return ``x``.

        The first trim of a freshly loaded model ends ~1e-16 away from every later
        one, and linearising leaves state JSBSim does not expose that moves later
        trims by ~1e-13; so the plant trims twice here, and the linearizer calls
        this afterwards: every reset then lands on the same trim point, bit for bit.
        """
        from bench.sim import kept_models   # a sweep's case: a kept model, restored as loaded
        model = self.config.model
        self.fdm = kept_models.load((model, self.dt_s), lambda: load_fdm(model, self.dt_s)[0])
        self.model_name = resolve_model(model)[1]
        self._resolve_nodes()
        # Defaults of the control properties right after load: written again before every trim.
        self._control_load_values = tuple(n.get_double_value() for n in self._control_nodes)
        self.reset()
        return self.reset()

    # -------------------------------------------------------------- properties
    def _resolve_nodes(self) -> None:
        """Find every property of the mapping; one error naming each unknown one and its key."""
        pm = self.fdm.get_property_manager()
        cfg = self.config
        wanted: list[tuple[str, str]] = [(f"plant.set_before_trim.{p}", p) for p in cfg.set_before_trim]
        for name, c in cfg.controls.items():
            wanted += [(f"plant.controls.{name}.property", c.property),
                       (f"plant.controls.{name}.position.property", c.position.property)]
            if c.model_actuator is not None:
                wanted += [(f"plant.controls.{name}.model_actuator.{key}", getattr(c.model_actuator, key))
                           for key in ("deviation", "bypass", "deviation_min", "deviation_max", "rate")
                           if getattr(c.model_actuator, key) is not None]
        wanted += [(f"plant.states.{n}.property", s.property) for n, s in cfg.states.items()]
        wanted += [(f"plant.channels.{n}.property", s.property) for n, s in cfg.channels.items()]
        wanted += [(f"plant.departure.{n}.property", b.property) for n, b in cfg.departure.items()]
        wanted += [(f"(bench, {key})", prop) for key, prop in _BUILTIN.items()]
        nodes, missing = {}, []
        for key, prop in wanted:
            node = pm.get_node(prop)
            if node is None:
                missing.append(f"{key}: {prop!r}")
            nodes[prop] = node
        if missing:
            raise JSBSimMappingError(f"model {cfg.model!r} has no property named in the mapping: "
                                     + "; ".join(missing))
        self.nodes = nodes
        self.node = {key: nodes[prop] for key, prop in _BUILTIN.items()}
        self.throttle_node = pm.get_node(_THROTTLE)
        self.thrust_node = pm.get_node(_THRUST)
        self._control_nodes = tuple(nodes[c.property] for c in cfg.controls.values())
        self._position_getters = tuple((nodes[c.position.property].get_double_value, float(c.position.scale))
                                       for c in cfg.controls.values())
        self._state_getters = tuple((nodes[s.property].get_double_value, float(s.scale))
                                    for s in cfg.states.values())

    def position(self, i: int) -> float:
        """Realised value of control ``i`` (absolute, controller units), read back from the model."""
        get, scale = self._position_getters[i]
        return get() * scale

    # -------------------------------------------------------------- trim / reset
    def _trim(self) -> None:
        """Trim in level, wings-level flight at the configured condition; raise TrimError."""
        cfg, fdm, n = self.config, self.fdm, self.node
        where = f"{self.model_name}: V = {self.speed_fps:g} ft/s, h = {self.altitude_ft:g} ft"
        if not self.altitude_ft > TERRAIN_FLOOR_FT:
            raise TrimError(f"trim failed at {where}: that is at or below the terrain the bench "
                            f"flies over ({TERRAIN_ELEVATION_FT:g} ft above sea level) and its "
                            f"{TERRAIN_CLEARANCE_FT:g}-ft clearance: fly above {TERRAIN_FLOOR_FT:g} ft")
        # InitModel() of every model (engine spools, FCS integrators and kinematics, integrator
        # histories): nothing of a flown run carries into the trim. It also zeroes the FCS inputs and
        # lowers the gear, so everything the bench sets comes after it.
        with quiet_jsbsim():
            fdm.reset_to_initial_conditions(2)   # bit 2: without its own run_ic
        for prop, value in cfg.set_before_trim.items():
            self.nodes[prop].set_double_value(value)
        for node, value in zip(self._control_nodes, self._control_load_values):
            node.set_double_value(value)
        n["pitch_trim_norm"].set_double_value(0.0)
        if self.throttle_node is not None:
            self.throttle_node.set_double_value(0.0)
        n["gear_cmd_norm"].set_double_value(0.0)
        n["gear_pos_norm"].set_double_value(0.0)
        for name, value in (("ic/lat-geod-deg", 0.0), ("ic/long-gc-deg", 0.0), ("ic/psi-true-deg", 90.0),
                            ("ic/phi-deg", 0.0), ("ic/beta-deg", 0.0), ("ic/alpha-deg", 0.0),
                            ("ic/h-sl-ft", self.altitude_ft),
                            ("ic/vt-fps", self.speed_fps), ("ic/gamma-deg", 0.0), ("ic/p-rad_sec", 0.0),
                            ("ic/q-rad_sec", 0.0), ("ic/r-rad_sec", 0.0),
                            ("ic/terrain-elevation-ft", TERRAIN_ELEVATION_FT)):
            fdm[name] = value
        failed = None
        with quiet_jsbsim() as log:
            fdm["propulsion/set-running"] = -1
            fdm.run_ic()
            try:
                fdm.do_trim(0)  # longitudinal: alpha, throttle, pitch trim for udot = wdot = qdot = 0
            except jsbsim.TrimFailureError:
                axes = re.findall(r"Sorry, (\w+) doesn't appear to be trimmable", "".join(log.parts))
                failed = ("JSBSim's trim did not converge"
                          + (f"; not trimmable: {', '.join(_TRIM_AXES.get(a, a) for a in sorted(set(axes)))}"
                             if axes else ""))
        if failed:
            if fdm.get_propulsion().get_num_engines() == 0:
                failed += ("; the model has no engine (its <propulsion> holds none), and a level "
                           "trim needs thrust to balance the drag")
            raise TrimError(f"trim failed at {where}: {failed}")
        bad = [f"{k} = {v:.3g} {unit} (tolerance {tol:g})" for k, v, tol, unit in (
            ("udot", n["udot"].get_double_value(), TRIM_TOL_UDOT_FT_S2, "ft/s^2"),
            ("wdot", n["wdot"].get_double_value(), TRIM_TOL_WDOT_FT_S2, "ft/s^2"),
            ("qdot", n["qdot"].get_double_value(), TRIM_TOL_QDOT_RAD_S2, "rad/s^2")) if not abs(v) <= tol]
        throttle = self.throttle_node.get_double_value() if self.throttle_node is not None else math.nan
        if throttle >= 1 - TRIM_SATURATION_MARGIN:
            bad.append(f"throttle saturated at full ({throttle:.3f}): not enough thrust")
        if throttle <= TRIM_SATURATION_MARGIN:
            bad.append(f"throttle saturated at idle ({throttle:.3f}): too much thrust")
        for i, (name, c) in enumerate(cfg.controls.items()):
            v, (lo, hi) = self.position(i), c.limits
            margin = TRIM_SATURATION_MARGIN * (hi - lo)
            if not lo + margin < v < hi - margin:
                bad.append(f"control {name} at {v:+.4g} {c.unit}, on or beyond its travel "
                           f"[{lo:g}, {hi:g}] {c.unit}")
        if bad:
            raise TrimError(f"trim failed at {where}: {'; '.join(bad)} (alpha "
                            f"{math.degrees(n['alpha_rad'].get_double_value()):.2f} deg, throttle "
                            f"{throttle:.3f}, pitch trim {n['pitch_trim_norm'].get_double_value():+.3f})")

    def reset(self) -> np.ndarray:
        """Re-trim from the same initial condition (deterministic) and return ``x`` (zeros)."""
        self._trim()
        n, cfg = self.node, self.config
        self.trim_residuals = {"udot_ft_s2": n["udot"].get_double_value(),
                               "wdot_ft_s2": n["wdot"].get_double_value(),
                               "qdot_rad_s2": n["qdot"].get_double_value()}
        self.alpha_trim_rad = n["alpha_rad"].get_double_value()
        self.theta_trim_rad = n["theta_rad"].get_double_value()
        self.trim_mach = n["mach"].get_double_value()
        self.trim_qbar_psf = n["qbar_psf"].get_double_value()
        self.pitch_trim_norm = n["pitch_trim_norm"].get_double_value()
        self.throttle_trim = (self.throttle_node.get_double_value() if self.throttle_node is not None
                              else math.nan)
        self.trim_thrust_lbs = (self.thrust_node.get_double_value() if self.thrust_node is not None
                                else math.nan)
        self.property_trims = tuple(node.get_double_value() for node in self._control_nodes)
        self.control_trims = tuple(self.position(i) for i in range(self.n_controls))
        self.state_trims = tuple(get() for get, _ in self._state_getters)
        writers = []
        for i, c in enumerate(self.config.controls.values()):
            act, m, v0, p0 = self.actuators[i], self.maps[i], self.control_trims[i], self.property_trims[i]
            if c.model_actuator is None:    # the model's own actuator clips its command itself
                act.set_travel(c.limits[0] - v0, c.limits[1] - v0)
            act.reset()
            if c.scale is not None:
                k = float(c.scale)
                write = (lambda set_, p0, k: lambda e: set_(p0 + k * e))(
                    self._control_nodes[i].set_double_value, p0, k)
            else:
                m0 = m(v0)
                write = (lambda set_, p0, m, v0, m0: lambda e: set_(p0 + (m(v0 + e) - m0)))(
                    self._control_nodes[i].set_double_value, p0, m, v0, m0)
            writers.append((act.step, write))
        self._writers = tuple(writers)
        self._states = tuple((j, get, scale, trim) for j, ((get, scale), trim)
                             in enumerate(zip(self._state_getters, self.state_trims)))
        self._channel_getters = tuple((self.nodes[s.property].get_double_value, float(s.scale))
                                      for s in cfg.channels.values())
        self._bounds = tuple(
            (name, self.nodes[b.property].get_double_value, b.property,
             -math.inf if b.min is None else b.min, math.inf if b.max is None else b.max,
             self.nodes[b.property].get_double_value() if b.relative_to_trim else 0.0, b.relative_to_trim,
             float(b.scale), b)
            for name, b in (*cfg.departure.items(), TERRAIN_BOUND))
        self._x[:] = 0.0
        self._y[:] = 0.0
        self._map = self._sampled_map()
        return self._x

    def _sampled_map(self) -> SampledMap | None:
        """The per-step reads and writes as data at the current trim (:mod:`bench.sim.plants.sampled`),
        for the compiled flight loop; None when a control has a piecewise map (not data yet).

        The map holds its own copy of the actuators' parameters and state (zero at reset)."""
        cfg = self.config
        if any(c.scale is None for c in cfg.controls.values()):
            return None
        reads: list = []
        where: dict[str, int] = {}

        def index(prop: str) -> int:         # each property read once per step
            if prop not in where:
                where[prop] = len(reads)
                reads.append(self.nodes[prop])
            return where[prop]
        x_index = [index(st.property) for st in cfg.states.values()]
        ch_index, ch_scale, ch_kind, ch_offset = [], [], [], []
        for ch in cfg.channels.values():
            ch_index.append(index(ch.property))
            ch_scale.append(float(ch.scale))
            ch_kind.append(0.0)
            ch_offset.append(0.0)
        for i, c in enumerate(cfg.controls.values()):          # cmd, act, act_rate, pos
            if not c.log_channels:
                continue
            v0 = self.control_trims[i]
            ch_index += [i, i, i, index(c.position.property)]
            ch_scale += [1.0, 1.0, 1.0, float(c.position.scale)]
            ch_kind += [1.0, 2.0, 3.0, 0.0]
            ch_offset += [v0, v0, 0.0, 0.0]
        b_index, b_scale, b_offset, b_lo, b_hi = [], [], [], [], []
        for _, _, prop, lo, hi, ref, _, scale, _ in self._bounds:
            b_index.append(index(prop))
            b_scale.append(scale)
            b_offset.append(-ref)
            b_lo.append(lo)
            b_hi.append(hi)
        return SampledMap(
            fdm=self.fdm, reads=tuple(reads), writes=self._control_nodes, x=self._x,
            arrays={M.x_index: x_index, M.x_scale: [s for _, s in self._state_getters],
                    M.x_offset: [-t for t in self.state_trims], M.C: self.C,
                    M.ch_index: ch_index, M.ch_scale: ch_scale, M.ch_kind: ch_kind,
                    M.ch_offset: ch_offset, M.finite_index: x_index,
                    M.b_index: b_index, M.b_scale: b_scale, M.b_offset: b_offset,
                    M.b_lo: b_lo, M.b_hi: b_hi,
                    M.act: np.array([a.params for a in self.actuators]).reshape(-1, len(A)),
                    M.act_state: np.zeros((self.n_controls, 2)),
                    M.w_p0: list(self.property_trims),
                    M.w_scale: [float(c.scale) for c in cfg.controls.values()]})

    def sampled_map(self) -> SampledMap | None:
        return self._map

    def departure_reason(self, code: int) -> str:
        """The message of departure ``code`` of :meth:`sampled_map` (the same as :meth:`departure`'s)."""
        if code < self.n_states:
            return f"non-finite state {self.state_names[code]}"
        name, get, prop, lo, hi, ref, rel, scale, bound = self._bounds[code - self.n_states]
        value = (get() - ref) * scale
        if bound.message is not None:
            return bound.message.format(value=value, abs_value=abs(value), min=lo, max=hi)
        what = f"{prop} - trim" if rel else prop
        if scale != 1.0:
            what = f"{scale:g} ({what})"
        unit = f" {bound.unit}" if bound.unit else ""
        return f"{name}: {what} = {value:.4g}{unit} outside [{lo:g}, {hi:g}]{unit}"

    # -------------------------------------------------------------- stepping
    def step(self, u: np.ndarray) -> np.ndarray:
        """Hold the control deviations ``u`` (controller units) for one step; return ``x``."""
        for i, (act_step, write) in enumerate(self._writers):
            write(act_step(float(u[i])))
        self.fdm.run()
        x = self._x
        for j, get, scale, trim in self._states:
            x[j] = scale * (get() - trim)
        return x

    def output(self) -> np.ndarray:
        """Controlled outputs ``y = C x`` at the current time, shape ``(n_outputs,)`` (reused array)."""
        np.dot(self.C, self._x, out=self._y)
        return self._y

    @property
    def output_matrix(self) -> np.ndarray:
        return self.C

    def write_channels(self, out: np.ndarray, u: np.ndarray) -> None:
        k = 0
        for get, scale in self._channel_getters:
            out[k] = get() * scale
            k += 1
        for i in self._logged_controls:
            act = self.actuators[i]
            v0 = self.control_trims[i]
            ui = float(u[i])
            out[k] = v0 + (act.lo if ui < act.lo else act.hi if ui > act.hi else ui)
            out[k + 1] = v0 + act.e
            out[k + 2] = act.rate
            out[k + 3] = self.position(i)
            k += 4

    def departure(self) -> str | None:
        for j, get, scale, trim in self._states:
            if not math.isfinite(get()):
                return self.departure_reason(j)
        for b, (name, get, prop, lo, hi, ref, rel, scale, _) in enumerate(self._bounds):
            if not lo <= (get() - ref) * scale <= hi:
                return self.departure_reason(self.n_states + b)
        return None

    def info(self) -> dict:
        cfg = self.config
        return {
            "aircraft": self.model_name, "model": shipped_label(cfg.model), "speed_fps": self.speed_fps,
            "altitude_ft": self.altitude_ft, "mach": self.trim_mach, "qbar_psf": self.trim_qbar_psf,
            "alpha_trim_deg": math.degrees(self.alpha_trim_rad),
            "theta_trim_deg": math.degrees(self.theta_trim_rad),
            "throttle_trim": self.throttle_trim, "pitch_trim_cmd_norm": self.pitch_trim_norm,
            "controls_trim": {name: {"value": v, "unit": c.unit, "property_value": p}
                              for (name, c), v, p in zip(cfg.controls.items(), self.control_trims,
                                                         self.property_trims)},
            "states_trim": {name: v for name, v in zip(self.state_names, self.state_trims)},
            "trim_residuals": dict(self.trim_residuals), "dt_s": self.dt_s,
            **({} if self.thrust_node is None else {"thrust_trim_lbs": self.trim_thrust_lbs}),
            "mapping": {**cfg.model_dump(exclude={"info"}), "model": shipped_label(cfg.model)},
            **cfg.info,
        }
