"""The folders are the architecture: no module imports a layer above its own.

The layers, lowest first (docs/architecture.md draws them).  A module may import its own
layer and the ones below; an import upward (the simulation reading the analysis, a figure
flying a scenario) is what lets a small change ripple through the whole bench.  Imports are
read from the source with ``ast`` (function-level ones included), as for the circles.
"""

from __future__ import annotations

from test_import_cycles import import_graph, module_files

#: Lowest first.  ``bench.errors`` and ``bench.resources`` (the error hierarchy and where
#: the shipped files are) are the foundation every layer may use.
LAYERS = (
    ("foundation", ("bench.errors", "bench.resources")),
    ("mathematics", ("controllers",)),
    ("configuration", ("bench.config",)),
    ("simulation", ("bench.sim",)),
    ("I/O", ("bench.io",)),
    ("analysis", ("bench.analysis",)),
    ("figures and views", ("bench.figures",)),
    ("parallel execution", ("bench.parallel",)),
    ("flying a scenario", ("bench.flight",)),
    ("studies", ("bench.studies",)),
    ("report", ("bench.report",)),
    ("command line", ("bench.cli", "bench")),
)


def layer_of(module: str) -> int:
    """The index in :data:`LAYERS` of the most specific prefix that holds ``module``."""
    best, best_len = None, -1
    for i, (_, prefixes) in enumerate(LAYERS):
        for prefix in prefixes:
            if (module == prefix or module.startswith(prefix + ".")) and len(prefix) > best_len:
                best, best_len = i, len(prefix)
    if best is None:
        raise AssertionError(f"{module} is in no layer of tests/test_layers.py:LAYERS")
    return best


def upward_imports(graph: dict[str, set[str]]) -> list[str]:
    found = []
    for module, imported in sorted(graph.items()):
        for other in sorted(imported):
            deeper = any(o.startswith(other + ".") for o in imported)   # a package on the way
            if not deeper and layer_of(other) > layer_of(module):
                found.append(f"{module} ({LAYERS[layer_of(module)][0]}) imports {other} "
                             f"({LAYERS[layer_of(other)][0]})")
    return found


def test_every_module_is_in_a_layer():
    for module in module_files():
        layer_of(module)


def test_no_module_imports_a_layer_above_its_own():
    assert upward_imports(import_graph()) == []


def test_the_check_finds_an_upward_import(tmp_path):
    """Not vacuous: a simulation module importing the analysis, inside a function, is found."""
    for package in ("bench", "bench/sim", "bench/analysis", "controllers"):
        (tmp_path / package).mkdir(parents=True, exist_ok=True)
        (tmp_path / package / "__init__.py").write_text("")
    (tmp_path / "bench" / "analysis" / "metrics.py").write_text("x = 1\n")
    (tmp_path / "bench" / "sim" / "runner.py").write_text(
        "def f():\n    from bench.analysis.metrics import x\n")
    assert upward_imports(import_graph(tmp_path)) == [
        "bench.sim.runner (simulation) imports bench.analysis.metrics (analysis)"]
