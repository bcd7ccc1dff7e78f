"""What each failure does to each plant: the events that start it and what undoes it at reset.

:mod:`bench.config.failures` defines the keys; this module turns a validated failure into
:class:`bench.sim.loop_events.Event` actions on the true plant (JSBSim properties, the bench
actuator's parameters) and on the plant input (through the wrapper's
:class:`InputHooks`), and refuses a failure the plant cannot express, naming it.  The
sensor failures need no event: :class:`bench.sim.uncertainty.UncertainPlant` reads them as
data at every row.

Every change is undone by the ``restore`` callable returned with the events, which the
wrapper calls before the true plant re-trims (a reset flies the aircraft as built).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial
from typing import Callable, Protocol

from bench.errors import ScenarioError
from bench.config.failures import SURFACE_TYPES, aircraft_only
from bench.sim.loop_events import Event
from bench.sim.plants.sampled import FIRST_ORDER, A, M

__all__ = ["InputHooks", "FailureEffects", "failure_effects", "control_names"]

_TANK_X = "propulsion/tank[{}]/x-position"
_CHORD_FT = "metrics/cbarw-ft"
_TANK_CONTENTS = "propulsion/tank[{}]/contents-lbs"
_TANK_FULL = "propulsion/tank[{}]/pct-full"
_WEIGHT = "inertia/weight-lbs"


class InputHooks(Protocol):
    """What a failure may do to the plant input the wrapper hands on (index ``j``)."""

    def scale_gain(self, j: int, factor: float) -> None: ...

    def hold_input(self, j: int, value: float) -> None: ...


@dataclass(frozen=True)
class FailureEffects:
    """The events of a plant's failures and the callable that undoes what they changed."""

    events: tuple[Event, ...]
    restore: Callable[[], None]


def control_names(plant) -> tuple[str, ...]:
    """The names a failure's ``control`` key takes for ``plant``'s inputs."""
    config = getattr(plant, "config", None)
    if config is not None and hasattr(config, "controls"):
        return tuple(config.controls)
    return tuple(f"u{j}" for j in range(plant.n_controls))


def _control_index(plant, failure, key: str) -> int:
    names = control_names(plant)
    if failure.control is None:
        if len(names) > 1:
            raise ScenarioError(f"{key}.control: the plant has several inputs {list(names)}: name one")
        return 0
    if failure.control not in names:
        raise ScenarioError(f"{key}.control: {failure.control!r} is not an input of this plant "
                            f"(inputs: {list(names)})")
    return names.index(failure.control)


def _plant_type(plant) -> str:
    """The plant's ``plant.type`` as the scenario wrote it (its class name if it does not say)."""
    return str(plant.info().get("plant", type(plant).__name__))


def failure_effects(plant, failures: tuple, hooks: InputHooks) -> FailureEffects:
    """The events of ``failures`` on the true ``plant`` (after its reset), and their undoing.

    Raises
    ------
    bench.errors.ScenarioError
        Naming ``failures[i]``, for a failure the plant cannot express or a ``control``
        it does not have.
    """
    from bench.sim.plants.jsbsim import JSBSimPlant
    events, restores = [], []
    surfaces = _Surfaces(plant) if isinstance(plant, JSBSimPlant) else None
    mass = _Tanks(plant.fdm) if isinstance(plant, JSBSimPlant) else None
    for i, f in enumerate(failures):
        key = f"failures[{i}] ({f.type})"
        step = f.start_step(plant.dt_s)
        if f.type == "effectiveness_loss":
            j = _control_index(plant, f, key)
            events.append(Event(step, partial(hooks.scale_gain, j, 1.0 - f.fraction), key))
        elif f.type in SURFACE_TYPES:
            if surfaces is None:
                raise ScenarioError(aircraft_only(key, f.type, _plant_type(plant)))
            j = _control_index(plant, f, key)
            action = (partial(surfaces.stick, j, hooks) if f.type == "surface_stuck"
                      else partial(surfaces.hardover, j, f.direction == "positive", hooks))
            events.append(Event(step, action, key))
        elif f.type == "cg_shift":
            if mass is None:
                raise ScenarioError(aircraft_only(key, f.type, _plant_type(plant)))
            mass.check(key, f.aft_in)
            events.append(Event(step, partial(mass.shift, f.aft_in), key))
    for part in (surfaces, mass):
        if part is not None:
            restores.append(part.restore)

    def restore() -> None:
        for undo in restores:
            undo()
    return FailureEffects(tuple(events), restore)


class _Surfaces:
    """A mapped aircraft's controls: each fails through its model's own actuator
    (``model_actuator`` of the mapping) or through the bench actuator in front of it."""

    def __init__(self, plant):
        self.bench = _BenchActuatorSurface(plant)
        self.model = {j: _ModelActuatorSurface(plant.fdm, c.model_actuator)
                      for j, c in enumerate(plant.config.controls.values()) if c.model_actuator is not None}

    def stick(self, j: int, hooks: InputHooks) -> None:
        self.model.get(j, self.bench).stick(j, hooks)

    def hardover(self, j: int, positive: bool, hooks: InputHooks) -> None:
        self.model.get(j, self.bench).hardover(j, positive, hooks)

    def restore(self) -> None:
        self.bench.restore()
        for part in self.model.values():
            part.restore()


class _ModelActuatorSurface:
    """A control whose actuator is the model's FCS chain (the flying wing's elevon, not a
    stock ``<actuator>``).  Stuck: the chain bypassed (position = command) and the command
    held at the deviation the surface has; hard-over: the command held at a stop, which the
    chain reaches at its rate limit."""

    def __init__(self, fdm, cfg):
        self.fdm, self.cfg = fdm, cfg

    def stick(self, j: int, hooks: InputHooks) -> None:
        e = self.fdm[self.cfg.deviation]          # position - trim at t_k
        self.fdm[self.cfg.bypass] = 1
        if self.cfg.rate is not None:             # the bypassed chain at rest on the held command,
            self.fdm[self.cfg.rate] = 0.0         # so its logged rate is the stuck surface's: 0
        hooks.hold_input(j, e)

    def hardover(self, j: int, positive: bool, hooks: InputHooks) -> None:
        hooks.hold_input(j, self.fdm[self.cfg.deviation_max if positive else self.cfg.deviation_min])

    def restore(self) -> None:
        self.fdm[self.cfg.bypass] = 0


class _BenchActuatorSurface:
    """A mapped aircraft's control through the bench actuator in front of the model's own.
    Stuck: the bench actuator frozen (first order with rate limit 0 holds its output
    exactly, whatever its kind), in both copies of its parameters (the plant's, which the
    general loop steps, and its sampled map's, which the compiled loop steps), and the input
    held at the surface's deviation; hard-over:
    the command held at the actuator's stop."""

    def __init__(self, plant):
        self.plant = plant
        self.saved = [a.params.copy() for a in plant.actuators]

    def _param_rows(self, j: int):
        rows = [self.plant.actuators[j].params]
        smap = self.plant.sampled_map()
        if smap is not None:
            rows.append(smap.layout.view(smap.buffer, M.act)[j])
        return rows

    def stick(self, j: int, hooks: InputHooks) -> None:
        for row in self._param_rows(j):
            row[A.kind], row[A.rate_limit] = FIRST_ORDER, 0.0
        # what the plant receives from now on is the surface's deviation (read back from the
        # model, whichever loop holds the actuator's state): the frozen actuator ignores it,
        # u_applied logs it as the flying wing's does
        hooks.hold_input(j, self.plant.position(j) - self.plant.control_trims[j])

    def hardover(self, j: int, positive: bool, hooks: InputHooks) -> None:
        act = self.plant.actuators[j]
        hooks.hold_input(j, act.hi if positive else act.lo)

    def restore(self) -> None:
        for act, saved in zip(self.plant.actuators, self.saved):
            act.params[:] = saved


class _Tanks:
    """The CG moved by moving the fuel tanks, weight (and fuel, frozen) unchanged.

    JSBSim puts a tank's fuel between its drain point (fixed at load) and its location, at
    the fill fraction (``FGTank::GetXYZ``: ``drain + fill (location - drain)``), so moving
    every tank's location by ``d`` moves the CG by ``d sum(w_i fill_i) / W``; the tanks are
    moved by ``aft_in W / sum(w_i fill_i)``."""

    def __init__(self, fdm):
        self.fdm = fdm
        pm = fdm.get_property_manager()
        self.tanks = []
        i = 0
        while pm.get_node(_TANK_X.format(i)) is not None:
            self.tanks.append(i)
            i += 1
        self.saved = [fdm[_TANK_X.format(i)] for i in self.tanks]

    def check(self, key: str, aft_in: float) -> None:
        if not self.tanks or self._fuel_lbs() <= 0.0:
            raise ScenarioError(f"{key}: the model has no fuel tank with fuel to move the CG by")
        chord_in = 12.0 * self.fdm[_CHORD_FT]
        if abs(aft_in) > chord_in:
            raise ScenarioError(f"{key}: aft_in = {aft_in:g} in moves the CG by more than the mean "
                                f"chord ({chord_in:.0f} in): outside any CG range an aircraft flies with")

    def _fuel_lbs(self) -> float:
        """``sum(w_i fill_i)``: the weight that moves with the tanks' locations, lb."""
        return sum(self.fdm[_TANK_CONTENTS.format(i)] * self.fdm[_TANK_FULL.format(i)] / 100.0
                   for i in self.tanks)

    def shift(self, aft_in: float) -> None:
        dx_in = aft_in * self.fdm[_WEIGHT] / self._fuel_lbs()
        for i in self.tanks:
            self.fdm[_TANK_X.format(i)] = self.fdm[_TANK_X.format(i)] + dx_in

    def restore(self) -> None:
        for i, x in zip(self.tanks, self.saved):
            self.fdm[_TANK_X.format(i)] = x
