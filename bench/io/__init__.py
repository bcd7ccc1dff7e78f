"""I/O: logs, atomic files, output directories and the provenance of a run.

The Parquet log with units in its column names (:mod:`~bench.io.log`), files written whole
or not at all (:mod:`~bench.io.atomic_files`), output directories published complete and
locked (:mod:`~bench.io.outdir`), and exports.
"""
