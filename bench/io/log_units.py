"""The unit of every run-log column, declared in the log's metadata (``metadata["units"]``).

The log's unit system (docs/log_format.md, "Units"):

* controller-facing signals are in **controller units**, the units the plant
  declares: ``y``, ``y_cmd``, ``y_model`` (and ``_i``) in the unit of their
  output's label (``metadata["outputs"][i]["label"]``, e.g. ``alpha - alpha_trim
  [rad]``); ``u``, ``u_nominal``, ``u_adaptive``, ``u_robust`` in the unit of
  ``metadata["control_label"]``; ``e_i``, ``z_model_i`` in the unit of
  ``metadata["z_labels"][i]``.  For the flying wing that is rad, rad/s, rad s;
  the simple example is dimensionless.  These names stay unit-free because
  they are the same columns for every plant;
* every other column carries its unit in its name (``time_s``, ``alpha_deg``,
  ``q_deg_s``, ``V_fps``, ``elevon_cmd_dev_rad``, ...); a name without a unit
  suffix (``mach``, ``x1``, ``delta``) is dimensionless;
* the NN's internals (``nn_*``, ``zeta``) are dimensionless: they live in the
  NN's scaled input space.

``"-"`` marks a dimensionless column.
"""

from __future__ import annotations

import re
from typing import Iterable, Mapping

#: Name suffix -> unit, longest first (``_rad_s`` before ``_s``).
SUFFIX_UNITS = (("_rad_s2", "rad/s^2"), ("_rad_s", "rad/s"), ("_deg_s", "deg/s"), ("_ft_s2", "ft/s^2"),
                ("_rad", "rad"), ("_deg", "deg"), ("_fps", "ft/s"), ("_ft", "ft"), ("_psf", "lbf/ft^2"),
                ("_lbs", "lbf"), ("_norm", "-"), ("_pct", "%"), ("_s", "s"))
DIMENSIONLESS = "-"


def _bracket(label: object) -> str:
    m = re.search(r"\[([^\]]*)\]\s*$", str(label or ""))
    return m.group(1) if m else DIMENSIONLESS


def _index(col: str, stem: str) -> int | None:
    """0 for ``stem`` itself, i for ``stem_i``; None when ``col`` is not that signal."""
    if col == stem:
        return 0
    if col.startswith(stem + "_") and col[len(stem) + 1:].isdigit():
        return int(col[len(stem) + 1:])
    return None


def column_unit(col: str, meta: Mapping) -> str:
    """The unit of log column ``col`` as logged (see the module docstring)."""
    outputs = meta.get("outputs") or [{"label": meta.get("output_label", "")}]
    for stem in ("y_cmd", "y_model", "y"):
        i = _index(col, stem)
        if i is not None:
            return _bracket(outputs[i]["label"]) if i < len(outputs) else DIMENSIONLESS
    for stem in ("u_nominal", "u_adaptive", "u_robust", "u"):
        if _index(col, stem) is not None:
            return _bracket(meta.get("control_label"))
    for stem in ("e", "z_model"):
        i = _index(col, stem)
        if i is not None:
            labels = meta.get("z_labels") or []
            return _bracket(labels[i]) if i < len(labels) else DIMENSIONLESS
    if col.startswith("nn_") or col == "zeta":
        return DIMENSIONLESS
    for suffix, unit in SUFFIX_UNITS:
        if col.endswith(suffix):
            return unit
    return DIMENSIONLESS


def column_units(columns: Iterable[str], meta: Mapping) -> dict[str, str]:
    """``{column: unit}`` for every column, in log order (``metadata["units"]``)."""
    return {c: column_unit(c, meta) for c in columns}


#: metric-name suffixes whose unit the name says (:func:`metric_unit`), longest first
_METRIC_SUFFIXES = (("_pct", "% of peak y_model"), ("_deg_s", "deg/s"), ("_deg", "deg"), ("_db", "dB"),
                    ("_rad_s", "rad/s"), ("_rad", "rad"), ("_s", "s"))
#: metric stems in the unit of the controlled output (``y``), of the control (``u``)
_OUTPUT_METRICS = ("rms_tracking_error", "peak_tracking_error", "rms_command_error", "peak_command_error",
                   "peak_y_model")
_CONTROL_METRICS = ("peak_u", "peak_u_nominal", "peak_u_adaptive", "peak_u_robust", "peak_nn_output",
                    "peak_nn_total")


def metric_unit(key: str, meta: Mapping) -> str:
    """The unit of a ``summary.json`` metric or design fact (:func:`bench.analysis.metrics.run_metrics`).

    Tracking and command errors and ``peak_y_model`` (``_i``: output i's) are in the
    output's unit, ``peak_u*`` and the NN's output in the control's (both from the log's
    metadata, as :func:`column_unit`); ``peak_u_rate_per_s`` in the control's unit per
    second; ``chatter_*_per_s`` in reversals/s; ``*_pct`` in % of the peak ``|y_model|``;
    a name ending in a unit (``_deg``, ``_deg_s``, ``_s``, ``_db``) in that unit; anything
    else (the NN weights' norm, the Eq. 25 and 27 measures) is dimensionless, ``"-"``.
    """
    stem, index = key, ""
    m = re.fullmatch(r"(.*)_(\d+)", key)
    if m and m.group(1) in _OUTPUT_METRICS + ("peak_tracking_error_pct",):
        stem, index = m.group(1), "_" + m.group(2)
    if stem.startswith("chatter_") and stem.endswith("_per_s"):
        return "reversals/s"
    if stem == "peak_u_rate_per_s":
        unit = column_unit("u", meta)
        return "1/s" if unit == DIMENSIONLESS else (f"{unit[:-2]}/s^2" if unit.endswith("/s") else f"{unit}/s")
    if stem in _OUTPUT_METRICS:
        outputs = meta.get("outputs") or []
        units = {_bracket(o.get("label")) for o in outputs}
        if not index and len(units) > 1:      # the worst output's, whichever that is
            return "unit of the worst output"
        return column_unit("y" + index, meta)
    if stem in _CONTROL_METRICS:
        return column_unit("u", meta)
    for suffix, unit in _METRIC_SUFFIXES:
        if stem.endswith(suffix):
            return unit
    return DIMENSIONLESS


def format_quantity(value, unit: str, digits: int = 4) -> str:
    """``value`` to ``digits`` significant digits with its unit (none when dimensionless)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return str(value)
    text = f"{value:.{digits}g}"
    return text if unit in ("", DIMENSIONLESS) else f"{text} {unit}"
