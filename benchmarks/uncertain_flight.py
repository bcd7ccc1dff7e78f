"""Flight time of the 100-s ``flying_wing_600_augmented`` case with each uncertainty, compiled
loop against the general (Python) loop.

Run: ``python benchmarks/uncertain_flight.py [--repeats N]`` (prints seconds of flight, the
loop only: the plant is built and trimmed before the clock starts; best of N repeats,
after one warm-up flight that compiles).  CPU seconds of this process are printed beside
wall seconds: on a machine shared with other work they are the steadier measure.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from bench.flight.build import assemble  # noqa: E402
from bench.sim.runner import _fly_python, _loop_for, run_closed_loop  # noqa: E402
from bench.config.scenario import load_scenario  # noqa: E402

SCENARIO = "flying_wing_600_augmented"
CASES = {
    "nominal": {},
    "delay 0.01 s": {"uncertainty.transport_delay_s": 0.01},
    "sensor noise": {"uncertainty.sensor.noise_std": [0.0009, 0.0017], "uncertainty.sensor.seed": 1},
    "turbulence severity 3": {"uncertainty.turbulence.severity": 3, "uncertainty.turbulence.seed": 1},
}
# Everything at once, with a 5-ms delay: with 10 ms, noise and turbulence the augmented wing
# departs at 52 s (|q| > 60 deg/s), and a shorter flight is no measure of the loop's cost.
CASES["all together"] = {**CASES["sensor noise"], **CASES["turbulence severity 3"],
                         "uncertainty.transport_delay_s": 0.005, "uncertainty.sensor.bias": [0.001, 0.0],
                         "uncertainty.gust.magnitude_fps": 20.0, "uncertainty.gust.start_s": 30.0}


def flight_time_s(overrides: dict, compiled: bool, repeats: int) -> tuple[float, float, bool, float]:
    """Best wall and CPU time of the loop over ``repeats`` flights, s, whether a compiled
    loop flew, and the seconds flown (shorter than 100 for a departure)."""
    scenario, _ = load_scenario(SCENARIO, {"duration_s": 100.0, **overrides})
    parts = assemble(scenario)
    n = int(round(scenario.duration_s / scenario.dt_s)) + 1
    fast = compiled and _loop_for(parts.plant, parts.controller, n) is not _fly_python
    wall = cpu = float("inf")
    for i in range(repeats + 1):
        result = run_closed_loop(parts.plant, parts.controller, parts.command, scenario.duration_s,
                                 compiled=compiled)
        if i:                                          # the first flight compiles (or loads the cache)
            wall, cpu = min(wall, result.wall_time_s), min(cpu, result.cpu_time_s)
    return wall, cpu, fast, float(result.data[-1, 0])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    print(f"{SCENARIO}, 100 s flight, best of {args.repeats} (s)")
    print(f"  {'':24s} {'---- wall ----':>19s}  {'---- CPU -----':>19s}")
    print(f"  {'case':24s} {'compiled':>9s} {'python':>9s}  {'compiled':>9s} {'python':>9s} {'ratio':>7s}"
          f" {'flown s':>8s}")
    for name, overrides in CASES.items():
        fast, fast_cpu, was_fast, flown = flight_time_s(overrides, True, args.repeats)
        slow, slow_cpu, _, _ = flight_time_s(overrides, False, args.repeats)
        note = "" if was_fast else "  (no compiled loop: general loop)"
        print(f"  {name:24s} {fast:9.3f} {slow:9.3f}  {fast_cpu:9.3f} {slow_cpu:9.3f} "
              f"{slow_cpu / fast_cpu:7.2f}x {flown:8.1f}{note}", flush=True)


if __name__ == "__main__":
    main()
