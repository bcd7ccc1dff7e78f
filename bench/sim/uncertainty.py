"""Uncertainty in the loop: transport delay, sensor noise and bias, JSBSim turbulence and gust.

A scenario's optional ``uncertainty:`` section (its keys, units and defaults:
:mod:`bench.config.uncertainty`; every key neutral by default) says what this module does to
the loop.

:class:`UncertainPlant` wraps any :class:`bench.sim.plant.Plant` and implements the same
interface, so the delay and the noise work on the simple example's polynomial plants and
on every JSBSim plant alike; turbulence and the gust need a plant with a JSBSim ``fdm``.
What it changes, per step:

* ``step(u)`` holds the input commanded ``n = transport_delay_s / dt_s`` steps earlier
  (the first ``n`` steps hold ``u = 0``, the plant's trim input) and multiplies it by
  ``input_gain`` (the plant receives ``input_gain * u``; 1 is neutral);
* ``reset()``/``step()`` return ``x + bias + noise`` (a fresh ``numpy`` generator seeded
  by ``sensor.seed`` at every reset: the same seed gives the same noise);
* the logged ``y`` (``output()``), the channels and the departure checks stay the *true*
  plant's, so tracking errors are real errors; the wrapper adds the channels
  ``u_applied`` (the delayed input times the gain: what the plant received), ``x_meas_<i>`` (what the controller saw) and,
  with turbulence or a gust, ``wind_down_fps`` (JSBSim's total wind, down).

With a scenario's ``failures:`` (:mod:`bench.config.failures`) the wrapper also carries them: the
plant-input part (a gain, an input held at a value) and the sensor part (a bias step, a
stuck entry, both read by step index in ``_measure``) here, the rest on the true plant
(:mod:`bench.sim.failure_effects`), and adds the channel ``failures_active``.

The gust's start is an event (:mod:`bench.sim.loop_events`), so every loop starts it at the
same step; the compiled loops fly the wrapper with its settings as data
(:meth:`UncertainPlant.loop_block`, :mod:`bench.sim.loop_uncertainty`), the same log to
rounding (``tests/test_uncertain_compiled.py``).

Neutral settings build no wrapper at all (:func:`wrap_plant` returns the plant), and a
wrapper with neutral settings passes every value through unchanged.
"""

from __future__ import annotations

from functools import partial
from typing import TYPE_CHECKING

import numpy as np

from bench.errors import ScenarioError
from bench.sim.loop_events import Event
from bench.sim.plant import Plant
from bench.config.uncertainty import GustConfig, TurbulenceConfig, UncertaintyConfig

if TYPE_CHECKING:    # the compiled loop's data imports numba: not when a scenario is only validated
    from bench.sim.loop_uncertainty import LoopBlock


# ------------------------------------------------------------------------ JSBSim side
_GUST_FRAMES = {"body": 1, "wind": 2, "local": 3}
_TURB_TYPES = {"milspec": 3, "tustin": 4}          # JSBSim's tType (ttMilspec, ttTustin)
_WIND_DOWN = "atmosphere/total-wind-down-fps"


class _Atmosphere:
    """The atmosphere properties of one FDM, resolved once (a missing name fails here)."""

    NAMES = ("atmosphere/turb-type", "atmosphere/turbulence/milspec/severity",
             "atmosphere/turbulence/milspec/windspeed_at_20ft_AGL-fps", "atmosphere/randomseed",
             "atmosphere/cosine-gust/startup-duration-sec", "atmosphere/cosine-gust/steady-duration-sec",
             "atmosphere/cosine-gust/end-duration-sec", "atmosphere/cosine-gust/magnitude-ft_sec",
             "atmosphere/cosine-gust/frame", "atmosphere/cosine-gust/X-velocity-ft_sec",
             "atmosphere/cosine-gust/Y-velocity-ft_sec", "atmosphere/cosine-gust/Z-velocity-ft_sec",
             "atmosphere/cosine-gust/start", _WIND_DOWN)

    def __init__(self, fdm):
        pm = fdm.get_property_manager()
        self.fdm = fdm
        self.nodes = {name: pm.get_node(name) for name in self.NAMES}
        missing = [n for n, node in self.nodes.items() if node is None]
        if missing:
            raise RuntimeError(f"this JSBSim build lacks the atmosphere properties {missing}")

    def set(self, name: str, value: float) -> None:
        self.nodes[name].set_double_value(float(value))

    def calm(self) -> None:
        """Turbulence and gust off, and JSBSim's wind model re-initialised (filter states,
        a running gust), before the plant trims."""
        self.set("atmosphere/turbulence/milspec/severity", 0)
        self.set("atmosphere/turbulence/milspec/windspeed_at_20ft_AGL-fps", 0.0)
        self.set("atmosphere/cosine-gust/magnitude-ft_sec", 0.0)
        # JSBSim 1.3.3's run_ic does not re-initialise FGWinds; this does (bit 2: no run_ic).
        self.fdm.reset_to_initial_conditions(2)

    def start_turbulence(self, cfg: TurbulenceConfig) -> None:
        self.set("atmosphere/turb-type", _TURB_TYPES[cfg.model])
        self.set("atmosphere/randomseed", cfg.seed)       # a fresh generator with this seed
        self.set("atmosphere/turbulence/milspec/windspeed_at_20ft_AGL-fps", cfg.windspeed_at_20ft_fps)
        self.set("atmosphere/turbulence/milspec/severity", cfg.severity)

    def start_gust(self, cfg: GustConfig) -> None:
        self.set("atmosphere/cosine-gust/startup-duration-sec", cfg.ramp_s)
        self.set("atmosphere/cosine-gust/steady-duration-sec", cfg.steady_s)
        self.set("atmosphere/cosine-gust/end-duration-sec", cfg.end_s)
        self.set("atmosphere/cosine-gust/magnitude-ft_sec", cfg.magnitude_fps)
        self.set("atmosphere/cosine-gust/frame", _GUST_FRAMES[cfg.frame])
        for axis, value in zip("XYZ", cfg.direction):
            self.set(f"atmosphere/cosine-gust/{axis}-velocity-ft_sec", value)
        self.set("atmosphere/cosine-gust/start", 1)

    def wind_down_fps(self) -> float:
        return self.nodes[_WIND_DOWN].get_double_value()


# ------------------------------------------------------------------------ the wrapper
def _per_entry(value: tuple, n: int, key: str) -> np.ndarray:
    if not value:
        return np.zeros(n)
    if len(value) != n:
        raise ValueError(f"{key}: give one value per entry of the measurement x ({n}), "
                         f"got {len(value)}")
    return np.array(value, dtype=float)


class UncertainPlant(Plant):
    """Any plant seen through a delayed control path and a noisy, biased measurement, and
    failing as its ``failures`` say (:mod:`bench.config.failures`).

    Parameters
    ----------
    plant : Plant
        The true plant (its ``output()``, channels and departure are passed through).
    config : UncertaintyConfig
        Kept as ``uncertainty``: ``config`` stays the true plant's (builders read a mapped
        aircraft's ``plant.config`` through the wrapper).
    failures : tuple of bench.config.failure_sets.Failure, optional
    """

    def __init__(self, plant: Plant, config: UncertaintyConfig, failures: tuple = ()):
        from bench.sim.failure_effects import failure_effects
        from bench.config.failures import INPUT_TYPES
        self.inner, self.uncertainty, self.failures = plant, config, tuple(failures)
        self.dt_s = plant.dt_s
        self.n_states, self.n_controls, self.n_outputs = plant.n_states, plant.n_controls, plant.n_outputs
        self.output_labels, self.output_display = plant.output_labels, plant.output_display
        self.n_delay = config.delay_steps(self.dt_s)
        self.input_gain = config.input_gain
        self._applied = np.zeros(plant.n_controls)
        n, m = self.n_states, self.n_controls
        self._noise_std = _per_entry(config.sensor.noise_std, n, "uncertainty.sensor.noise_std")
        self._bias = _per_entry(config.sensor.bias, n, "uncertainty.sensor.bias")
        self._noisy = bool(np.any(self._noise_std))
        self._sensor_failures = _SensorFailures(self.failures, n, self.dt_s)
        self._measured = not config.sensor.neutral or self._sensor_failures.any
        self._gain = np.full(m, self.input_gain)       # the plant input's gain, per input
        self._hold = np.zeros(m)                       # 1: input j is held at _hold_value[j]
        self._hold_value = np.zeros(m)
        self._block: LoopBlock | None = None           # the compiled flight's copy of the above
        self._rng = np.random.default_rng(config.sensor.seed)
        self._x = np.zeros(n)
        self._buffer = np.zeros((max(self.n_delay, 1), m))   # the last n commands, oldest at _head
        self._head = 0
        self._atmosphere = None
        self._wind_read = None                  # its C++ address for the compiled loop, once asked
        if not (config.turbulence.neutral and config.gust.neutral):
            fdm = getattr(plant, "fdm", None)
            if fdm is None:
                raise ValueError("uncertainty.turbulence / uncertainty.gust: need a JSBSim plant "
                                 f"(plant {type(plant).__name__} has no JSBSim fdm)")
            self._atmosphere = _Atmosphere(fdm)
        self._gust_step = (round(config.gust.start_s / self.dt_s) if not config.gust.neutral else -1)
        self._k = 0
        self._failure_steps = np.array([f.start_step(self.dt_s) for f in self.failures], dtype=float)
        self._effects = failure_effects(plant, self.failures, self)
        self._input_failed = any(f.type in INPUT_TYPES for f in self.failures)
        self._log_applied = bool(self.n_delay or self.input_gain != 1.0 or self._input_failed)
        extra = []
        if self._log_applied:
            extra += ["u_applied"] if m == 1 else [f"u_applied_{j}" for j in range(m)]
        if self._measured:
            extra += [f"x_meas_{i}" for i in range(n)]
        if self._atmosphere is not None:
            extra.append("wind_down_fps")
        if self.failures:
            extra.append("failures_active")
        self._n_inner = len(plant.channel_names)
        self.channel_names = tuple(plant.channel_names) + tuple(extra)

    # ------------------------------------------------------------------ interface
    def _measure(self, x: np.ndarray) -> np.ndarray:
        if not self._measured:
            return x
        out = self._x
        np.add(x, self._bias, out=out)
        if self._noisy:
            out += self._noise_std * self._rng.standard_normal(self.n_states)
        if self._sensor_failures.any:
            self._sensor_failures.apply(out, self._k)
        return out

    def reset(self) -> np.ndarray:
        self._buffer[:] = 0.0
        self._head = 0
        self._k = 0
        self._rng = np.random.default_rng(self.uncertainty.sensor.seed)
        self._gain[:] = self.input_gain
        self._hold[:] = 0.0
        self._block = None
        self._sensor_failures.reset()
        self._effects.restore()                  # the aircraft as built, before it re-trims
        atm = self._atmosphere
        if atm is not None:
            atm.calm()
        x = self.inner.reset()
        if atm is not None and not self.uncertainty.turbulence.neutral:
            atm.start_turbulence(self.uncertainty.turbulence)
        return self._measure(x)

    def events(self, n_rows: int) -> tuple[Event, ...]:
        """The gust's start (a JSBSim property write at its step), the failures' starts
        (:mod:`bench.sim.failure_effects`), and the true plant's events."""
        events = tuple(self.inner.events(n_rows)) + self._effects.events
        if self._gust_step >= 0:
            events += (Event(self._gust_step, partial(self._atmosphere.start_gust, self.uncertainty.gust),
                             "gust starts"),)
        return events

    # The failures' hooks on the plant input (bench.sim.failure_effects.InputHooks): they write
    # this wrapper's arrays and, in a compiled flight, the loop's copy of them.
    def scale_gain(self, j: int, factor: float) -> None:
        """Multiply the gain of plant input ``j`` by ``factor`` from now on."""
        self._gain[j] *= factor
        if self._block is not None:
            from bench.sim.loop_uncertainty import U
            self._block.view(U.gain)[j] = self._gain[j]

    def hold_input(self, j: int, value: float) -> None:
        """Hand the plant ``value`` for input ``j`` from now on, whatever the command."""
        self._hold[j], self._hold_value[j] = 1.0, value
        if self._block is not None:
            from bench.sim.loop_uncertainty import U
            self._block.view(U.hold)[j] = 1.0
            self._block.view(U.hold_value)[j] = value

    def _held(self, u: np.ndarray) -> np.ndarray:
        """What the plant receives for the controller's ``u``: delayed, times the input gain
        (a held input: its held value)."""
        held = self._buffer[self._head] if self.n_delay else u
        if not self._log_applied:
            return held
        np.multiply(held, self._gain, out=self._applied)
        for j in np.flatnonzero(self._hold):
            self._applied[j] = self._hold_value[j]
        return self._applied

    def step(self, u: np.ndarray) -> np.ndarray:
        held = self._held(u).copy()
        if self.n_delay:
            self._buffer[self._head] = u
            self._head = (self._head + 1) % self.n_delay
        x = self.inner.step(held)
        self._k += 1
        return self._measure(x)

    def output(self) -> np.ndarray:
        return self.inner.output()

    @property
    def output_matrix(self) -> np.ndarray | None:
        return self.inner.output_matrix

    def write_channels(self, out: np.ndarray, u: np.ndarray) -> None:
        held = self._held(u)
        self.inner.write_channels(out[:self._n_inner], held)
        i = self._n_inner
        if self._log_applied:
            out[i:i + self.n_controls] = held
            i += self.n_controls
        if self._measured:
            out[i:i + self.n_states] = self._x
            i += self.n_states
        if self._atmosphere is not None:
            out[i] = self._atmosphere.wind_down_fps()
            i += 1
        if self.failures:
            out[i] = np.count_nonzero(self._failure_steps <= self._k)

    def departure(self) -> str | None:
        return self.inner.departure()

    def sampled_map(self):
        """The true plant's map: the compiled loop reads and writes the true plant, and
        carries the uncertainty as data (:meth:`loop_block`)."""
        return self.inner.sampled_map()

    def loop_block(self, n_rows: int, native: bool) -> LoopBlock | None:
        """This wrapper's settings as the compiled loops' data for a run of ``n_rows`` rows
        (:mod:`bench.sim.loop_uncertainty`), or None when they cannot carry them (the wind
        channel without a checked C++ address for its property).

        The noise table is drawn from a generator seeded as :meth:`reset` seeds this
        wrapper's, one ``standard_normal(n)`` per row: the numbers the general loop draws.
        """
        from bench.sim.loop_uncertainty import LoopBlock, U
        extra_reads = None
        if self._atmosphere is not None:
            if not native:
                return None
            if self._wind_read is None:
                from bench.sim.plants.jsbsim_native import native_handles
                node = self._atmosphere.nodes[_WIND_DOWN]
                handles = native_handles(self.inner.fdm, (node,), ())
                if handles is None:
                    return None
                self._wind_read = handles.reads
            extra_reads = self._wind_read
        noise = None
        if self._noisy:
            rng = np.random.default_rng(self.uncertainty.sensor.seed)
            noise = self._noise_std * rng.standard_normal((n_rows, self.n_states))
        block = LoopBlock(self.n_states, self.n_controls, self.n_delay, noise, measured=self._measured,
                          log_applied=self._log_applied, log_wind=self._atmosphere is not None,
                          bias=self._bias, gain=self._gain, extra_reads=extra_reads,
                          failure_steps=self._failure_steps)
        self._sensor_failures.write(block)
        block.view(U.hold)[:] = self._hold
        block.view(U.hold_value)[:] = self._hold_value
        self._block = block
        return block

    def info(self) -> dict:
        from bench.config.failures import describe
        return {**self.inner.info(), "uncertainty": self.uncertainty.model_dump(),
                "transport_delay_steps": self.n_delay,
                "failures": describe(self.failures, self.dt_s)}

    def __getattr__(self, name: str):
        # Builders read plant facts (speed_fps, actuator, ...): the true plant's.
        if name == "inner":
            raise AttributeError(name)
        return getattr(self.inner, name)


class _SensorFailures:
    """The sensor failures as per-entry data: a bias step (``bias_step`` from step
    ``bias_from``) and a stuck entry (from step ``stuck_from`` it holds the value seen
    then), the reference of :func:`bench.sim.loop_uncertainty.seen`'s."""

    def __init__(self, failures: tuple, n: int, dt_s: float):
        from bench.config.failures import SENSOR_TYPES
        self.bias_step, self.bias_from = np.zeros(n), np.full(n, np.inf)
        self.stuck_from, self.stuck_value = np.full(n, np.inf), np.zeros(n)
        for i, f in enumerate(failures):
            if f.type not in SENSOR_TYPES:
                continue
            if f.entry >= n:
                raise ValueError(f"failures[{i}] ({f.type}).entry = {f.entry}: the measurement x has "
                                 f"{n} entries (0 .. {n - 1})")
            step = f.start_step(dt_s)
            if f.type == "sensor_bias":
                if np.isfinite(self.bias_from[f.entry]):
                    raise ValueError(f"failures[{i}] (sensor_bias): entry {f.entry} has a bias step "
                                     "already: give one per entry")
                self.bias_step[f.entry], self.bias_from[f.entry] = f.value, step
            else:
                self.stuck_from[f.entry] = min(self.stuck_from[f.entry], step)
        self.any = bool(np.isfinite(self.bias_from).any() or np.isfinite(self.stuck_from).any())

    def reset(self) -> None:
        self.stuck_value[:] = 0.0

    def apply(self, out: np.ndarray, k: int) -> None:
        """The failures at row ``k`` on the measurement ``out`` (in place)."""
        for i in range(out.size):
            if k >= self.bias_from[i]:
                out[i] += self.bias_step[i]
            if k >= self.stuck_from[i]:
                if k == self.stuck_from[i]:
                    self.stuck_value[i] = out[i]
                out[i] = self.stuck_value[i]

    def write(self, block: LoopBlock) -> None:
        """Into a compiled flight's data."""
        from bench.sim.loop_uncertainty import U
        block.view(U.bias_step)[:] = self.bias_step
        block.view(U.bias_from)[:] = self.bias_from
        block.view(U.stuck_from)[:] = self.stuck_from


def wrap_plant(plant: Plant, config: UncertaintyConfig, failures: tuple = ()) -> Plant:
    """``plant`` itself for neutral settings and no failure, else an :class:`UncertainPlant`
    around it.

    Raises
    ------
    bench.errors.ScenarioError
        Naming the key, for a delay that is not a whole number of steps, a noise or bias
        of the wrong length, or turbulence on a plant without JSBSim.
    """
    if config.neutral and not failures:
        return plant
    try:
        return UncertainPlant(plant, config, failures)
    except ValueError as exc:
        raise ScenarioError(str(exc)) from None


__all__ = ["UncertainPlant", "wrap_plant"]
