"""Metrics of one run, computed from its log (a DataFrame), so that a run's
summary and a later comparison of logs use the same definitions.

Tracking error is ``y_model - y`` (against the response model, the paper's
figure of merit; the figures' and the view's sign, ``e = z_m - z``), command error
``y_cmd - y``: their metrics are magnitudes (rms, peak), so the sign does not enter
them; with several controlled outputs,
each output's and the worst output's.  Values are in the units of
the log's columns; ``*_pct`` values are percentages of the peak ``|y_model|``.

Chatter (``chatter_*_per_s``) is the number of direction reversals of a signal per
second of flight: sign changes of its step-to-step increments ``x[k+1] - x[k]``
(:func:`reversals_per_s`).  A smooth signal of bandwidth ``w`` rad/s reverses at
most about ``w / pi`` times a second; a switching term sampled at ``1/dt`` reverses
up to ``1/(2 dt)`` times.  Floating-point noise does not count: an increment
smaller than :data:`CHATTER_FLOOR_REL` times the signal's peak magnitude is no
motion (skipped, neither counted nor breaking a run of one sign), which is ~1e7
times the rounding of float64 (2.2e-16 relative) and far below any motion a
plant responds to.
"""

from __future__ import annotations

import re

import numpy as np
import pandas as pd


def _peak(x: np.ndarray) -> float:
    x = x[np.isfinite(x)]
    return float(np.max(np.abs(x))) if x.size else float("nan")


def _rms(x: np.ndarray) -> float:
    """The rms of the finite samples of ``x`` (NaN if none): inf, without a RuntimeWarning,
    when their squares overflow (beyond ~1.3e154, a run that blew up, e.g. under sensor
    noise of 1e300): that result is the metric's, not an error."""
    x = x[np.isfinite(x)]
    if not x.size:
        return float("nan")
    with np.errstate(over="ignore"):
        return float(np.sqrt(np.mean(x * x)))


#: Increments below this fraction of a signal's peak |x| are taken as no motion (chatter).
CHATTER_FLOOR_REL = 1e-9


def reversals_per_s(x: np.ndarray, dt_s: float, floor_rel: float = CHATTER_FLOOR_REL) -> float:
    """Direction reversals per second of a sampled signal (its chatter).

    Parameters
    ----------
    x : (N,) samples at the step ``dt_s`` (s); non-finite samples end the count there
    floor_rel : increments smaller than ``floor_rel * max|x|`` are not motion

    Returns
    -------
    Sign changes of the significant increments ``diff(x)``, divided by the
    duration ``(N - 1) dt_s``; 0 for a constant or too short signal.
    """
    x = np.asarray(x, dtype=float)
    bad = np.flatnonzero(~np.isfinite(x))
    if bad.size:
        x = x[:bad[0]]
    if x.size < 3:
        return 0.0
    d = np.diff(x)
    floor = floor_rel * float(np.max(np.abs(x)))
    s = np.sign(d[np.abs(d) > floor])
    changes = int(np.count_nonzero(s[1:] != s[:-1])) if s.size > 1 else 0
    return changes / ((x.size - 1) * dt_s)


def _chatter_of(frame: pd.DataFrame, base: str, dt_s: float) -> float:
    cols = vector_columns(frame, base)
    return max((reversals_per_s(frame[c].to_numpy(), dt_s) for c in cols), default=float("nan"))


def _nn_total(frame: pd.DataFrame) -> list[np.ndarray]:
    """``u_c = u_ad - nu_r`` per control (what the adaptive element subtracts, Eq. 19)."""
    ad, rb = vector_columns(frame, "u_adaptive"), vector_columns(frame, "u_robust")
    return [frame[a].to_numpy() - frame[r].to_numpy() for a, r in zip(ad, rb)]


def vector_columns(frame: pd.DataFrame, base: str) -> list[str]:
    """The columns of a signal: ``base`` itself, or ``base_0, base_1, ...`` of a vector one."""
    if base in frame.columns:
        return [base]
    return [c for c in frame.columns if c.startswith(base + "_") and c[len(base) + 1:].isdigit()]


def _peak_of(frame: pd.DataFrame, base: str) -> float:
    cols = vector_columns(frame, base)
    return max((_peak(frame[c].to_numpy()) for c in cols), default=float("nan"))


def output_columns(frame: pd.DataFrame) -> list[tuple[str, str, str]]:
    """``(y, y_model, y_cmd)`` column names of each controlled output of a log."""
    if "y" in frame.columns:
        return [("y", "y_model", "y_cmd")]
    return [(f"y_{i}", f"y_model_{i}", f"y_cmd_{i}") for i in range(len(vector_columns(frame, "y")))]


def _tracking(frame: pd.DataFrame, y: str, y_model: str, y_cmd: str) -> dict[str, float]:
    y_v, y_m, y_c = (frame[c].to_numpy() for c in (y, y_model, y_cmd))
    peak_model = _peak(y_m)
    err = y_v - y_m
    return {
        "rms_tracking_error": _rms(err),
        "peak_tracking_error": _peak(err),
        "peak_tracking_error_pct": 100.0 * _peak(err) / peak_model if peak_model > 0 else float("nan"),
        "rms_command_error": _rms(y_v - y_c),
        "peak_command_error": _peak(y_v - y_c),
        "peak_y_model": peak_model,
    }


#: The other adaptive laws' logged norms (their weights' and estimates'), each reported as
#: ``peak_<column>`` in a run that flew the law, as the NN's ``nn_weight_norm`` is.
LAW_NORM_COLUMNS = ("mrac_theta_norm", "l1_sigma_norm", "l1_prediction_error_norm")


def run_metrics(frame: pd.DataFrame, dt_s: float) -> dict[str, float]:
    """Tracking, control and NN metrics of one log.

    With k > 1 controlled outputs the tracking metrics are given per output (suffix
    ``_0, _1, ...``, each in its output's units) and, unsuffixed, the worst output's
    (largest peak, rms and percentage: each output is judged against its own response).

    Parameters
    ----------
    frame : the log (columns of bench.sim.runner.log_columns)
    dt_s : the run's step, s (for rates)
    """
    per_output = [_tracking(frame, *cols) for cols in output_columns(frame)]
    out = {key: max(t[key] for t in per_output) for key in per_output[0]}
    if len(per_output) > 1:
        for i, t in enumerate(per_output):
            out.update({f"{key}_{i}": value for key, value in t.items()})
    out.update({
        "peak_u": _peak_of(frame, "u"),
        "peak_u_rate_per_s": max((_peak(np.diff(frame[c].to_numpy()) / dt_s)
                                  for c in vector_columns(frame, "u")), default=float("nan")),
        "peak_u_nominal": _peak_of(frame, "u_nominal"),
        "peak_u_adaptive": _peak_of(frame, "u_adaptive"),
        "peak_u_robust": _peak_of(frame, "u_robust"),
        "peak_nn_output": _peak_of(frame, "u_adaptive"),
        "peak_nn_weight_norm": _peak_of(frame, "nn_weight_norm"),     # NaN: no NN flew
        **{f"peak_{c}": _peak_of(frame, c) for c in LAW_NORM_COLUMNS if c in frame},
        "peak_nn_total": max((_peak(c) for c in _nn_total(frame)), default=float("nan")),
        "chatter_u_per_s": _chatter_of(frame, "u", dt_s),
        "chatter_u_nominal_per_s": _chatter_of(frame, "u_nominal", dt_s),
        "chatter_u_adaptive_per_s": _chatter_of(frame, "u_adaptive", dt_s),
        "chatter_nn_total_per_s": max((reversals_per_s(c, dt_s) for c in _nn_total(frame)),
                                      default=float("nan")),
    })
    out.update(actuator_metrics(frame, dt_s))
    out.update(mapped_control_metrics(frame, dt_s))
    return out


#: The names :func:`mapped_control_metrics` gives, whatever a mapping calls its controls.
MAPPED_CONTROL_METRIC = re.compile(r"peak_\w+_(pos_\w+|rate_\w+_s)")

#: A surface within this fraction of its travel from a stop, or of its rate limit, is on it.
ON_LIMIT_FRACTION = 0.005


def mapped_control_metrics(frame: pd.DataFrame, dt_s: float) -> dict[str, float]:
    """The logged controls of a mapped JSBSim aircraft (the F-16's elevator), from their
    ``<name>_pos_<unit>`` and ``<name>_act_rate_<unit>_s`` columns and the mapping in the log's
    metadata: ``peak_<name>_pos_<unit>`` (absolute position), ``peak_<name>_rate_<unit>_s``,
    and, the longest over the controls as the flying wing's, ``time_on_rate_limit_s`` (rate
    within :data:`ON_LIMIT_FRACTION` of the bench actuator's limit) and
    ``time_on_position_limit_s`` (position within that fraction of the travel from a stop).
    Empty for any other log."""
    plant = frame.attrs.get("metadata", {}).get("plant", {})
    controls = (plant.get("mapping") or {}).get("controls") or {} if isinstance(plant, dict) else {}
    out: dict[str, float] = {}
    on_rate, on_stop = [], []
    for name, c in controls.items():
        pos_col, rate_col = f"{name}_pos_{c['unit']}", f"{name}_act_rate_{c['unit']}_s"
        if not c.get("log_channels") or pos_col not in frame or rate_col not in frame:
            continue
        pos, rate = frame[pos_col].to_numpy(), frame[rate_col].to_numpy()
        out[f"peak_{name}_pos_{c['unit']}"] = _peak(pos)
        out[f"peak_{name}_rate_{c['unit']}_s"] = _peak(rate)
        limit = (c.get("actuator") or {}).get("rate_limit_per_s")
        if limit:
            on_rate.append(float(np.sum(np.abs(rate) >= (1.0 - ON_LIMIT_FRACTION) * limit) * dt_s))
        lo, hi = c["limits"]
        margin = ON_LIMIT_FRACTION * (hi - lo)
        on_stop.append(float(np.sum((pos <= lo + margin) | (pos >= hi - margin)) * dt_s))
    if on_rate:
        out["time_on_rate_limit_s"] = max(on_rate)
    if on_stop:
        out["time_on_position_limit_s"] = max(on_stop)
    return out


def actuator_metrics(frame: pd.DataFrame, dt_s: float, rate_limit_deg_s: float | None = None,
                     position_limit_deg: float | None = None) -> dict[str, float]:
    """Elevon metrics when the log has the aircraft's elevon channels (deg, deg/s).

    Time on a limit counts the steps within :data:`ON_LIMIT_FRACTION` of it.  Limits default to the
    ones recorded in the log's metadata (``frame.attrs['metadata']['plant']``).
    """
    if "elevon_pos_deg" not in frame.columns:
        return {}
    plant = frame.attrs.get("metadata", {}).get("plant", {})
    act = plant.get("actuator", {}) if isinstance(plant, dict) else {}
    rate_limit = rate_limit_deg_s or act.get("rate_limit_deg_s")
    pos_limit = position_limit_deg or act.get("position_limit_deg")
    pos = frame["elevon_pos_deg"].to_numpy()
    rate = frame["elevon_rate_deg_s"].to_numpy() if "elevon_rate_deg_s" in frame else np.gradient(pos, dt_s)
    out = {"peak_elevon_deg": _peak(pos), "peak_elevon_rate_deg_s": _peak(rate)}
    near = 1.0 - ON_LIMIT_FRACTION
    if rate_limit:
        out["time_on_rate_limit_s"] = float(np.sum(np.abs(rate) >= near * rate_limit) * dt_s)
    if pos_limit:
        out["time_on_position_limit_s"] = float(np.sum(np.abs(pos) >= near * pos_limit) * dt_s)
    return out
