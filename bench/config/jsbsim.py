"""Scenario configuration of a mapped JSBSim aircraft (``plant.type: jsbsim``).

The plant section says which JSBSim model to fly and how the bench talks to
it; nothing about an aircraft is hard-coded in :mod:`bench.sim.plants.jsbsim`.
Layout (every key is checked; see ``docs/jsbsim_aircraft.md`` for a worked
example and ``scenarios/aircraft/f16.yaml`` for a shipped one)::

    plant:
      type: jsbsim
      model: f16                 # a model of the jsbsim wheel, or a directory <dir>/<dir-name>.xml
                                 # (a relative directory is taken beside the scenario file)
      trim: {speed_fps: 300, altitude_ft: 5000}     # level (gamma 0), wings level, gear up
      set_before_trim: {fcs/fbw-override: 1}        # property -> value, written before every trim
      controls:                  # u[i] in YAML order; u = deviation from the trimmed control
        elevator:
          unit: rad              # controller units of u (log names carry it)
          property: fcs/elevator-cmd-norm           # the property written
          scale: 2.2936          # property units per controller unit ...
          # map: [[-0.35, -1.0], [0.0, 0.0], [0.30, 1.0]]  # ... or (value, property) breakpoints
          position: {property: fcs/elevator-pos-rad, scale: 1.0}  # realised control, read back
          limits: [-0.436, 0.192]                   # absolute travel, controller units
          actuator: {type: second_order, wn_rad_s: 50, zeta: 0.7, rate_limit_per_s: 1.396}
      states:                    # x[i] in YAML order: scale * (property - its trim value)
        alpha_rad: {property: aero/alpha-rad}
        q_rad_s: {property: velocities/q-rad_sec}
      outputs:                   # y[j] = sum of weight * x[state]
        alpha:
          of: {alpha_rad: 1.0}
          label: "alpha - alpha_trim [rad]"
          display_label: "alpha - alpha_trim [deg]"
          display_scale: 57.29577951308232
      channels:                  # extra logged columns: name (units in it) -> property, scale
        alpha_deg: {property: aero/alpha-deg}
      departure:                 # name -> bounds on a property (absolute or relative to trim)
        alpha: {property: aero/alpha-deg, min: -10, max: 30}
        altitude_loss: {property: position/h-sl-ft, min: -2000, relative_to_trim: true}

Property names can only be checked once the model is loaded: the plant does
it and raises :class:`JSBSimMappingError` naming the scenario key.  The model
name is checked here, so a wrong one is a scenario error on ``plant.model``.
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Annotated, Literal, Union

from pydantic import Field, ValidationInfo, field_validator, model_validator

from bench.config.base import StrictModel
from bench.errors import JSBSimMappingError

__all__ = ["JSBSimPlantConfig", "ControlConfig", "ModelActuatorConfig", "PropertyScale", "OutputConfig", "BoundConfig",
           "TrimConfig", "FirstOrderActuatorConfig", "SecondOrderActuatorConfig",
           "is_model_path", "resolve_model", "stock_models"]

#: A name usable as a log column / state label: letters, digits, underscores.
_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")


# ------------------------------------------------------------------------- models
def _wheel_root() -> Path:
    import jsbsim
    return Path(jsbsim.get_default_root_dir())


def stock_models() -> list[str]:
    """Names of the aircraft shipped in the jsbsim wheel (``aircraft/<name>/<name>.xml``)."""
    aircraft = _wheel_root() / "aircraft"
    return sorted(p.name for p in aircraft.iterdir() if (p / f"{p.name}.xml").is_file())


def is_model_path(model: str) -> bool:
    """Whether ``model`` names a model directory (it holds a path separator) rather than
    a model of the jsbsim wheel."""
    return "/" in model or "\\" in model


def model_beside(model: str, scenario_file: str | Path) -> str:
    """``plant.model`` as the scenario file ``scenario_file`` means it: a relative model
    directory (a path, or a name that is a directory beside the file) as the absolute
    directory beside the file; anything else (a stock model's name, an absolute path) as
    written."""
    path = Path(model).expanduser()
    if path.is_absolute():
        return model
    beside = Path(scenario_file).resolve().parent / path
    return str(beside.resolve()) if is_model_path(model) or beside.is_dir() else model


def resolve_model(model: str) -> tuple[Path, str]:
    """``model`` -> (aircraft directory holding ``<name>/<name>.xml``, name).

    A bare name is looked up in the jsbsim wheel, unless a directory of that name
    exists; anything containing a path separator is a model directory ``<dir>`` holding
    ``<dir>/<basename of dir>.xml``.  A relative path is taken from the current directory
    here; a scenario's ``plant.model`` has already been made absolute, beside the
    scenario file (:meth:`JSBSimPlantConfig._model_exists`).

    Raises
    ------
    JSBSimMappingError
        Naming the model and listing the stock ones (or the file expected).
    """
    p = Path(model).expanduser()
    if is_model_path(model) or p.is_dir():
        p = p.resolve()
        if not (p / f"{p.name}.xml").is_file():
            raise JSBSimMappingError(f"model {model!r}: no JSBSim model file {p / (p.name + '.xml')}")
        return p.parent, p.name
    names = stock_models()
    if model not in names:
        raise JSBSimMappingError(f"model {model!r} is not an aircraft of the jsbsim wheel "
                                 f"({_wheel_root() / 'aircraft'}); it has: {', '.join(names)}")
    return _wheel_root() / "aircraft", model


# ------------------------------------------------------------------------ pieces
def _nonzero(v: float, info: ValidationInfo) -> float:
    """A scale of 0 reads every value as 0: a state or channel that never moves, a departure
    bound that never trips, an output drawn flat."""
    if v == 0:
        raise ValueError(f"{info.field_name} must not be 0")
    return v


class PropertyScale(StrictModel):
    """A JSBSim property read as ``scale * value`` (controller or log units per property unit)."""

    property: str = Field(min_length=1)
    scale: float = Field(1.0, description="units of the bench quantity per property unit")

    _nonzero = field_validator("scale")(_nonzero)


def check_second_order_mode(wn_rad_s: float, zeta: float) -> None:
    """Refuse an actuator mode ``wn^2 / (s^2 + 2 zeta wn s + wn^2)`` whose coefficients are no
    numbers a float holds: ``wn`` 1e308 (``wn^2`` overflows: an OverflowError traceback in the
    loop analysis), ``wn`` 1e-170 (``wn^2`` is 0: an actuator that cannot move), ``zeta`` 1e308.

    Raises
    ------
    ValueError
        Naming ``wn_rad_s`` and ``zeta``.
    """
    wn2, damping = wn_rad_s * wn_rad_s, 2.0 * zeta * wn_rad_s
    if not (math.isfinite(wn2) and wn2 > 0.0 and math.isfinite(damping)):
        raise ValueError(f"wn_rad_s = {wn_rad_s:g} rad/s, zeta = {zeta:g}: the actuator's s^2 + 2 zeta wn s "
                         f"+ wn^2 has coefficients {damping:g} and {wn2:g}, beyond double precision; give "
                         f"an actuator's own (the shipped ones: 50 rad/s, 0.7)")


def second_order_mode(model):
    """:func:`check_second_order_mode` of a config with ``wn_rad_s`` and ``zeta``: each actuator
    config with that mode takes it as an after validator,
    ``_a_mode = model_validator(mode="after")(second_order_mode)``, as the configs here take
    :func:`_nonzero`."""
    check_second_order_mode(model.wn_rad_s, model.zeta)
    return model


class SecondOrderActuatorConfig(StrictModel):
    """``wn^2 / (s^2 + 2 zeta wn s + wn^2)`` with its rate and the control's travel as limits."""

    type: Literal["second_order"]
    wn_rad_s: float = Field(gt=0, description="natural frequency, rad/s")
    zeta: float = Field(gt=0, description="damping ratio, -")
    rate_limit_per_s: float = Field(gt=0, description="rate limit, controller units per second")

    _a_mode = model_validator(mode="after")(second_order_mode)


class FirstOrderActuatorConfig(StrictModel):
    """``1 / (tau s + 1)`` with its rate and the control's travel as limits."""

    type: Literal["first_order"]
    time_constant_s: float = Field(gt=0, description="time constant tau, s")
    rate_limit_per_s: float = Field(gt=0, description="rate limit, controller units per second")


ActuatorConfig = Annotated[Union[SecondOrderActuatorConfig, FirstOrderActuatorConfig],
                           Field(discriminator="type")]


class ModelActuatorConfig(StrictModel):
    """The model's own FCS actuator behind a control, in place of a bench actuator.

    The bench writes the command deviation as it is (the model's FCS clips it to the travel:
    the logged command is the one the controller asked for) and fails the surface through the
    named properties; ``wn_rad_s`` and ``zeta`` are the actuator's linear mode (the loop margins
    read them; its settings are written in ``set_before_trim``).  The linearizer
    (:mod:`bench.sim.linearize`) writes ``deviation`` (and the command, ``rate`` 0), so the
    derivatives are per unit of surface position and exclude this actuator.
    """

    wn_rad_s: float = Field(gt=0, description="natural frequency of the model's actuator, rad/s")
    zeta: float = Field(gt=0, description="damping ratio of the model's actuator, -")
    deviation: str = Field(min_length=1, description="the surface position minus its trim value "
                           "(the actuator's position state), controller units")
    bypass: str = Field(min_length=1, description="1 makes the position follow the command "
                        "(a stuck surface: the bench then holds the command)")
    deviation_min: str = Field(min_length=1, description="the lower stop minus the trim value")
    deviation_max: str = Field(min_length=1, description="the upper stop minus the trim value")
    rate: str | None = Field(None, description="the actuator's rate state, controller units per "
                             "second (held at 0 while the linearizer writes the deviation)")

    _a_mode = model_validator(mode="after")(second_order_mode)


class ControlConfig(StrictModel):
    """One control: how a controller unit becomes a value of the model's property.

    The bench writes ``property = p_trim + M(v) - M(v_trim)``, where ``v`` is the
    absolute control in controller units (trim value + bench actuator output),
    ``v_trim`` the trimmed control read back from ``position``, ``p_trim`` the
    property's value after trim and ``M`` the map (``scale * v`` or the
    piecewise-linear ``map``).  So ``u = 0`` leaves the property at its trim
    value and the model's own trim input (``fcs/pitch-trim-cmd-norm``) untouched.
    """

    unit: str = Field(min_length=1, description="controller units of u, e.g. rad")
    property: str = Field(min_length=1, description="the property written (a command input)")
    scale: float | None = Field(None, description="property units per controller unit")
    map: tuple[tuple[float, float], ...] | None = Field(
        None, description="(controller value, property value) breakpoints, increasing")
    position: PropertyScale = Field(description="the realised control (surface) read back")
    limits: tuple[float, float] = Field(description="absolute travel [min, max], controller units")
    actuator: ActuatorConfig | None = None
    model_actuator: ModelActuatorConfig | None = Field(
        None, description="the model's own actuator, written unclipped (not with 'actuator')")
    log_channels: bool = Field(True, description="log the control's cmd, act, act_rate and pos "
                               "columns (false: the mapping's channels say what is logged)")

    @field_validator("unit")
    @classmethod
    def _unit_name(cls, v):
        if not re.fullmatch(r"[A-Za-z0-9_]+", v):
            raise ValueError("unit must be letters, digits or underscores (it goes into log names)")
        return v

    @model_validator(mode="after")
    def _one_map(self):
        if (self.scale is None) == (self.map is None):
            raise ValueError("give exactly one of 'scale' and 'map'")
        if self.scale is not None and self.scale == 0:
            raise ValueError("scale must not be 0")
        if self.map is not None:
            xs = [b[0] for b in self.map]
            ys = [b[1] for b in self.map]
            if len(xs) < 2 or any(b <= a for a, b in zip(xs, xs[1:])):
                raise ValueError("map needs >= 2 breakpoints with strictly increasing controller values")
            if not (all(b > a for a, b in zip(ys, ys[1:])) or all(b < a for a, b in zip(ys, ys[1:]))):
                raise ValueError("map must be strictly monotonic (it is inverted for read-back)")
        if not self.limits[0] < self.limits[1]:
            raise ValueError("limits must be [min, max] with min < max")
        if self.model_actuator is not None and self.actuator is not None:
            raise ValueError("give at most one of 'actuator' (the bench's) and 'model_actuator'")
        return self


class OutputConfig(StrictModel):
    """One controlled output: a weighted sum of the mapped states (controller units)."""

    of: dict[str, float] = Field(min_length=1, description="state name -> weight")
    label: str = Field(min_length=1, description="name and unit of the output, controller units")
    display_label: str | None = Field(None, description="label in plots (default: label)")
    display_scale: float = Field(1.0, description="display units per controller unit")

    _nonzero = field_validator("display_scale")(_nonzero)

    @field_validator("of")
    @classmethod
    def _some_weight(cls, of: dict[str, float]) -> dict[str, float]:
        if not any(of.values()):
            raise ValueError(f"every weight is 0 ({of}): the output would be 0 whatever the aircraft "
                             f"does; weight at least one state")
        return of


class BoundConfig(StrictModel):
    """Departure when ``property`` (minus its trim value if ``relative_to_trim``) leaves [min, max]."""

    property: str = Field(min_length=1)
    min: float | None = None
    max: float | None = None
    relative_to_trim: bool = False
    scale: float = Field(1.0, description="units of min and max per property unit")
    unit: str | None = Field(None, description="the bounds' unit, for the departure message")
    message: str | None = Field(
        None, description="the departure message, a format string of {value} (the bounded quantity: "
        "scale (property - trim)), {abs_value}, {min} and {max}; default: names the property")

    _nonzero = field_validator("scale")(_nonzero)

    @model_validator(mode="after")
    def _some_bound(self):
        if self.min is None and self.max is None:
            raise ValueError("give at least one of 'min' and 'max'")
        if self.min is not None and self.max is not None and not self.min < self.max:
            raise ValueError("min must be below max")
        if self.message is not None:
            try:
                self.message.format(value=1.0, abs_value=1.0, min=0.0, max=2.0)
            except (KeyError, IndexError, ValueError) as exc:
                raise ValueError(f"message {self.message!r} is not a format of value, abs_value, min "
                                 f"and max: {exc!r}") from None
        return self


#: Property prefixes of the state JSBSim's trim (and its initial condition) sets: a
#: ``set_before_trim`` value there would be overwritten.
TRIMMED_STATE_PREFIXES = ("ic/", "velocities/", "position/", "attitude/", "accelerations/")


class TrimConfig(StrictModel):
    """Level (gamma = 0), wings-level, gear-up trim condition."""

    speed_fps: float = Field(gt=0, description="true airspeed, ft/s")
    altitude_ft: float = Field(description="altitude above sea level, ft")


# ------------------------------------------------------------------------- plant
#: Eq. (41)'s measurement ``x = [alpha - alpha_trim, q]`` (rad, rad/s) as mapped states:
#: ``(property, scale)`` of each, in order.
SHORT_PERIOD_STATES = (("aero/alpha-rad", 1.0), ("velocities/q-rad_sec", 1.0))


class JSBSimPlantConfig(StrictModel):
    """Any JSBSim aircraft, trimmed in level flight and flown through mapped controls."""

    type: Literal["jsbsim"]
    model: str = Field(min_length=1, description="stock model name or model directory")
    trim: TrimConfig
    set_before_trim: dict[str, float] = Field(default_factory=dict,
                                              description="property -> value before every trim")
    controls: dict[str, ControlConfig] = Field(min_length=1)
    states: dict[str, PropertyScale] = Field(min_length=1)
    outputs: dict[str, OutputConfig] = Field(min_length=1)
    channels: dict[str, PropertyScale] = Field(default_factory=dict)
    departure: dict[str, BoundConfig] = Field(default_factory=dict)
    info: dict = Field(default_factory=dict, description="extra facts for summary.json's plant "
                       "section (the settings a mapping was made from)")

    @field_validator("set_before_trim")
    @classmethod
    def _not_the_trimmed_state(cls, values: dict[str, float]) -> dict[str, float]:
        """The trim sets the aircraft's state and initial conditions itself, so a value written
        there before it would be overwritten without a word."""
        for prop in values:
            if prop.startswith(TRIMMED_STATE_PREFIXES):
                raise ValueError(f"{prop!r}: the trim sets the aircraft's state and initial conditions "
                                 f"({', '.join(p + '*' for p in TRIMMED_STATE_PREFIXES)}) and would "
                                 f"overwrite it; give the condition as trim.speed_fps and trim.altitude_ft")
        return values

    @field_validator("model")
    @classmethod
    def _model_exists(cls, v, info: ValidationInfo):
        """A model directory written relative is taken beside the scenario file (as a matrix
        file is), so a scenario flies the same from any working directory; the model is then
        held as that absolute directory."""
        context = info.context if isinstance(info.context, dict) else {}
        scenario_file = context.get("scenario_file")
        if scenario_file is not None:
            v = model_beside(v, scenario_file)
        resolve_model(v)  # JSBSimMappingError is a ValueError: pydantic reports it on plant.model
        return v

    def measures_short_period(self) -> bool:
        """Whether the states are Eq. (41)'s, ``x = [alpha - alpha_trim, q]`` in rad and rad/s,
        in that order (:data:`SHORT_PERIOD_STATES`): what the alpha autopilot's design and the
        short-period loop margins take the measurement to be."""
        return tuple((s.property, s.scale) for s in self.states.values()) == SHORT_PERIOD_STATES

    def alpha_autopilot_problem(self) -> str | None:
        """Why the alpha autopilot (Fig. 13), designed on Eq. (41), cannot fly this mapping, or
        None: it measures ``x = [alpha - alpha_trim (rad), q (rad/s)]`` and controls ``y = alpha
        - alpha_trim (rad)``.  Any other states or output fly a loop of the wrong sign, gain or
        shape (a state of scale -1 departs; alpha in degrees tracks to 190 % of the command)."""
        if not self.measures_short_period():
            mapped = ", ".join(f"{n}: {s.property} x {s.scale:g}" for n, s in self.states.items())
            return (f"plant.states: the alpha autopilot measures x = [alpha - alpha_trim in rad, q in "
                    f"rad/s], in that order: map exactly two states, {{property: aero/alpha-rad}} then "
                    f"{{property: velocities/q-rad_sec}}, each of scale 1 (this mapping has {mapped})")
        alpha = next(iter(self.states))
        if len(self.outputs) != 1 or next(iter(self.outputs.values())).of != {alpha: 1.0}:
            mapped = ", ".join(f"{n}: {dict(o.of)}" for n, o in self.outputs.items())
            return (f"plant.outputs: the alpha autopilot controls y = alpha - alpha_trim in rad: map "
                    f"one output, of: {{{alpha}: 1.0}} (this mapping has {mapped})")
        return None

    @model_validator(mode="after")
    def _names(self):
        for section in ("controls", "states", "outputs", "channels"):
            for name in getattr(self, section):
                if not _NAME.match(name):
                    raise ValueError(f"{section}: name {name!r} must be letters, digits, underscores")
        for name, out in self.outputs.items():
            unknown = [s for s in out.of if s not in self.states]
            if unknown:
                raise ValueError(f"outputs.{name}.of names unknown states {unknown} "
                                 f"(states: {list(self.states)})")
        for name, c in self.controls.items():
            if c.map is not None and not (c.map[0][0] <= c.limits[0] and c.limits[1] <= c.map[-1][0]):
                raise ValueError(f"controls.{name}: limits {list(c.limits)} reach beyond the map "
                                 f"[{c.map[0][0]}, {c.map[-1][0]}]")
        return self
