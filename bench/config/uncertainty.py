"""The ``uncertainty:`` section: transport delay, input gain, sensor noise and bias, turbulence, gust.

A scenario's optional ``uncertainty:`` section (:class:`UncertaintyConfig`; every key
neutral by default)::

    uncertainty:
      transport_delay_s: 0.01          # control path delay, a whole number of steps dt_s
      input_gain: 1.0                  # gain at the plant input (the loop-gain margin's knob)
      sensor:                          # on the measurement x the controller sees
        noise_std: [0.0009, 0.0017]    # white Gaussian, one std per entry of x (controller units)
        bias: [0.0, 0.0]               # constant, per entry of x
        seed: 1
      turbulence:                      # JSBSim's own (MIL-F-8785C), JSBSim plants only
        severity: 3                    # probability-of-exceedance index 0..7 (0: off)
        seed: 1
      gust:                            # JSBSim's 1 - cos discrete gust
        magnitude_fps: 20
        start_s: 30

Units: s, the controller's units for the measurement (the flying wing: rad, rad/s),
ft/s for winds.  The aerodynamic scale factors of the flying wing are plant keys
(``plant.aero_scale``, :mod:`bench.config.flying_wing`): they change the aircraft, not the
loop.  What the settings do in the loop is :mod:`bench.sim.uncertainty` (the
simulation side: the wrapper plant, JSBSim's turbulence and gust).
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

import numpy as np
from pydantic import AfterValidator, Field, ValidationInfo, field_validator

from bench.config.base import StrictModel


#: A delay is a whole number of steps when it is within this fraction of a step of one.
STEP_TOLERANCE = 1e-6


NonNegative = Annotated[float, Field(ge=0, allow_inf_nan=False)]
Finite = Annotated[float, Field(allow_inf_nan=False)]


def _finite(default: float, ge: float | None = None, description: str = ""):
    return Field(default, ge=ge, allow_inf_nan=False, description=description)


class SensorConfig(StrictModel):
    """Noise and bias on the measurement ``x``: one value per entry of ``x`` in controller
    units (the flying wing: [alpha rad, q rad/s]), or an empty list for none."""

    noise_std: tuple[NonNegative, ...] = Field(
        (), description="std of white Gaussian noise per sample, per entry of x")
    bias: tuple[Finite, ...] = Field((), description="constant offset, per entry of x")
    seed: int = Field(0, ge=0, description="seed of the noise generator (reset at every reset)")

    @property
    def neutral(self) -> bool:
        return not np.any(np.asarray(self.noise_std)) and not np.any(np.asarray(self.bias))


class TurbulenceConfig(StrictModel):
    """JSBSim's MIL-F-8785C turbulence (``atmosphere/turbulence/milspec/*``), switched on after trim.

    Above 2000 ft the intensity comes from ``severity``, the row of MIL-F-8785C Fig. 7
    (probability-of-exceedance curves; JSBSim's FGWinds.h: 3 = light, 4 = moderate,
    6 = severe; at 5000 ft their rms gust is about 7, 10 and 23 ft/s); below 1000 ft from
    ``windspeed_at_20ft_fps`` (light 25, moderate 50, severe 75 ft/s).
    It is three-dimensional (u, v, w and p, q, r gusts): the lateral part rolls the wing too.
    """

    severity: int = Field(0, ge=0, le=7, description="probability-of-exceedance index, 0 = off")
    windspeed_at_20ft_fps: float = _finite(0.0, ge=0, description="low-altitude intensity, ft/s")
    model: Literal["milspec", "tustin"] = Field(
        "milspec", description="JSBSim's discretisation: milspec (MIL-STD-1797A) or tustin")
    seed: int = Field(0, ge=0, description="atmosphere/randomseed, written after every trim")

    @property
    def neutral(self) -> bool:
        return self.severity == 0 and self.windspeed_at_20ft_fps == 0.0


class GustConfig(StrictModel):
    """JSBSim's discrete ``1 - cos`` gust (``atmosphere/cosine-gust/*``), started at ``start_s``."""

    magnitude_fps: float = _finite(0.0, ge=0, description="peak gust speed, ft/s (0 = off)")
    start_s: float = _finite(0.0, ge=0, description="gust starts (rounded to a step), s")
    ramp_s: float = Field(0.5, gt=0, allow_inf_nan=False, description="1 - cos rise time, s")
    steady_s: float = _finite(1.0, ge=0, description="time at full magnitude, s")
    end_s: float = Field(0.5, gt=0, allow_inf_nan=False, description="1 - cos decay time, s")
    frame: Literal["body", "wind", "local"] = Field(
        "local", description="frame of the direction: body, wind or local (north-east-down)")
    direction: tuple[float, float, float] = Field(
        (0.0, 0.0, -1.0), description="gust direction in its frame (default: an updraft)")

    @field_validator("direction")
    @classmethod
    def _a_direction(cls, direction: tuple[float, float, float]) -> tuple[float, float, float]:
        if not any(direction):
            raise ValueError("[0, 0, 0] is no direction: the gust would not blow")
        return direction

    @property
    def neutral(self) -> bool:
        return self.magnitude_fps == 0.0


class UncertaintyConfig(StrictModel):
    """Uncertainty in the loop; every key neutral by default (see the module docstring)."""

    transport_delay_s: float = _finite(0.0, ge=0, description="control-path delay, s (k dt_s)")
    input_gain: float = Field(1.0, gt=0, allow_inf_nan=False,
                              description="gain at the plant input: the plant receives input_gain * u")
    sensor: SensorConfig = SensorConfig()
    turbulence: TurbulenceConfig = TurbulenceConfig()
    gust: GustConfig = GustConfig()

    @property
    def neutral(self) -> bool:
        return (self.transport_delay_s == 0.0 and self.input_gain == 1.0 and self.sensor.neutral and self.turbulence.neutral
                and self.gust.neutral)

    def delay_steps(self, dt_s: float) -> int:
        """``transport_delay_s`` in whole steps of ``dt_s``.

        Raises
        ------
        ValueError
            Naming the key, when the delay is not a whole number of steps.
        """
        n = round(self.transport_delay_s / dt_s)
        if abs(n * dt_s - self.transport_delay_s) > STEP_TOLERANCE * dt_s:
            lo = math.floor(self.transport_delay_s / dt_s)
            raise ValueError(f"uncertainty.transport_delay_s = {self.transport_delay_s:g} s is not a "
                             f"whole number of steps dt_s = {dt_s:g} s (nearest: {lo * dt_s:g} s or "
                             f"{(lo + 1) * dt_s:g} s)")
        return n


def _fits_step(value: UncertaintyConfig, info: ValidationInfo) -> UncertaintyConfig:
    """The section against the scenario: the delay in whole steps, winds only on JSBSim plants,
    a gust that starts before the run's end (one after it would never blow)."""
    dt_s = info.data.get("dt_s")
    if dt_s is not None:
        value.delay_steps(dt_s)
    duration_s = info.data.get("duration_s")
    if duration_s is not None and not value.gust.neutral and value.gust.start_s >= duration_s:
        raise ValueError(f"uncertainty.gust.start_s = {value.gust.start_s:g} s is at or after the "
                         f"run's end (duration_s = {duration_s:g} s)")
    plant_type = getattr(info.data.get("plant"), "type", "")
    if plant_type.startswith("simple"):
        for key in ("turbulence", "gust"):
            if not getattr(value, key).neutral:
                raise ValueError(f"uncertainty.{key}: needs a JSBSim plant (flying_wing or jsbsim), "
                                 f"not {plant_type!r}")
    return value


#: The scenario's ``uncertainty`` section type: checked against the scenario's ``dt_s``
#: (which must be declared before it in the model).
UncertaintySection = Annotated[UncertaintyConfig, AfterValidator(_fits_step)]


__all__ = ["UncertaintyConfig", "SensorConfig", "TurbulenceConfig", "GustConfig", "UncertaintySection",
           "STEP_TOLERANCE"]
