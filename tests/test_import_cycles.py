"""No import circles among the bench's and the controllers' modules.

An import circle (a imports b, b imports a, perhaps through others) makes a module's
meaning depend on which one is imported first, and it is what function-level
imports are usually hiding.  The imports are read from the source with ``ast``,
function-level ones and ``importlib.import_module("literal")`` included, so a
circle is found whether or not it fails at import time.
"""

from __future__ import annotations

import ast
from pathlib import Path


ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("bench", "controllers")


def module_files(root: Path = ROOT) -> dict[str, Path]:
    """Every module of the packages, by dotted name (a package by its ``__init__``)."""
    out = {}
    for package in PACKAGES:
        for path in sorted((root / package).rglob("*.py")):
            parts = list(path.relative_to(root).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            out[".".join(parts)] = path
    return out


def _resolve(module: str, is_package: bool, level: int, name: str | None) -> str:
    """The absolute name of ``from <level dots><name> import ...`` written in ``module``."""
    if level == 0:
        return name or ""
    base = module.split(".")
    if not is_package:
        base.pop()
    base = base[:len(base) - (level - 1)]
    return ".".join(base + ([name] if name else []))


def imports_of(module: str, path: Path, known: set[str]) -> set[str]:
    """The modules of ``known`` that ``module`` imports, anywhere in its source."""
    tree = ast.parse(path.read_text(), filename=str(path))
    is_package = path.name == "__init__.py"
    found: set[str] = set()

    ancestors = {".".join(module.split(".")[:i]) for i in range(1, module.count(".") + 2)}

    def add(name: str) -> None:
        # `import a.b.c` runs a/__init__, a/b/__init__ and a/b/c: each is an edge, except the
        # packages the importing module is itself inside (they are being initialised already,
        # and their __init__ re-exporting a submodule is no circle).
        while name and name not in known:
            name = name.rpartition(".")[0]
        parts = name.split(".") if name else []
        for i in range(1, len(parts) + 1):
            prefix = ".".join(parts[:i])
            if prefix in known and prefix not in ancestors:
                found.add(prefix)

    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                add(alias.name)
        elif isinstance(node, ast.ImportFrom):
            base = _resolve(module, is_package, node.level, node.module)
            for alias in node.names:
                sub = f"{base}.{alias.name}"
                add(sub if sub in known else base)
        elif (isinstance(node, ast.Call) and node.args
              and isinstance(node.args[0], ast.Constant) and isinstance(node.args[0].value, str)
              and getattr(node.func, "attr", getattr(node.func, "id", None)) == "import_module"):
            add(node.args[0].value)
    found.discard(module)
    return found


def import_graph(root: Path = ROOT) -> dict[str, set[str]]:
    files = module_files(root)
    known = set(files)
    return {name: imports_of(name, path, known) for name, path in files.items()}


def import_cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """One circle per strongly connected component of more than one module, as a path a -> ... -> a."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    components: list[set[str]] = []

    def connect(v: str) -> None:          # Tarjan; the graph is small, recursion is fine
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                connect(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = set()
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.add(w)
                if w == v:
                    break
            if len(component) > 1:
                components.append(component)

    for v in sorted(graph):
        if v not in index:
            connect(v)
    return [_circle_in(sorted(c), graph) for c in components]


def _circle_in(component: list[str], graph: dict[str, set[str]]) -> list[str]:
    """A shortest circle through the component's first module, staying inside the component."""
    start, inside = component[0], set(component)
    paths = {start: [start]}
    frontier = [start]
    while frontier:
        nxt = []
        for v in frontier:
            for w in sorted(graph[v] & inside):
                if w == start:
                    return paths[v] + [start]
                if w not in paths:
                    paths[w] = paths[v] + [w]
                    nxt.append(w)
        frontier = nxt
    raise AssertionError(f"not a strongly connected component: {component}")


def test_the_detector_finds_a_circle_through_function_level_and_relative_imports(tmp_path):
    """The check is not vacuous: a circle hidden in a function, written relatively, is found."""
    (tmp_path / "bench").mkdir()
    (tmp_path / "controllers").mkdir()
    (tmp_path / "bench" / "__init__.py").write_text("")
    (tmp_path / "controllers" / "__init__.py").write_text("")
    (tmp_path / "bench" / "a.py").write_text("from bench.b import thing\n")
    (tmp_path / "bench" / "b.py").write_text("def f():\n    from .c import other\n")
    (tmp_path / "bench" / "c.py").write_text("import importlib\nimportlib.import_module('bench.a')\n")
    (tmp_path / "bench" / "d.py").write_text("import bench.a\n")   # on no circle
    graph = import_graph(tmp_path)
    assert graph["bench.b"] == {"bench.c"}
    assert import_cycles(graph) == [["bench.a", "bench.b", "bench.c", "bench.a"]]


def test_a_package_init_is_an_edge_from_outside_the_package_only(tmp_path):
    """`from bench.pkg.leaf import x` runs bench/pkg/__init__ too: a circle through a re-exporting
    __init__ is found (bench.user), a sibling inside the package importing another is not one."""
    pkg = tmp_path / "bench" / "pkg"
    pkg.mkdir(parents=True)
    (tmp_path / "controllers").mkdir()
    for init in (tmp_path / "bench", tmp_path / "controllers"):
        (init / "__init__.py").write_text("")
    (pkg / "__init__.py").write_text("from bench.pkg.front import y\n")
    (pkg / "front.py").write_text("from bench.pkg.leaf import x\n\ndef f():\n    from bench.user import z\n")
    (pkg / "leaf.py").write_text("x = 1\n")
    (tmp_path / "bench" / "user.py").write_text("from bench.pkg.leaf import x\n")
    graph = import_graph(tmp_path)
    assert graph["bench.pkg.front"] == {"bench.pkg.leaf", "bench.user"}
    assert graph["bench.user"] == {"bench.pkg", "bench.pkg.leaf"}
    assert import_cycles(graph) == [["bench.pkg", "bench.pkg.front", "bench.user", "bench.pkg"]]


def test_no_import_cycles_among_bench_and_controllers():
    graph = import_graph()
    assert len(graph) > 50 and any(graph.values())        # the real tree was read
    circles = import_cycles(graph)
    assert not circles, "import circles:\n" + "\n".join(" -> ".join(c) for c in circles)


if __name__ == "__main__":       # pragma: no cover - a listing for whoever breaks a circle
    for circle in import_cycles(import_graph()):
        print(" -> ".join(circle))
