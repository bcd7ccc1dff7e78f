"""Closed-loop step cost of the shipped scenarios, and the wall time of whole runs.

Run: ``python benchmarks/step_cost.py`` (numbers in its output; nothing is asserted).

For each scenario: the cost of one closed-loop step (everything the runner does per
row: controller, log row, plant step, departure check) in microseconds, the median
over repeated runs, and the wall time of the full-length run.  The simple example
runs in one compiled loop (``bench/sim/compiled_loop.py``); so does the flying wing
(``bench/sim/sampled_loop.py``), which calls JSBSim's C++ entry points directly.  For the
flying wing it also prints the bare ``fdm.run()`` of the same model from Python (the
issue's yardstick: a hot loop of nothing else), the same ``Run()`` called from compiled
code (JSBSim's own cost), the ratio closed-loop step / bare step, and the step cost
through jsbsim's Python API (``BENCH_JSBSIM_NATIVE=0``, the fallback path).
"""

from __future__ import annotations

import os
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from bench.flight.build import assemble  # noqa: E402
from bench.sim.runner import run_closed_loop  # noqa: E402
from bench.config.scenario import load_scenario  # noqa: E402

SIMPLE = ("simple_baseline", "simple_augmented")
FLIGHT = ("flying_wing_300_baseline", "flying_wing_300_augmented",
          "flying_wing_600_baseline", "flying_wing_600_augmented")
REPEATS = 5
SHORT_S = {"simple": 10.0, "flying": 20.0}


def step_cost_us(name: str, duration_s: float) -> float:
    """Median microseconds per closed-loop step over REPEATS runs of ``duration_s``."""
    scenario, _ = load_scenario(name, {"duration_s": duration_s})
    parts = assemble(scenario)
    run_closed_loop(parts.plant, parts.controller, parts.command, 1.0)      # warm-up (compiles)
    costs = []
    for _ in range(REPEATS):
        result = run_closed_loop(parts.plant, parts.controller, parts.command, duration_s)
        costs.append(result.wall_time_s / len(result.data) * 1e6)
    return statistics.median(costs)


def paired_ratio(name: str, duration_s: float, bare_plant, steps: int = 4000) -> float:
    """Median over REPEATS of (closed-loop step / bare ``fdm.run()``), each pair measured back
    to back, so that the machine's drift (several us here) cancels out of the ratio."""
    scenario, _ = load_scenario(name, {"duration_s": duration_s})
    parts = assemble(scenario)
    run_closed_loop(parts.plant, parts.controller, parts.command, 1.0)      # warm-up (compiles)
    ratios = []
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        for _ in range(steps):
            bare_plant.fdm.run()
        bare = (time.perf_counter() - t0) / steps
        result = run_closed_loop(parts.plant, parts.controller, parts.command, duration_s)
        ratios.append(result.wall_time_s / len(result.data) / bare)
    return statistics.median(ratios)


def full_run_s(name: str) -> float:
    scenario, _ = load_scenario(name)
    parts = assemble(scenario)
    t0 = time.perf_counter()
    run_closed_loop(parts.plant, parts.controller, parts.command, scenario.duration_s)
    return time.perf_counter() - t0


def bare_fdm_us(dt_s: float, steps: int = 4000) -> float:
    from bench.sim.plants.flying_wing import flying_wing_plant
    plant = flying_wing_plant(dt_s, 300.0, 5000.0)
    costs = []
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        for _ in range(steps):
            plant.fdm.run()
        costs.append((time.perf_counter() - t0) / steps * 1e6)
    return statistics.median(costs)


def bare_native_run_us(dt_s: float, steps: int = 4000) -> float:
    """``FGFDMExec::Run()`` called from compiled code, us per call (JSBSim alone)."""
    import numba
    from bench.sim.plants.flying_wing import flying_wing_plant
    from bench.sim.plants.jsbsim_native import run

    @numba.njit
    def loop(fdm, n):
        for _ in range(n):
            run(fdm)

    plant = flying_wing_plant(dt_s, 300.0, 5000.0)
    fdm = plant.sampled_map().native().fdm
    loop(fdm, 1)
    costs = []
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        loop(fdm, steps)
        costs.append((time.perf_counter() - t0) / steps * 1e6)
    return statistics.median(costs)


def through_python_api(measure, *args):
    """``measure(*args)`` with the native entry points switched off (the fallback loop)."""
    os.environ["BENCH_JSBSIM_NATIVE"] = "0"
    try:
        return measure(*args)
    finally:
        del os.environ["BENCH_JSBSIM_NATIVE"]


def main() -> None:
    print(f"closed-loop step cost, median of {REPEATS} runs (us/step), and one full run (s)")
    for name in SIMPLE:
        us = step_cost_us(name, SHORT_S["simple"])
        print(f"  {name:28s} {us:8.2f} us/step   full run {full_run_s(name):6.2f} s")
    dt_s = load_scenario(FLIGHT[0])[0].dt_s
    bare = bare_fdm_us(dt_s)
    print(f"  bare fdm.run() of the flying wing from Python, dt = {dt_s:g} s: {bare:.2f} us/step")
    print(f"  bare FGFDMExec::Run() from compiled code:               {bare_native_run_us(dt_s):.2f} us/step")
    from bench.sim.plants.flying_wing import flying_wing_plant
    bare_plant = flying_wing_plant(dt_s, 300.0, 5000.0)
    for name in FLIGHT:
        us = step_cost_us(name, SHORT_S["flying"])
        ratio = paired_ratio(name, SHORT_S["flying"], bare_plant)
        api = through_python_api(step_cost_us, name, SHORT_S["flying"])
        api_ratio = through_python_api(paired_ratio, name, SHORT_S["flying"], bare_plant)
        print(f"  {name:28s} {us:8.2f} us/step   {ratio:5.2f} x bare (paired)   "
              f"full run {full_run_s(name):6.2f} s   (through the Python API: {api:5.2f} us/step, "
              f"{api_ratio:4.2f} x)")


if __name__ == "__main__":
    main()
