"""Failure injection: the scenario keys (the ``failures:`` section), each with a start time.

A scenario's optional ``failures:`` section is a list; each item names its ``type`` and
starts at ``start_s`` (rounded to a step; before the run's end)::

    failures:
      - {type: effectiveness_loss, fraction: 0.5, start_s: 20}   # the plant receives (1 - f) u
      - {type: surface_stuck, start_s: 20}                      # the surface holds its position
      - {type: surface_hardover, direction: negative, start_s: 20}  # driven to a stop
      - {type: cg_shift, aft_in: 2.0, start_s: 20}              # centre of gravity 2 in aft
      - {type: sensor_bias, entry: 0, value: 0.005, start_s: 20}  # a step on x[entry]
      - {type: sensor_stuck, entry: 1, start_s: 20}             # x[entry] holds its value

Units: s; ``value`` in the controller's units of the measurement entry (the aircraft:
``x = [alpha - alpha_trim (rad), q (rad/s)]``); ``aft_in`` in inches, positive aft (JSBSim's
structural x).  ``control`` names the plant input (the flying wing: ``elevon``; a mapped
aircraft: its ``plant.controls`` key; the simple plants: ``u0``, ``u1`` ...), needed only
where the plant has more than one.

How each is flown (:mod:`bench.sim.uncertainty` wraps the plant, :mod:`bench.sim.loop_events`
runs the plant-side part at the start step on every loop, the sensor part is data read
at every row):

========================  ==========================================================
``effectiveness_loss``    the deviation from trim the plant receives becomes ``(1 - fraction) u``
                          (the ``Lambda`` of ``x' = A x + B Lambda u``): an event writes the gain
``surface_stuck``         flying wing: the FCS actuator bypassed (``fcs/elevon-actuator-bypass``)
                          and its command held at the elevon's deviation at the start; a mapped
                          aircraft: its bench actuator frozen (rate limit 0); the model's own
                          actuator behind it settles on that position
``surface_hardover``      the plant input held at the travel stop in ``direction`` (positive:
                          the control's positive sense, trailing edge down): the actuator drives
                          the surface there at its rate limit
``cg_shift``              through the mass properties: every fuel tank moved aft (JSBSim's
                          ``propulsion/tank[i]/x-position``) by what moves the CG by ``aft_in``
                          at constant weight (:mod:`bench.sim.failure_effects`)
``sensor_bias``           ``value`` added to ``x[entry]`` from the start on
``sensor_stuck``          ``x[entry]`` holds the value the controller saw at the start
========================  ==========================================================

Neither shipped aircraft drives its pitch surface through a stock JSBSim ``<actuator>``
(the flying wing's is an FCS chain of its own, the F-16's a ``<kinematic>``), so
JSBSim's ``malfunction`` properties are not used; a failure a plant cannot express (a
surface or CG failure on a polynomial plant) is refused naming it.
"""

from __future__ import annotations

from typing import Annotated, Literal, Union

from pydantic import AfterValidator, Field, ValidationInfo

from bench.config.base import StrictModel

__all__ = ["Failure", "FailuresSection", "EffectivenessLoss", "SurfaceStuck", "SurfaceHardover",
           "CgShift", "SensorBias", "SensorStuck", "SURFACE_TYPES", "INPUT_TYPES", "SENSOR_TYPES",
           "describe"]


class _Failure(StrictModel):
    start_s: float = Field(ge=0, allow_inf_nan=False, description="start, s (rounded to a step)")

    def start_step(self, dt_s: float) -> int:
        """The step the failure starts at (the first row it acts on)."""
        return int(round(self.start_s / dt_s))


class _OnControl(_Failure):
    control: str | None = Field(None, description="the plant input (needed where there are several)")


def _some_left(fraction: float) -> float:
    """A loss below the whole: at 1 the plant would receive its trim input whatever the
    command, which is a surface that no longer moves (``surface_stuck``, held where it is)."""
    if fraction >= 1.0:
        raise ValueError(f"{fraction:g} leaves the control no effect; a loss is a fraction in [0, 1). "
                         f"For a surface that no longer moves, fly type surface_stuck")
    return fraction


class EffectivenessLoss(_OnControl):
    """The plant receives ``(1 - fraction)`` times its input (deviation from trim)."""

    type: Literal["effectiveness_loss"]
    fraction: Annotated[float, AfterValidator(_some_left)] = Field(
        ge=0, allow_inf_nan=False, description="fraction lost, in [0, 1)")


class SurfaceStuck(_OnControl):
    """The surface holds the position it has at the start."""

    type: Literal["surface_stuck"]


class SurfaceHardover(_OnControl):
    """The surface is driven to its stop in ``direction``, at the actuator's rate limit."""

    type: Literal["surface_hardover"]
    direction: Literal["positive", "negative"] = Field(
        description="the stop: positive = the control's positive sense (trailing edge down)")


class CgShift(_Failure):
    """The centre of gravity moves ``aft_in`` inches aft (negative: forward), weight unchanged."""

    type: Literal["cg_shift"]
    aft_in: float = Field(allow_inf_nan=False, description="CG shift, in, positive aft")


class SensorBias(_Failure):
    """``value`` is added to measurement entry ``entry`` from the start on."""

    type: Literal["sensor_bias"]
    entry: int = Field(ge=0, description="index into the measurement x")
    value: float = Field(allow_inf_nan=False, description="bias step, controller units of x[entry]")


class SensorStuck(_Failure):
    """Measurement entry ``entry`` holds the value seen at the start."""

    type: Literal["sensor_stuck"]
    entry: int = Field(ge=0, description="index into the measurement x")


Failure = Annotated[Union[EffectivenessLoss, SurfaceStuck, SurfaceHardover, CgShift, SensorBias,
                          SensorStuck], Field(discriminator="type")]

#: The failures of a surface, of the plant input (what the wrapper hands the plant), of a sensor.
SURFACE_TYPES = ("surface_stuck", "surface_hardover")
INPUT_TYPES = ("effectiveness_loss",) + SURFACE_TYPES
SENSOR_TYPES = ("sensor_bias", "sensor_stuck")


#: The plant types whose surfaces and mass the bench can fail (JSBSim aircraft), and the
#: failures that need one (bench/sim/failure_effects.py).
AIRCRAFT_PLANTS = ("flying_wing", "jsbsim")
AIRCRAFT_FAILURES = {"surface_stuck": "no surface the bench can fail",
                     "surface_hardover": "no surface the bench can fail",
                     "cg_shift": "no mass properties"}


def aircraft_only(key: str, kind: str, plant_type: str) -> str | None:
    """Why failure ``kind`` (at ``key``) cannot act on a plant of ``plant_type``, or None."""
    if kind in AIRCRAFT_FAILURES and plant_type not in AIRCRAFT_PLANTS:
        return (f"{key}: plant {plant_type!r} has {AIRCRAFT_FAILURES[kind]} "
                f"({' and '.join(AIRCRAFT_PLANTS)} plants have)")
    return None


def _fits_the_run(value: tuple, info: ValidationInfo) -> tuple:
    """Every start before the run's end (``duration_s``), every failure one the plant can take
    (``plant``; both declared before the section)."""
    data = info.data or {}                 # none when the section is validated on its own
    duration_s = data.get("duration_s")
    plant_type = getattr(data.get("plant"), "type", None)
    surfaces: dict = {}
    for i, failure in enumerate(value):
        if failure.type in SURFACE_TYPES:
            j = surfaces.setdefault(failure.control, i)
            if j != i:
                which = "the plant's control" if failure.control is None else f"control {failure.control!r}"
                raise ValueError(f"failures[{j}] ({value[j].type}) and failures[{i}] ({failure.type}) both "
                                 f"fail {which}: a surface fails once (the later would silently "
                                 f"override the earlier)")
        if duration_s is not None and failure.start_s >= duration_s:
            raise ValueError(f"failures[{i}].start_s = {failure.start_s:g} s is at or after the "
                             f"run's end (duration_s = {duration_s:g} s)")
        problem = plant_type and aircraft_only(f"failures[{i}] ({failure.type})", failure.type, plant_type)
        if problem:
            raise ValueError(problem)
    return value


#: The scenario's ``failures`` section type (checked against ``duration_s`` and the plant).
FailuresSection = Annotated[tuple[Failure, ...], AfterValidator(_fits_the_run)]


def describe(failures: tuple, dt_s: float) -> list[dict]:
    """The failures as plain data for ``summary.json``: each with its start step."""
    return [{**f.model_dump(), "start_step": f.start_step(dt_s)} for f in failures]
