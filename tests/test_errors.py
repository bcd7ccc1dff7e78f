"""One error hierarchy: the bench's errors are defined in bench/errors.py and found there."""

from __future__ import annotations

import ast
import sys
from pathlib import Path

import pytest

import bench.errors as errors
import bench.flight.experiment as experiment

BENCH = Path(__file__).resolve().parents[1] / "bench"

#: Exception classes that are not bench errors, and why they live where they are used.
NOT_BENCH_ERRORS = {
    "bench/sim/runner.py:_Interrupted": "control flow inside the runner (Ctrl-C), never raised to a caller",
    "bench/figures/html_view.py:ViewUnavailable": "an optional extra (bokeh) missing, not bad input",
}


def _exception_classes(path: Path):
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ClassDef):
            bases = [getattr(b, "id", getattr(b, "attr", "")) for b in node.bases]
            if any(b.endswith(("Error", "Exception")) for b in bases):
                yield node.name


def test_every_bench_error_is_defined_in_bench_errors():
    elsewhere = [f"{p.relative_to(BENCH.parent)}:{name}" for p in sorted(BENCH.rglob("*.py"))
                 if p.name != "errors.py" for name in _exception_classes(p)]
    assert set(elsewhere) <= set(NOT_BENCH_ERRORS), sorted(set(elsewhere) - set(NOT_BENCH_ERRORS))
    assert {"ScenarioError", "TrimError"} <= set(_exception_classes(BENCH / "errors.py"))


@pytest.mark.parametrize("raised, expected", [
    (errors.TrimError("trim failed at V = 900 ft/s"), errors.UntrimmableError),
    (ValueError("singular design"), errors.UnflyableScenarioError),
])
def test_a_builder_error_is_named_as_the_scenario_s_without_the_plant_module(monkeypatch, raised,
                                                                            expected):
    """A TrimError is untrimmable whichever plant raised it, the flying wing's module loaded or not."""
    monkeypatch.delitem(sys.modules, "bench.sim.plants.flying_wing", raising=False)

    def assemble(scenario):
        raise raised

    monkeypatch.setattr(experiment, "assemble", assemble)
    with pytest.raises(errors.UnflyableScenarioError) as info:
        experiment.assemble_named(object(), Path("my.yaml"))
    assert type(info.value) is expected
    assert str(info.value) == f"my.yaml: cannot be flown: {raised}"
    assert info.value.__cause__ is raised
