"""A failure case's outcome, read from its log: departed (when), peak error, recovered.

Definitions (the closing note of a failure evaluation states them with the numbers):

* tracking error ``e = y - y_model`` (the true output against the reference model), per
  output, shown in the output's display units (the aircraft: deg);
* ``peak_error`` is ``max |e|`` from the failure's start to the end of the flight;
* a run **recovers** when it did not depart and, over the *final window* (from
  ``window_start_s`` to the end: the last command manoeuvre), ``max |e|`` is at most
  :data:`RECOVERY_FRACTION` of the command's amplitude: the aircraft flies the last
  manoeuvre after the failure about as well as a usable autopilot must.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

__all__ = ["RECOVERY_FRACTION", "FailureOutcome", "failure_outcome"]

#: Largest final-window tracking error of a recovered run, as a fraction of the command amplitude.
RECOVERY_FRACTION = 0.25


@dataclass(frozen=True)
class FailureOutcome:
    """One run's outcome (units: s, and the output's display units for the errors)."""

    departed: bool
    departure_time_s: float | None
    peak_error: float
    final_window_peak_error: float
    recovered: bool


def failure_outcome(frame: pd.DataFrame, summary: dict, start_s: float, window_start_s: float,
                    amplitude: float, display_scale: float = 1.0) -> FailureOutcome:
    """The outcome of one run's log ``frame`` (one controlled output) and ``summary``.

    Parameters
    ----------
    frame : the run's log (columns ``time_s``, ``y``, ``y_model``)
    summary : its summary (``run.departed``, ``run.departure_time_s``)
    start_s : the failure's start, s (0 for a run without failure)
    window_start_s : the final window's start, s
    amplitude : the command's amplitude, controller units
    display_scale : controller units -> display units (rad -> deg: 57.3)
    """
    t = frame["time_s"].to_numpy()
    e = np.abs(frame["y"].to_numpy() - frame["y_model"].to_numpy()) * display_scale
    e = np.where(np.isfinite(e), e, np.inf)
    after = e[t >= start_s - 1e-9]
    final = e[t >= window_start_s - 1e-9]
    run = summary["run"]
    departed = bool(run["departed"])
    peak = float(after.max()) if after.size else float("nan")
    final_peak = float(final.max()) if final.size and not departed else float("inf")
    recovered = (not departed) and final_peak <= RECOVERY_FRACTION * abs(amplitude) * display_scale
    return FailureOutcome(departed, run["departure_time_s"], peak, final_peak, recovered)
