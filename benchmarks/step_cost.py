"""Closed-loop step cost of the shipped scenarios, and the wall time of whole runs.

Run: ``python benchmarks/step_cost.py`` (numbers in its output; nothing is asserted).

For each scenario: the cost of one closed-loop step (controller update + log row
+ plant step + departure check, i.e. the runner's loop body) in microseconds,
the median over repeated runs, and the wall time of the full-length run.  For
the flying-wing scenarios it also prints the bare ``fdm.run()`` cost of the same
model (a hot loop of nothing else), the ratio closed-loop step / bare step, and
the time spent in ``plant.step`` and ``controller.update_logged`` (the compiled
controller step plus its log row) inside a real run (with the timing wrappers'
own ~0.2 us each).  The simple example runs in one compiled loop
(``bench/compiled_loop.py``), so its cost per step is the whole loop's.
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from bench.build import assemble  # noqa: E402
from bench.runner import run_closed_loop  # noqa: E402
from bench.scenario import load_scenario  # noqa: E402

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


def in_loop_split_us(name: str, duration_s: float) -> tuple[float, float]:
    """Microseconds per step spent in ``plant.step`` and in ``controller.update`` inside a
    real closed-loop run (their caches are colder there than in a bare loop)."""
    scenario, _ = load_scenario(name, {"duration_s": duration_s})
    parts = assemble(scenario)
    spent = {"step": 0.0, "update_logged": 0.0}
    for obj, attr in ((parts.plant, "step"), (parts.controller, "update_logged")):
        inner = getattr(obj, attr)

        def timed(*args, _inner=inner, _attr=attr):
            t0 = time.perf_counter()
            out = _inner(*args)
            spent[_attr] += time.perf_counter() - t0
            return out
        setattr(obj, attr, timed)
    result = run_closed_loop(parts.plant, parts.controller, parts.command, duration_s)
    n = len(result.data)
    return spent["step"] / n * 1e6, spent["update_logged"] / n * 1e6


def full_run_s(name: str) -> float:
    scenario, _ = load_scenario(name)
    parts = assemble(scenario)
    t0 = time.perf_counter()
    run_closed_loop(parts.plant, parts.controller, parts.command, scenario.duration_s)
    return time.perf_counter() - t0


def bare_fdm_us(dt_s: float, steps: int = 4000) -> float:
    from bench.plants.flying_wing import FlyingWingPlant
    plant = FlyingWingPlant(dt_s, 300.0, 5000.0)
    costs = []
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        for _ in range(steps):
            plant.fdm.run()
        costs.append((time.perf_counter() - t0) / steps * 1e6)
    return statistics.median(costs)


def per_step_parts_us(name: str, steps: int = 20_000) -> dict[str, float]:
    """Microseconds of each piece of a JSBSim closed-loop step, each timed alone in a hot loop
    (medians of REPEATS): what a step is made of, and so what limits it."""
    import numpy as np
    scenario, _ = load_scenario(name)
    parts = assemble(scenario)
    plant, ctrl = parts.plant, parts.controller
    x = plant.reset()
    ctrl.reset(x, np.zeros(1))
    y_c = np.zeros((steps, 1))
    log = np.zeros((steps, 64))
    sig = slice(3, 3 + len(ctrl.signal_names))
    u = np.zeros(1)
    out = np.zeros(len(plant.channel_names))
    y_row = log[0, 1:2]
    pieces = {
        "fdm.run()": plant.fdm.run,
        "plant.step (write u, fdm.run, read x)": lambda: plant.step(u),
        "controller.update_logged (compiled step + log row)": lambda: ctrl.update_logged(x, y_c, y_c, 0, log, sig),
        "plant.write_channels (11 property reads)": lambda: plant.write_channels(out, u),
        "plant.departure (4 property reads)": plant.departure,
        "y row = plant.output()": lambda: y_row.__setitem__(slice(None), plant.output()),
    }
    result = {}
    for label, fn in pieces.items():
        fn()
        costs = []
        for _ in range(REPEATS):
            t0 = time.perf_counter()
            for _ in range(steps):
                fn()
            costs.append((time.perf_counter() - t0) / steps * 1e6)
        result[label] = statistics.median(costs)
    return result


def main() -> None:
    print(f"closed-loop step cost, median of {REPEATS} runs (us/step), and one full run (s)")
    for name in SIMPLE:
        us = step_cost_us(name, SHORT_S["simple"])
        print(f"  {name:28s} {us:8.2f} us/step   full run {full_run_s(name):6.2f} s")
    dt_s = load_scenario(FLIGHT[0])[0].dt_s
    bare = bare_fdm_us(dt_s)
    print(f"  bare fdm.run() of the flying wing at dt = {dt_s:g} s: {bare:.2f} us/step")
    for name in FLIGHT:
        us = step_cost_us(name, SHORT_S["flying"])
        step_us, update_us = in_loop_split_us(name, SHORT_S["flying"])
        print(f"  {name:28s} {us:8.2f} us/step   {us / bare:5.2f} x bare   "
              f"full run {full_run_s(name):6.2f} s   (in the loop: plant.step {step_us:5.1f} us, "
              f"controller {update_us:5.1f} us)")
    print("where a flying_wing_600_augmented step goes (each piece timed alone, us):")
    for label, us in per_step_parts_us("flying_wing_600_augmented").items():
        print(f"  {label:55s} {us:6.2f}")


if __name__ == "__main__":
    main()
