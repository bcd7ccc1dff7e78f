"""Scenario configuration of the JSBSim flying-wing plant (``plant.type: flying_wing``).

This module is the single place that defines the default elevon-actuator
settings and the default departure envelope.  The aircraft generator
(``data/aero/make_flying_wing.py``) reads the actuator defaults from here so
that the XML written for stock JSBSim carries the same numbers.

Reasons for the actuator defaults (UCAV-class electromechanical/hydraulic
elevon actuators; values from memory of the open literature, not from a single
cited source):

* ``wn_rad_s = 50`` (about 8 Hz): surface actuators of combat aircraft are
  usually modelled between 20 and 75 rad/s (the F-16 model of Stevens & Lewis,
  *Aircraft Control and Simulation*, uses a 20.2 rad/s first-order lag; modern
  fly-by-wire actuators reach 10-12 Hz).  50 rad/s sits well above the
  short-period and alpha-loop bandwidths (2-7 rad/s) so the actuator is not the
  design limit, yet low enough to matter for aggressive loops.
* ``zeta = 0.7``: the usual specification-level damping of a servo loop.
* ``rate_limit_deg_s = 80``: typical of large-surface EMAs on tailless
  aircraft (60-100 deg/s); rate saturation is the classic departure mechanism
  of high-gain loops, so it must be present and visible.
* ``position_limit_deg = 30``: elevon travel of +-30 deg is usual for
  trailing-edge surfaces (beyond that the flap effectiveness collapses).
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from pydantic import Field, model_validator

from bench.config.base import StrictModel
from bench.config.jsbsim import second_order_mode


class ActuatorConfig(StrictModel):
    """Second-order elevon actuator with rate and position limits inside the loop."""

    wn_rad_s: float = Field(50.0, gt=0, description="natural frequency, rad/s")
    zeta: float = Field(0.7, gt=0, description="damping ratio, -")
    rate_limit_deg_s: float = Field(80.0, gt=0, description="rate limit, deg/s")
    position_limit_deg: float = Field(30.0, gt=0, le=90.0, description="position limit (symmetric), deg "
                                      "(a flap past 90 deg is no flap)")

    _a_mode = model_validator(mode="after")(second_order_mode)


def heun_spectral_radius(wn_rad_s: float, zeta: float, dt_s: float) -> float:
    """Spectral radius of one step of the wing's elevon actuator, as the aircraft steps it.

    The XML's "Elevon actuator" channel integrates ``[e, rate]`` with explicit Heun
    (trapezoidal RK2): on its linear part ``x' = F x``, ``F = [[0, 1], [-wn^2, -2 zeta wn]]``,
    a step multiplies ``x`` by ``I + h F + (h F)^2 / 2`` (``h = dt_s``).  Above 1 the
    discrete actuator diverges whatever the continuous one does, and its rate and position
    limits turn that into a limit cycle on the rate limit.

    The radius is ``max |1 + z + z^2 / 2|`` over the eigenvalues ``z = wn h (-zeta +- sqrt(zeta^2
    - 1))`` of ``h F``, formed from ``wn h`` so that no ``wn^2`` overflows (``wn`` 1e308 raised an
    OverflowError); a step whose radius is no finite number is infinitely unstable.
    """
    with np.errstate(all="ignore"):
        a = wn_rad_s * dt_s
        root = np.sqrt(complex(zeta * zeta - 1.0))
        z = a * np.array([-zeta + root, -zeta - root])
        radius = float(np.max(np.abs(1.0 + z + 0.5 * z * z)))
    return radius if math.isfinite(radius) else math.inf


def heun_max_step_s(wn_rad_s: float, zeta: float) -> float:
    """The step ``dt_s`` at which :func:`heun_spectral_radius` reaches 1 (s), by bisection:
    the radius falls below 1 for small steps (``1 - zeta wn h`` to first order) and rises
    past it once, at ``wn h`` = 2 for real poles, less for lighter damping, and near
    ``1 / (wn zeta)`` for heavy damping (the fast pole ``-2 zeta wn``), where it starts."""
    lo, hi = 0.0, (1.0 / wn_rad_s) / max(1.0, zeta)
    while heun_spectral_radius(wn_rad_s, zeta, hi) < 1.0:
        lo, hi = hi, 2.0 * hi
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if heun_spectral_radius(wn_rad_s, zeta, mid) < 1.0 else (lo, mid)
    return lo


#: The alpha span of the wing's aero tables, deg (``data/aero/make_flying_wing.py``'s ``ALPHA_DEG``
#: starts and ends here; JSBSim holds a table flat beyond its ends).
AERO_TABLE_ALPHA_DEG = (-10.0, 40.0)
#: The highest Mach of the same tables (``MACH``'s last breakpoint): beyond it every coefficient is
#: held at its Mach-0.9 value, so a run that gets faster departs there (the wing cannot trim that
#: fast, but it can dive there).
AERO_TABLE_MACH_MAX = 0.9


class DepartureConfig(StrictModel):
    """Envelope outside which a run is declared departed.

    The alpha bounds bracket the stall region of the aero tables (CL max near
    16 deg at low Mach) with margin; beyond them the tables are extrapolated
    flat and the run is no longer meaningful.  For the same reason the wing also
    departs beyond its tables' last Mach (:data:`AERO_TABLE_MACH_MAX`, not a key).
    """

    alpha_min_deg: float = Field(-10.0, description="lowest alpha before departure, deg")
    alpha_max_deg: float = Field(25.0, description="highest alpha before departure, deg")
    q_max_deg_s: float = Field(60.0, gt=0, description="largest |q| before departure, deg/s")
    altitude_loss_max_ft: float = Field(
        2000.0, gt=0, description="largest altitude loss below the trim altitude, ft")
    bank_max_deg: float = Field(
        45.0, gt=0, le=180.0, description="largest |bank angle| before departure, deg: the wing has "
        "no roll control, and rolled out of the pitch plane (by turbulence) it is no longer the "
        "aircraft the pitch-plane autopilot is designed for")

    @model_validator(mode="after")
    def _ordered(self):
        if not self.alpha_min_deg < self.alpha_max_deg:
            raise ValueError(f"alpha_min_deg ({self.alpha_min_deg:g}) must be below alpha_max_deg "
                             f"({self.alpha_max_deg:g})")
        lo, hi = AERO_TABLE_ALPHA_DEG
        for key, value in (("alpha_min_deg", self.alpha_min_deg), ("alpha_max_deg", self.alpha_max_deg)):
            if not lo <= value <= hi:
                raise ValueError(f"{key} = {value:g} deg is beyond the aero tables' alpha span "
                                 f"[{lo:g}, {hi:g}] deg: there the tables are held flat and the "
                                 f"flight no longer means anything")
        return self


#: Aerodynamic scale factor (a field of :class:`AeroScaleConfig`) -> the aircraft property it is
#: written to.  The aircraft generator declares these properties (default 1) and applies them.
AERO_SCALE_PROPERTIES = {
    "cm_alpha": "aero/uncertainty/cm-alpha-scale",
    "cm_q": "aero/uncertainty/cm-q-scale",
    "cm_delta": "aero/uncertainty/cm-delta-scale",
    "cl_alpha": "aero/uncertainty/cl-alpha-scale",
    "cd0": "aero/uncertainty/cd0-scale",
}


def _scale(what: str):
    return Field(1.0, gt=0, allow_inf_nan=False, description=f"multiplies {what}; 1 = nominal")


class AeroScaleConfig(StrictModel):
    """Multiplicative uncertainty on the wing's aerodynamic derivatives (1 = the nominal model).

    Applied inside the JSBSim aircraft (properties of :data:`AERO_SCALE_PROPERTIES`), so
    JSBSim's trim sees the scaled aircraft: ``cm_alpha`` scales the alpha-dependent part of
    Cm (Cm0 kept), ``cl_alpha`` the lift curve (CL0 = 0), ``cd0`` the zero-lift drag,
    ``cm_q`` the pitch damping, ``cm_delta`` the elevon moment.
    """

    cm_alpha: float = _scale("Cm_alpha (the alpha-dependent part of Cm)")
    cm_q: float = _scale("Cm_q (pitch damping)")
    cm_delta: float = _scale("Cm_delta (elevon pitching moment)")
    cl_alpha: float = _scale("CL_alpha (the lift curve, CL0 = 0)")
    cd0: float = _scale("CD0 (zero-lift drag)")


class FlyingWingPlantConfig(StrictModel):
    """The JSBSim flying wing trimmed in level flight at ``speed_fps``, ``altitude_ft``."""

    type: Literal["flying_wing"]
    speed_fps: float = Field(gt=0, description="trim true airspeed, ft/s")
    altitude_ft: float = Field(description="trim altitude above sea level, ft")
    actuator: ActuatorConfig = ActuatorConfig()
    departure: DepartureConfig = DepartureConfig()
    aero_scale: AeroScaleConfig = AeroScaleConfig()
