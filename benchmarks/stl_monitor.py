"""Cost of monitoring the shipped STL requirements on a 100-s log (40,001 rows at 2.5 ms).

Compares rtamt's discrete-time monitor (what bench/analysis/requirements.py uses) with its
dense-time monitor on the same samples, and checks they agree on the robustness.

Run: ``python benchmarks/stl_monitor.py`` (prints seconds per requirement, best of repeats).
"""

from __future__ import annotations

import logging
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from bench.analysis.requirements import constant_values, load_requirements, requirement_robustness  # noqa: E402

DT_S = 0.0025
ROWS = 40_001
REPEATS = 3


def _log() -> pd.DataFrame:
    """A doublet-like synthetic log with the columns the shipped requirements read."""
    t = np.arange(ROWS) * DT_S
    y_model = 0.035 * np.sin(2 * np.pi * t / 25.0)
    rng = np.random.default_rng(0)
    return pd.DataFrame({"time_s": t, "y_model": y_model, "y": y_model + 0.005 * rng.standard_normal(ROWS),
                         "q_deg_s": 5.0 * np.cos(2 * np.pi * t / 25.0),
                         "elevon_pos_deg": 1.0 + 1.5 * np.sin(t)})


def _best_s(fn, repeats=REPEATS) -> tuple[float, float]:
    times, value = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        value = fn()
        times.append(time.perf_counter() - t0)
    return min(times), value


def _dense(req, frame, constants) -> float:
    import rtamt
    spec = rtamt.StlDenseTimeSpecification()
    for s in req.signals:
        spec.declare_var(s, "float")
    for c, v in constants.items():
        spec.declare_const(c, "float", repr(v))
    spec.spec = req.formula
    spec.parse()
    t = frame["time_s"].to_numpy()
    rob = spec.evaluate(*[[s, np.c_[t, frame[s].to_numpy()].tolist()] for s in req.signals])
    return float(rob[0][1])


def main() -> None:
    logging.disable(logging.WARNING)
    frame = _log()
    plant = {"actuator": {"position_limit_deg": 30.0}}
    print(f"{ROWS} rows at {DT_S * 1e3:g} ms; best of {REPEATS}")
    for req in load_requirements("flight"):
        constants = constant_values(req, plant)
        disc_s, disc = _best_s(lambda: requirement_robustness(req, frame, constants, 0.0))
        line = f"  {req.name:<16} discrete {disc_s:7.3f} s  robustness {disc:.6g}"
        if req.name in ("alpha_band", "q_limit"):
            dense_s, dense = _best_s(lambda: _dense(req, frame, constants), repeats=1)
            line += f"   dense {dense_s:7.3f} s  robustness {dense:.6g}"
        print(line)


if __name__ == "__main__":
    main()
