"""A failure case's outcome, read from its log: departed (when), peak error, recovered.

Definitions (the closing note of a failure evaluation states them with the numbers):

* tracking error ``e = y - y_model`` (the true output against the reference model), per
  output, shown in the output's display units (the aircraft: deg);
* ``peak_error`` is ``max |e|`` from the failure's start to the end of the flight (the
  row a departure ends on has no reference-model value and is left out);
* a run **recovers** when it did not depart and, over the *final window* (from
  ``window_start_s`` to the end: the last command manoeuvre), ``max |e|`` exceeds that of
  the same design flown without the failure by at most :data:`RECOVERY_FRACTION` of the
  command's amplitude: by the last manoeuvre the failure costs the design less than a
  quarter of the command in tracking.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

__all__ = ["RECOVERY_FRACTION", "FailureOutcome", "failure_outcome", "final_window", "outcome_of",
           "recovers"]

#: Largest final-window tracking error of a recovered run, as a fraction of the command amplitude.
RECOVERY_FRACTION = 0.25


@dataclass(frozen=True)
class FailureOutcome:
    """One run's outcome (units: s, and the output's display units for the errors)."""

    departed: bool
    departure_time_s: float | None
    departure_reason: str | None
    peak_error: float
    final_window_peak_error: float
    recovered: bool
    recovery_tolerance: float = float("nan")   # RECOVERY_FRACTION x the command amplitude, display units


def failure_outcome(frame: pd.DataFrame, summary: dict, start_s: float, window_start_s: float,
                    amplitude: float, display_scale: float = 1.0,
                    reference_final_peak: float = 0.0) -> FailureOutcome:
    """The outcome of one run's log ``frame`` (one controlled output) and ``summary``.

    Parameters
    ----------
    frame : the run's log (columns ``time_s``, ``y``, ``y_model``)
    summary : its summary (``run.departed``, ``run.departure_time_s``)
    start_s : the failure's start, s (0 for a run without failure)
    window_start_s : the final window's start, s
    amplitude : the command's amplitude, controller units
    display_scale : controller units -> display units (rad -> deg: 57.3)
    reference_final_peak : the final-window peak error of the design without the failure,
        display units (0: judge against the amplitude alone)
    """
    t = frame["time_s"].to_numpy()
    y_model = frame["y_model"].to_numpy()
    kept = np.isfinite(y_model)                   # the departure row has no reference-model value
    e = np.abs(frame["y"].to_numpy()[kept] - y_model[kept]) * display_scale
    t = t[kept]
    after = e[t >= start_s - 1e-9]
    final = e[t >= window_start_s - 1e-9]
    run = summary["run"]
    departed = bool(run["departed"])
    peak = float(after.max()) if after.size else float("nan")
    final_peak = float(final.max()) if final.size and not departed else float("nan")
    tolerance = RECOVERY_FRACTION * abs(amplitude) * display_scale
    return FailureOutcome(departed, run["departure_time_s"], run["departure_reason"], peak, final_peak,
                          recovers(departed, final_peak, reference_final_peak, tolerance), tolerance)


def recovers(departed: bool, final_peak: float, reference_final_peak: float, tolerance: float) -> bool:
    """The recovery test of the module docstring: no departure, and the final-window peak error
    exceeds the design's own without the failure by at most ``tolerance`` (display units)."""
    return not departed and final_peak - reference_final_peak <= tolerance


def final_window(scenario) -> tuple[float, float]:
    """``(start of the final window s, command amplitude)`` of a validated scenario: the last
    doublet of a doublet train, else (or when the run ends before that doublet starts) the
    last fifth of the run; amplitude 1 when the command states none."""
    cmd = scenario.command
    amplitude = getattr(cmd, "amplitude", 1.0)
    if getattr(cmd, "type", "") == "doublet_train":
        start_s = cmd.start_s + (cmd.count - 1) * cmd.period_s
        if start_s < scenario.duration_s:
            return start_s, amplitude
    return 0.8 * scenario.duration_s, amplitude


def outcome_of(scenario_file, overrides, reference_final_peak: float = 0.0,
               start_s: float | None = None) -> tuple[FailureOutcome, dict]:
    """Fly ``scenario_file`` with ``overrides`` and judge it: ``(outcome, summary)``; the peak
    error is taken from ``start_s`` on (default: the scenario's first failure, else 0)."""
    from bench.flight.experiment import fly_whole
    from bench.config.scenario import load_scenario
    scenario, _ = load_scenario(scenario_file, overrides)
    outcome = fly_whole(scenario_file, overrides, plots=False)   # Ctrl-C: KeyboardInterrupt
    if start_s is None:
        start_s = min((f.start_s for f in scenario.failures), default=0.0)
    window_s, amplitude = final_window(scenario)
    scale = outcome.frame.attrs["metadata"]["output_display"]["scale"]
    return (failure_outcome(outcome.frame, outcome.summary, start_s, window_s, amplitude, scale,
                            reference_final_peak), outcome.summary)
