"""Configuration: what a scenario file may say and what it means.

The scenario schema (:mod:`~bench.config.scenario`, one pydantic model per section on
:class:`~bench.config.base.StrictModel`), the plant, uncertainty, failure and command
sections, controller matrices and YAML reading with line numbers.  Imports only
:mod:`bench.errors`, :mod:`bench.resources` and :mod:`controllers` (a law's section builds
its law).
"""
