"""The test bench: scenarios, plants, the closed-loop runner, logs, metrics, plots, CLI.

Library entry points::

    from bench import run_scenario, load_log
"""

from bench.experiment import run_scenario
from bench.log import load_log

__all__ = ["run_scenario", "load_log"]
