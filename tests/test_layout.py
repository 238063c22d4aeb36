"""The package's layout follows the core's nouns (issue 27), and its imports form layers.

The import graph of ``python/dhp`` is read with :mod:`ast` (nothing is imported): every
``import dhp...`` and ``from dhp... import ...`` statement of a module, at module level
*and* inside functions and methods, is an edge from that module to the module it names
(``from dhp.a import b`` names ``dhp.a.b`` when that is a module, else ``dhp.a``). Python
runs a package's ``__init__`` before any of its modules, so importing ``dhp.a.b`` from
outside ``dhp.a`` is also an edge to ``dhp.a``. Imports under ``if TYPE_CHECKING:`` are
not edges (they never run); neither are imports of the compiled ``dhp._dhp``.

- (a) **No import circles** among dhp's modules, function-level imports included: an
  import put inside a function does not hold a circle apart here. The one kind of
  exception is :data:`LAZY`, an import done late on purpose (``dhp.plot`` and its
  matplotlib load only when a figure is drawn).
- (b) **Nothing imports upward**: a module imports neither ``dhp`` itself (the facade,
  ``dhp/__init__.py``, which imports downward only) nor the ``__init__`` of a package it
  is in (``dhp.sweep.config`` importing ``dhp.sweep``): those ``__init__`` files import
  their modules, so such an import is a circle through the package. A package's
  ``__main__`` (run as ``python -m``, after its package) is exempt.
- (c) No mechanism-named helper sits at the top of the package: ``python/dhp/_*.py``
  holds nothing but ``__init__.py`` and ``__main__.py``; shared mechanism is in
  ``dhp/_lib/``.

:data:`PENDING` lists the offences left, each with its reason; an entry that no longer
offends fails the test, so the list can only shrink.
"""

from __future__ import annotations

import ast
from collections.abc import Iterator
from pathlib import Path

import dhp

ROOT = Path(dhp.__file__).resolve().parent

#: The compiled binding: imports nothing of the Python package.
COMPILED = "dhp._dhp"

#: Late imports that are not edges: (importer, imported) -> why. Empty: none is needed
#: (``dhp.plot`` names ``SimulationResult`` only under TYPE_CHECKING, so
#: ``SimulationResult.plot``'s late import of it closes no circle). An entry must name
#: ``dhp.plot`` and still be needed.
LAZY: dict[tuple[str, str], str] = {}

#: Offences left: "circle: a -> b -> a" or "upward: a -> b" -> why it is still there.
PENDING: dict[str, str] = {}


def modules() -> dict[str, Path]:
    """Every module of the package by dotted name (a package by its own name)."""
    found = {}
    for path in sorted(ROOT.rglob("*.py")):
        parts = path.relative_to(ROOT.parent).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        found[".".join(parts)] = path
    return found


def _type_checking(node: ast.If) -> bool:
    test = node.test
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _imports(tree: ast.AST) -> Iterator[ast.Import | ast.ImportFrom]:
    """Every import statement that can run: all but those under ``if TYPE_CHECKING``."""
    for node in ast.iter_child_nodes(tree):
        if isinstance(node, ast.Import | ast.ImportFrom):
            yield node
        elif isinstance(node, ast.If) and _type_checking(node):
            yield from (n for child in node.orelse for n in _imports_of(child))
        else:
            yield from _imports(node)


def _imports_of(node: ast.AST) -> Iterator[ast.Import | ast.ImportFrom]:
    if isinstance(node, ast.Import | ast.ImportFrom):
        yield node
    else:
        yield from _imports(node)


def _package(name: str, known: dict[str, Path]) -> str:
    """The package a module is in (a package's ``__init__`` is in the package itself)."""
    if known[name].name == "__init__.py":
        return name
    return name.rpartition(".")[0]


def _raw_edges() -> dict[str, set[str]]:
    """The graph with no :data:`LAZY` exception."""
    return graph(lazy={})


def graph(lazy: dict[tuple[str, str], str] | None = None) -> dict[str, set[str]]:
    """Module -> the dhp modules it imports (see the module docs)."""
    lazy = LAZY if lazy is None else lazy
    known = modules()
    edges: dict[str, set[str]] = {name: set() for name in known}
    for name, path in known.items():
        for node in _imports(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names if a.name != COMPILED]
            elif node.module and node.level == 0:
                named = [f"{node.module}.{a.name}" for a in node.names]
                targets = [t if t in known else node.module for t in named if t != COMPILED]
            else:
                targets = []
            for target in targets:
                if target not in known or target == COMPILED:  # third-party, the binding
                    continue
                if (name, target) in lazy:
                    continue
                edges[name].add(target)
                # Python runs the __init__ of every package above `target` that `name`
                # is not already inside of.
                parts = target.split(".")
                for k in range(2, len(parts)):
                    parent = ".".join(parts[:k])
                    inside = _package(name, known) == parent or name.startswith(parent + ".")
                    if parent in known and not inside:
                        edges[name].add(parent)
    return edges


def circles(edges: dict[str, set[str]]) -> list[str]:
    """Each strongly connected set of more than one module, as ``a -> b -> ... -> a``
    (one circle through it, from its first module in name order)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:  # Tarjan
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(edges[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return sorted(f"circle: {' -> '.join(_path(c, edges))}" for c in found)


def _path(component: list[str], edges: dict[str, set[str]]) -> list[str]:
    """The shortest circle from the component's first module back to it."""
    start, inside = component[0], set(component)
    previous: dict[str, str] = {}
    frontier = [start]
    while frontier:
        nxt = []
        for v in frontier:
            for w in sorted(edges[v] & inside):
                if w == start:
                    path = [v]
                    while path[-1] != start:
                        path.append(previous[path[-1]])
                    return [*reversed(path), start]
                if w not in previous:
                    previous[w] = v
                    nxt.append(w)
        frontier = nxt
    return component


def upward(edges: dict[str, set[str]]) -> list[str]:
    """Each import of ``dhp`` itself or of a package's ``__init__`` the importer is in."""
    known = modules()
    found = []
    for name, targets in edges.items():
        if name.endswith(".__main__") or name == "dhp":
            continue
        for target in sorted(targets):
            is_package = known[target].name == "__init__.py"
            if is_package and (name == target or name.startswith(target + ".")):
                found.append(f"upward: {name} -> {target}")
    return sorted(found)


def _check(problems: list[str]) -> None:
    unexpected = [p for p in problems if p not in PENDING]
    assert not unexpected, "\n".join(unexpected)


def test_the_graph_sees_module_and_function_level_imports():
    edges = graph()
    assert "dhp.plant.summary" in edges["dhp.plant.score"]  # module level
    assert "dhp.maps" in edges["dhp.catalog"]  # inside load()
    assert "dhp.plot" in edges["dhp.plant.simulation"]  # inside SimulationResult.plot()
    assert "dhp.maps.report" not in edges["dhp.pump.unit"]  # under TYPE_CHECKING
    # importing dhp.plant.score from outside dhp.plant runs dhp.plant's __init__ too
    assert {"dhp.plant.score", "dhp.plant"} <= edges["dhp.study.compute"]


def test_the_readers_share_their_mechanism_through_lib():
    # What the pump and drive readers share (dedupe, the tolerances) is in dhp._lib:
    # neither reader imports the other.
    edges = graph()
    assert "dhp._lib.points" in edges["dhp.maps.read"] & edges["dhp.drives.read"]
    assert not any(t.startswith("dhp.maps") for t in edges["dhp.drives.read"])
    assert not any(t.startswith("dhp.drives") for t in edges["dhp.maps.read"])


def test_the_checks_can_fail():
    edges = {"dhp.a": {"dhp.b"}, "dhp.b": {"dhp.c"}, "dhp.c": {"dhp.a"}, "dhp.d": set()}
    assert circles(edges) == ["circle: dhp.a -> dhp.b -> dhp.c -> dhp.a"]
    assert circles({"dhp.a": {"dhp.b"}, "dhp.b": set()}) == []


def test_no_import_circles():
    _check(circles(graph()))


def test_nothing_imports_upward():
    _check(upward(graph()))


def test_pending_lists_only_what_still_offends():
    edges = graph()
    problems = set(circles(edges)) | set(upward(edges))
    fixed = [p for p in PENDING if p not in problems]
    assert not fixed, "fixed, remove from PENDING:\n" + "\n".join(fixed)
    for (importer, imported), why in LAZY.items():
        assert why and imported == "dhp.plot", (importer, imported)
        assert imported in _raw_edges()[importer], f"{importer} no longer imports {imported}"


def test_no_mechanism_named_helper_at_the_top():
    helpers = sorted(
        p.name for p in ROOT.glob("_*.py") if p.name not in ("__init__.py", "__main__.py")
    )
    assert not helpers, f"move these into a concept's folder or dhp/_lib/: {helpers}"
    assert (ROOT / "_lib" / "__init__.py").exists()


def test_the_concepts_are_folders():
    for package in ("pump", "cycles", "control", "plant", "sweep", "cli", "drives", "study"):
        assert (ROOT / package / "__init__.py").exists(), package
