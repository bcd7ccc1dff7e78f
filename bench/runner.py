"""The closed-loop runner: plant + controller + command -> plain-data time history.

The run returns a :class:`RunResult` (column names, a 2-D float array, the
departure if any); it never writes files or imports plotting code.  Each row
holds the values at ``time_s``: the command, the controller's signals for the
step starting then, and the plant channels at that time.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from bench.plant import Plant
from controllers.interface import Controller


@dataclass
class RunResult:
    """A closed-loop time history and how the run ended.

    Attributes
    ----------
    columns : tuple of str
        ``time_s, y_cmd, y_model, y, u_nominal.., u_adaptive.., u_robust.., u.., nn_weight_norm``,
        the plant channels, then the controller's own signals.
    data : ndarray, shape (n_rows, len(columns))
    departed : bool
    departure_time_s : float or None
    departure_reason : str or None
    interrupted : bool
        True when the run was stopped by the user (KeyboardInterrupt); ``data`` holds what was flown.
    wall_time_s : float
    """

    columns: tuple[str, ...]
    data: np.ndarray
    departed: bool = False
    departure_time_s: float | None = None
    departure_reason: str | None = None
    interrupted: bool = False
    wall_time_s: float = 0.0
    info: dict = field(default_factory=dict)

    def column(self, name: str) -> np.ndarray:
        return self.data[:, self.columns.index(name)]


def log_columns(plant: Plant, controller: Controller) -> tuple[str, ...]:
    """Log column order shared by every plant and controller."""
    sig = controller.signal_names
    n_std = sig.index("nn_weight_norm") + 1
    return ("time_s", "y_cmd", sig[0], "y") + sig[1:n_std] + tuple(plant.channel_names) + sig[n_std:]


def run_closed_loop(plant: Plant, controller: Controller, command, duration_s: float) -> RunResult:
    """Fly ``controller`` on ``plant`` for ``duration_s`` at the plant's step.

    Stops early, keeping the history flown so far, when the plant reports a
    departure or a non-finite control appears, or on KeyboardInterrupt.
    """
    dt = plant.dt_s
    n = int(round(duration_s / dt)) + 1
    t = np.arange(n) * dt
    y_c, y_c_dot = command.sample(t)
    n_sig = len(controller.signal_names)
    n_ch = len(plant.channel_names)
    # Working layout: time_s, y_cmd, y, controller signals, plant channels (one slice each);
    # the log's column order is applied once at the end.
    data = np.full((n, 3 + n_sig + n_ch), np.nan)
    data[:, 0] = t
    data[:, 1] = y_c
    sig = slice(3, 3 + n_sig)
    ch = slice(3 + n_sig, 3 + n_sig + n_ch)
    signals = controller.signals
    result = RunResult(log_columns(plant, controller), data)

    x = plant.reset()
    controller.reset(x, float(y_c[0]))
    wall0 = time.perf_counter()
    k = 0
    try:
        for k in range(n):
            u = controller.update(x, y_c[k], y_c_dot[k])
            row = data[k]
            row[2] = plant.output()
            row[sig] = signals
            plant.write_channels(row[ch], u)
            if not all(map(math.isfinite, u)):
                _depart(result, t[k], "non-finite control")
                break
            if k == n - 1:
                break
            x = plant.step(u)
            reason = plant.departure()
            if reason is not None:
                _depart(result, t[k + 1], reason)
                k += 1
                data[k, 2] = plant.output()
                plant.write_channels(data[k, ch], u)
                break
    except KeyboardInterrupt:
        result.interrupted = True
    result.wall_time_s = time.perf_counter() - wall0
    n_std = controller.signal_names.index("nn_weight_norm") + 1
    order = np.r_[0, 1, 3, 2, np.arange(4, 3 + n_std), np.arange(3 + n_sig, 3 + n_sig + n_ch),
                  np.arange(3 + n_std, 3 + n_sig)]
    result.data = data[:k + 1, order]
    return result


def _depart(result: RunResult, t_s: float, reason: str) -> None:
    result.departed = True
    result.departure_time_s = float(t_s)
    result.departure_reason = reason
