"""The ``bench`` command line (:func:`main`); one module per group of sub-commands.

``app`` holds the parser, exit statuses and the handling of errors and signals;
``run`` (run, list), ``aircraft`` (trim, linearize), ``report`` (compare, reproduce),
``sweep``, ``view`` (view, export), ``margins``, ``ablate``, ``delay``, ``gain``, ``evaluate``
and ``search`` add their
sub-commands through ``register(subparsers)``.
"""

from bench.cli.app import console_main, main

__all__ = ["console_main", "main"]
