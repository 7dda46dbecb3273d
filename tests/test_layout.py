"""The shape of the source tree: no room too big to read, dependencies that point one way, no circles.

Read from the source with :mod:`ast` (nothing is imported), so a lazy import inside a
function counts as much as one at the top of a module: it is a dependency all the same.
An import names a module of terramech (``from .sim import results`` is terramech.sim.results;
``from .. import formulas`` is terramech.formulas; ``from .. import __version__`` is the
package ``terramech`` itself).  The parent packages that Python runs on the way to a module
are not counted: a package's ``__init__`` re-exporting its modules is not a circle.
"""

from __future__ import annotations

import ast
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"
PACKAGE = SRC / "terramech"

LINE_LIMIT = 600
# The compiled kernel is being split into a folder of its own on another branch; this
# exemption goes when that lands.
OVER_THE_LIMIT_FOR_NOW = {"terramech/sim/kernel.py"}
# The same branch removes this import (the batch driver moves next to the kernel's loop).
EDGES_BEING_REMOVED = {("terramech.sim.simulation", "terramech.sim.batch")}

# what the simulator (terramech.sim) may never import: it is built by config and read by the layers above it
ABOVE_THE_SIMULATOR = ("terramech.config", "terramech.cli", "terramech.plotting", "terramech.study",
                       "terramech.run")


def modules() -> dict[str, tuple[Path, bool]]:
    """{dotted module name: (file, is a package's __init__)} of every module under src/terramech."""
    found = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = list(path.relative_to(SRC).with_suffix("").parts)
        is_package = parts[-1] == "__init__"
        found[".".join(parts[:-1] if is_package else parts)] = (path, is_package)
    return found


def imports(known: dict) -> dict[str, set[str]]:
    """{module: the terramech modules it imports anywhere in its source}."""
    graph = {}
    for name, (path, is_package) in known.items():
        here = name.split(".") if is_package else name.split(".")[:-1]
        targets = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                targets |= {alias.name for alias in node.names}
            elif isinstance(node, ast.ImportFrom):
                base = here[:len(here) - node.level + 1] if node.level else []
                module = ".".join(base + ([node.module] if node.module else []))
                for alias in node.names:  # a submodule by name, else a name from the module
                    targets.add(f"{module}.{alias.name}" if f"{module}.{alias.name}" in known else module)
        graph[name] = {t for t in targets if t in known and t != name}
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan's algorithm, iterative)."""
    index, low, on_stack, stack, found = {}, {}, set(), [], []
    for root in graph:
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is None:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[node])
                if low[node] == index[node]:
                    component = []
                    while True:
                        member = stack.pop()
                        on_stack.discard(member)
                        component.append(member)
                        if member == node:
                            break
                    if len(component) > 1:
                        found.append(sorted(component))
            elif child not in index:
                index[child] = low[child] = len(index)
                stack.append(child)
                on_stack.add(child)
                work.append((child, iter(sorted(graph[child]))))
            elif child in on_stack:
                low[node] = min(low[node], index[child])
    return found


def test_the_graph_reader_sees_lazy_relative_and_package_imports():
    # a known piece of the tree: config's builder imports the simulator inside build(), a
    # relative import two levels up; the CLI reads the version from terramech._version lazily
    graph = imports(modules())
    assert "terramech.sim" in graph["terramech.config.builder"]
    assert "terramech.errors" in graph["terramech.config.builder"]
    assert "terramech._version" in graph["terramech.cli"]
    assert "terramech.formulas" in graph["terramech.sim.dynamics"]          # from .. import formulas as f


def test_the_cycle_finder_finds_a_circle_and_only_one():
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}, "e": set()}
    assert cycles(graph) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": set()}) == []


def test_no_source_file_is_too_long_to_read():
    long = {str(path.relative_to(SRC)): count for path in PACKAGE.rglob("*.py")
            if (count := len(path.read_text(encoding="utf-8").splitlines())) > LINE_LIMIT}
    assert set(long) <= OVER_THE_LIMIT_FOR_NOW, f"over {LINE_LIMIT} lines: {long}"


def test_the_simulator_never_reads_config_the_cli_or_the_plots():
    graph = imports(modules())
    wrong = {(name, target) for name, targets in graph.items() if name.startswith("terramech.sim")
             for target in targets if target.startswith(ABOVE_THE_SIMULATOR)}
    assert wrong == set()


def test_config_never_reads_the_cli_or_the_plots():
    graph = imports(modules())
    wrong = {(name, target) for name, targets in graph.items() if name.startswith("terramech.config")
             for target in targets if target.startswith(("terramech.cli", "terramech.plotting"))}
    assert wrong == set()


def test_no_import_circles():
    graph = imports(modules())
    for source, target in EDGES_BEING_REMOVED:
        graph[source].discard(target)
    assert cycles(graph) == []
