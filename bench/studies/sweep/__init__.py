"""Sweeps: many full scenario runs over a grid, a list or random samples of keys.

A sweep file (YAML, validated like a scenario) names a base scenario, or a set
of variants such as ``{baseline: ..., augmented: ...}``, fixed overrides, and
the keys to vary::

    description: simple example over the NN gains
    base: {baseline: simple_baseline, augmented: simple_augmented}
    set: {duration_s: 10}
    grid: {nn.gamma1: [10, 100, 1000], nn.k_z: [1, 10]}
    map: {x: nn.gamma1, y: nn.k_z, metric: rms_tracking_error}

Exactly one of ``grid`` (every combination), ``cases`` (a list of mappings)
or ``random`` (``samples``, ``seed``, ``ranges``, optional ``log``,
``integer`` and ``step`` keys) says which cases to fly.  Every case is flown once per
variant.

A case whose flight condition cannot be trimmed is an outcome of the sweep,
recorded with status ``no_trim`` (like ``departed``), not a failure.

Each finished case is written as ``DIR/cases/<key>.json`` (temp file +
``os.replace``), where the key is a hash of the scenario and every override, so
a sweep started again skips what it finished.  The table ``DIR/results.parquet``
(and ``.csv``) is assembled from those files, one row per case and variant, in
the sweep file's order.  Cases are made one at a time and handed to the workers as they
are free, and records are not kept once written: memory does not grow with the number of
cases (docs/sweeps.md).  A sweep file with ``monte_carlo: true`` has ``bench sweep`` write
its statistics (:mod:`~bench.studies.sweep.monte_carlo`) beside the table.  Cases run serially in-process (``workers=1``), in
local worker processes, or on a dask.distributed cluster.  One process at a
time may write a sweep directory (:class:`bench.io.outdir.DirLock`; a second is
refused); temporaries left by a killed sweep are removed by the next.

One module per job: :mod:`~bench.studies.sweep.schema` (sweep files), :mod:`~bench.studies.sweep.cases`
(expansion, keys, one case, the case store), :mod:`~bench.studies.sweep.executors` (serial, local
processes, Dask), :mod:`~bench.studies.sweep.run` (a whole sweep), :mod:`~bench.figures.sweep_plots`
(the map; the only one that imports plotting code) and :mod:`~bench.studies.sweep.monte_carlo`
(statistics of a Monte Carlo sweep's table).
"""

from bench.studies.sweep.cases import (CaseSpec, LoadedSweep, case_key, case_path, expand_cases, iter_cases,
                               load_sweep, parameter_points)
from bench.studies.sweep.run import SweepResult, comparable, run_sweep
from bench.studies.sweep.schema import MAX_CASES, SWEEP_DIR, SweepFile

__all__ = ["CaseSpec", "LoadedSweep", "MAX_CASES", "SWEEP_DIR", "SweepFile", "SweepResult",
           "case_key", "case_path", "comparable", "expand_cases", "iter_cases", "load_sweep", "parameter_points",
           "run_sweep"]
