"""Cost of one JSBSim step of the flying wing: bare ``fdm.run()`` and the bench plant's ``step()``.

Run: ``python benchmarks/jsbsim_step.py`` (prints microseconds per step, median of repeats).
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from bench.sim.plants.flying_wing import flying_wing_plant  # noqa: E402

DT_S = 1.0 / 400.0
STEPS = 4000
REPEATS = 7


def _median_us(fn) -> float:
    times = []
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        for _ in range(STEPS):
            fn()
        times.append((time.perf_counter() - t0) / STEPS * 1e6)
    return statistics.median(times)


def main() -> None:
    plant = flying_wing_plant(DT_S, 300.0, 5000.0)
    bare = _median_us(plant.fdm.run)
    plant.reset()
    u = np.zeros(1)
    stepped = _median_us(lambda: plant.step(u))
    out = np.zeros(len(plant.channel_names))
    plant.reset()
    logged = _median_us(lambda: (plant.step(u), plant.write_channels(out, u), plant.departure()))
    t0 = time.perf_counter()
    plant.reset()
    reset_ms = (time.perf_counter() - t0) * 1e3
    print(f"flying wing, dt = {DT_S:g} s, median of {REPEATS} x {STEPS} steps")
    print(f"  bare fdm.run()                         {bare:8.2f} us/step")
    print(f"  plant.step(u)                          {stepped:8.2f} us/step")
    print(f"  step + write_channels + departure      {logged:8.2f} us/step")
    print(f"  reset() (re-trim)                      {reset_ms:8.2f} ms")


if __name__ == "__main__":
    main()
