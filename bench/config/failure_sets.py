"""Failure sets: named failure cases, each a ``failures:`` list to fly a scenario with.

The keys themselves are :mod:`bench.config.failures`; how each failure acts
on each plant is :mod:`bench.sim.failure_effects`; a run's outcome under a failure is
:mod:`bench.studies.failure_outcome`.  The shipped set for the 600-ft/s flying wing is
``scenarios/failures/failures_600.yaml``::

    from bench.flight.experiment import run_scenario
    from bench.config.failure_sets import load_failure_set
    for name, overrides in load_failure_set("failures_600"):
        outcome = run_scenario("flying_wing_600_augmented", overrides, plots=False)
"""

from __future__ import annotations

from pathlib import Path

from pydantic import Field, ValidationError

from bench.config.base import StrictModel
from bench.errors import ScenarioError
from bench.config.failures import Failure
from bench.resources import SCENARIO_DIR
from bench.config.file_kinds import wrong_kind
from bench.config.scenario import format_validation, read_mapping

__all__ = ["load_failure_set", "FAILURE_SET_DIR"]

#: Where the shipped failure sets are, under the scenario directory.
FAILURE_SET_DIR = "failures"


class _FailureSetFile(StrictModel):
    description: str = ""
    cases: dict[str, tuple[Failure, ...]] = Field(description="case name -> its failures")


def load_failure_set(path: str | Path) -> list[tuple[str, dict]]:
    """The named failure cases of a failure-set file, in file order.

    Each case is ``(name, overrides)``; ``overrides = {"failures": [...]}`` flies it:
    ``bench.flight.experiment.run_scenario(scenario, overrides)``.

    Parameters
    ----------
    path : str or Path
        A YAML file with ``cases: {name: [failure, ...]}``, or the name of a shipped one
        (``"failures_600"``: ``scenarios/failures/failures_600.yaml``).

    Raises
    ------
    bench.errors.ScenarioError
        Naming the file and the key, for a file that is missing, not a mapping, or holds
        no case, a case without a failure, an unknown type or key or a value out of range.
    """
    path = Path(path)
    shipped = SCENARIO_DIR / FAILURE_SET_DIR / f"{path}.yaml"
    if not path.exists() and path.parent == Path(".") and not path.suffix and shipped.exists():
        path = shipped
    if not path.is_file():
        names = ", ".join(sorted(f.stem for f in (SCENARIO_DIR / FAILURE_SET_DIR).glob("*.yaml")))
        what = "is a directory, not a failure-set file" if path.is_dir() else "no such failure-set file"
        raise ScenarioError(f"{path}: {what} (nor a shipped one of that name in "
                            f"{SCENARIO_DIR / FAILURE_SET_DIR}: {names or 'none'})")
    data = read_mapping(path)
    try:
        parsed = _FailureSetFile.model_validate(data)
    except ValidationError as exc:
        other = wrong_kind(data, str(path), "failure-set file")
        raise ScenarioError(other or format_validation(exc, str(path))) from None
    if not parsed.cases:
        raise ScenarioError(f"{path}: key 'cases': no failure case")
    empty = next((name for name, failures in parsed.cases.items() if not failures), None)
    if empty is not None:
        raise ScenarioError(f"{path}: key 'cases.{empty}': no failure in the case (expected a list of "
                            f"at least one failure, each with its type and start_s)")
    return [(name, {"failures": [f.model_dump() for f in failures]})
            for name, failures in parsed.cases.items()]
