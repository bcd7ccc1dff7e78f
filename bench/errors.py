"""The bench's errors, all in one place: what a user can get wrong, and how the bench says so.

:class:`BenchInputError` is the base of every "you gave us something wrong" error.
The CLI (:func:`bench.cli.main`) turns one into one line on stderr and exit status 2,
with no traceback; any other exception is our bug and keeps its traceback.  This
module imports nothing, so any module (plants, builders, loaders, schemas) can
raise these without import cost and without importing the module that defines
the schema they belong to.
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


class ScenarioError(BenchInputError):
    """A scenario that cannot be flown: the message names the file and the key."""


class SweepError(ScenarioError):
    """A sweep file that cannot be run: the message names the file and the key."""


class LogError(BenchInputError):
    """A path that is not a readable, finished bench run log; the message names it."""


class MissingLogError(LogError, FileNotFoundError):
    """No ``log.parquet`` where one was expected."""


class WorkerLostError(Exception):
    """A worker process (local or Dask) died before its jobs were done: killed, e.g. by the
    system when out of memory.  Not the user's input, not our bug: the CLI says it in one
    line (the message says what was kept) and exits 1."""


# The errors below are raised by code that does not know the scenario file (a plant, a reader,
# a pydantic validator); they stay plain ValueErrors, and whoever knows the file names it:
# a scenario validator reports them on their key, bench.flight.experiment turns a builder's into
# UnflyableScenarioError / UntrimmableError.
class TrimError(ValueError):
    """The aircraft cannot be trimmed at the requested flight condition."""


class JSBSimMappingError(ValueError):
    """An aircraft mapping that does not fit the model (unknown model or property)."""


class MatrixFileError(ValueError):
    """A matrix file that cannot be read (the message names the file)."""


class ComparabilityError(ValueError):
    """Logs that cannot be compared; the message names the two runs and what differs."""


class ExportError(ValueError):
    """Bad input for an export (no log in the directory, unknown format)."""
