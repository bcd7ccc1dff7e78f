"""The test bench: scenarios, plants, the closed-loop runner, logs, metrics, plots, CLI.

Library entry points::

    from bench import run_scenario, load_log

They are imported on first use, so that ``import bench.config.scenario`` (and the CLI's
start) does not pay for JSBSim, numba and pandas.
"""

from __future__ import annotations

from importlib import import_module

DIST_NAME = "nn-augmentation-bench"
_LAZY = {"run_scenario": "bench.flight.experiment", "load_log": "bench.io.log"}
__all__ = ["run_scenario", "load_log", "__version__"]


def __getattr__(name: str):
    if name == "__version__":
        from importlib.metadata import PackageNotFoundError, version
        try:
            return version(DIST_NAME)
        except PackageNotFoundError:  # a source tree that was never installed
            return "0+unknown"
    if name in _LAZY:
        return getattr(import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'bench' has no attribute {name!r}")
