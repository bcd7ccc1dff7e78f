"""The bench's user-input error base: one class every "you gave us something wrong" error derives from.

The CLI (:func:`bench.cli.main`) turns a :class:`BenchInputError` into one line
on stderr and exit status 2, with no traceback; any other exception is our bug
and keeps its traceback.  This module imports nothing, so any module (plants,
builders, loaders) can raise these without import cost.
"""

from __future__ import annotations


class BenchInputError(ValueError):
    """Bad user input: a file, a key, a value or an option.  The message names what is wrong."""


class OutputDirError(BenchInputError):
    """An output directory that cannot be written or is in use by another bench process."""


class UnflyableScenarioError(BenchInputError):
    """A scenario that validated but cannot be built (untrimmable flight condition, singular design...).

    ``__cause__`` holds the exception the builder raised.
    """


class UntrimmableError(UnflyableScenarioError):
    """The scenario's flight condition (plant or controller design point) cannot be trimmed."""
