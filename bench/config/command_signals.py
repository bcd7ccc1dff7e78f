"""Command signals ``y_c(t)`` with their derivatives ``y_c_dot(t)``.

Theorem assumption 1 asks for a bounded, continuously differentiable command.
Every signal here but :class:`Sinusoid` is a sum of level changes, each blended in by
the cosine ramp

    r(tau) = (1 - cos(pi tau / T)) / 2   for 0 <= tau <= T   (0 before, 1 after)

whose derivative ``pi/(2T) sin(pi tau/T)`` is continuous and zero at both ends,
so ``y_c`` is C^1 with ``|y_c_dot| <= pi |jump| / (2T)``.  Signals are sampled
for the whole run at once (no per-step Python cost).

Units are those of the controlled output (dimensionless in the simple example,
radians of alpha about trim in the flight example).  A plant with ``k``
controlled outputs flies a :class:`CommandVector` of ``k`` such signals.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class SmoothedSteps:
    """Piecewise-constant levels with cosine-ramped transitions.

    Parameters
    ----------
    times_s : (n,) start time of each transition, s (increasing)
    levels : (n,) level reached at the end of each transition (starting from 0)
    rise_time_s : ramp duration ``T`` of every transition, s (> 0)
    """

    times_s: tuple[float, ...]
    levels: tuple[float, ...]
    rise_time_s: float

    def sample(self, t_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Return ``(y_c, y_c_dot)`` at the times ``t_s``."""
        t_s = np.asarray(t_s, dtype=float)
        y = np.zeros_like(t_s)
        y_dot = np.zeros_like(t_s)
        T = self.rise_time_s
        previous = 0.0
        for t0, level in zip(self.times_s, self.levels):
            jump = level - previous
            since = t_s - t0
            # r(tau) with tau clipped to [0, T]: 0 before (nothing to add), exactly 1 after
            # (cos(pi) = -1), the cosine only inside the ramp (a run's few percent of samples)
            y[since >= T] += jump
            ramp = (since > 0.0) & (since < T)
            y[ramp] += jump * 0.5 * (1.0 - np.cos(np.pi * since[ramp] / T))
            inside = (t_s > t0) & (t_s < t0 + T)
            y_dot[inside] += jump * 0.5 * np.pi / T * np.sin(np.pi * (t_s[inside] - t0) / T)
            previous = level
        return y, y_dot


def doublet_train(amplitude: float, start_s: float, hold_s: float, period_s: float,
                  count: int, rise_time_s: float) -> SmoothedSteps:
    """``count`` doublets ``+A`` for ``hold_s``, ``-A`` for ``hold_s``, back to 0, every ``period_s``."""
    times: list[float] = []
    levels: list[float] = []
    for k in range(count):
        t0 = start_s + k * period_s
        times += [t0, t0 + hold_s, t0 + 2.0 * hold_s]
        levels += [amplitude, -amplitude, 0.0]
    return SmoothedSteps(tuple(times), tuple(levels), rise_time_s)


def square_wave(amplitude: float, start_s: float, period_s: float, duration_s: float,
                rise_time_s: float) -> SmoothedSteps:
    """A square wave ``+A / -A`` of period ``period_s`` from ``start_s`` until ``duration_s``."""
    times: list[float] = []
    levels: list[float] = []
    t, sign = start_s, 1.0
    while t < duration_s:
        times.append(t)
        levels.append(sign * amplitude)
        t += 0.5 * period_s
        sign = -sign
    return SmoothedSteps(tuple(times), tuple(levels), rise_time_s)


@dataclass(frozen=True)
class Sinusoid:
    """``y_c = offset + amplitude sin(omega t)``, ``y_c_dot = amplitude omega cos(omega t)``.

    The textbook excitation of adaptive-control counterexamples (Rohrs et al. 1985: offset
    0.3, amplitude 1.85, omega 16.1 rad/s).  Smooth for t >= 0; a run starts at t = 0.

    Parameters
    ----------
    offset, amplitude : units of the controlled output
    frequency_rad_s : omega, rad/s
    """

    offset: float
    amplitude: float
    frequency_rad_s: float

    def sample(self, t_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Return ``(y_c, y_c_dot)`` at the times ``t_s``."""
        wt = self.frequency_rad_s * np.asarray(t_s, dtype=float)
        return (self.offset + self.amplitude * np.sin(wt),
                self.amplitude * self.frequency_rad_s * np.cos(wt))


@dataclass(frozen=True)
class CommandVector:
    """One command signal per controlled output: ``y_c(t)`` in R^k."""

    signals: tuple[SmoothedSteps | Sinusoid, ...]

    @property
    def n_outputs(self) -> int:
        return len(self.signals)

    def sample(self, t_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Return ``(y_c, y_c_dot)`` at the times ``t_s``, each of shape (len(t_s), k)."""
        pairs = [s.sample(t_s) for s in self.signals]
        return (np.stack([p[0] for p in pairs], axis=1), np.stack([p[1] for p in pairs], axis=1))
