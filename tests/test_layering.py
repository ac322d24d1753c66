"""The package's import graph is static and one-way (docs/architecture.md, "The parts").

Read from the source with ``ast``: every ``import`` of an ``iavoid`` module, at any
depth of a module (function-level imports count too). The layers are those of
docs/architecture.md; a module not listed there counts as a face (the top layer), so a
new module may import anything below it, and nothing below may import it until it is
given its layer here (and in docs/architecture.md).
"""

from __future__ import annotations

import ast
from pathlib import Path
from typing import Dict, List, Set

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "python" / "iavoid"

#: docs/architecture.md's Python layers, bottom up.
LAYERS: Dict[str, int] = {
    "iavoid._native": 1,
    "iavoid._cpu": 1,
    "iavoid._norm": 1,
    "iavoid._errors": 1,
    "iavoid._extras": 1,
    "iavoid.observations": 2,
    "iavoid.solvers": 2,
    "iavoid.interval": 2,
    "iavoid.sensors": 3,
    "iavoid.agents": 3,
    "iavoid.metrics": 3,
    "iavoid.presets": 3,
    "iavoid.obstacles": 3,
    "iavoid.obstacle_contacts": 3,
    "iavoid.obstacle_sensing": 3,
    "iavoid.animate": 3,
    "iavoid.scenarios": 4,
    "iavoid.simulate": 4,
    "iavoid.montecarlo": 5,
    "iavoid.montecarlo.chunk_store": 5,
    "iavoid.montecarlo.planning": 5,
    "iavoid.montecarlo.runner": 5,
    "iavoid.reproduce": 5,
    "iavoid.verdicts": 5,
    "iavoid.causes": 5,
}
FACE = 6


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


MODULES: Dict[str, Path] = {_module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}
KNOWN = set(MODULES) | {"iavoid._native"}


def _layer(module: str) -> int:
    if module == "iavoid":
        return FACE
    return LAYERS.get(module, FACE)


def _imports(module: str) -> Set[str]:
    """The iavoid modules that ``module`` imports (``from iavoid import x`` is
    ``iavoid.x`` when x is a module, else the package itself)."""
    tree = ast.parse(MODULES[module].read_text(encoding="utf-8"))
    found: Set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.split(".")[0] == "iavoid"}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            if node.module.split(".")[0] != "iavoid":
                continue
            for alias in node.names:
                sub = f"{node.module}.{alias.name}"
                found.add(sub if sub in KNOWN else node.module)
    found.discard(module)
    return found


GRAPH: Dict[str, Set[str]] = {m: _imports(m) for m in MODULES}


def test_every_layer_is_a_module() -> None:
    assert set(LAYERS) <= KNOWN, set(LAYERS) - KNOWN


@pytest.mark.parametrize("module", sorted(MODULES))
def test_imports_point_down(module: str) -> None:
    """A module imports only modules of its own layer or lower ones."""
    up = [
        t
        for t in sorted(GRAPH[module])
        if _layer(t) > _layer(module) and not module.startswith(t + ".")
    ]
    assert not up, f"{module} (layer {_layer(module)}) imports higher layers: {up}"


def _is_own(node: ast.AST) -> bool:
    if isinstance(node, ast.Import):
        return any(a.name.split(".")[0] == "iavoid" for a in node.names)
    if isinstance(node, ast.ImportFrom):
        return node.level > 0 or (node.module or "").split(".")[0] == "iavoid"
    return False


def _late_imports(tree: ast.Module) -> List[int]:
    """Lines of ``iavoid`` imports inside a function or class body (module-level
    ``if``/``try`` blocks, such as ``if TYPE_CHECKING:``, count as the module's)."""
    late: List[int] = []

    def visit(node: ast.AST, nested: bool) -> None:
        for child in ast.iter_child_nodes(node):
            if _is_own(child) and nested:
                late.append(child.lineno)
            inner = isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef))
            visit(child, nested or inner)

    visit(tree, False)
    return late


@pytest.mark.parametrize("module", sorted(MODULES))
def test_imports_are_static(module: str) -> None:
    """Every import of the package's own modules is made when the module is loaded:
    none waits inside a function, so the graph above is the whole graph."""
    late = _late_imports(ast.parse(MODULES[module].read_text(encoding="utf-8")))
    assert not late, f"{module}: iavoid imports inside a function, lines {late}"


def test_the_static_check_sees_a_late_import() -> None:
    tree = ast.parse(
        "import os\nfrom iavoid import sensors\ndef f():\n    from iavoid import solvers\n"
    )
    assert _late_imports(tree) == [4]


def test_no_module_below_the_faces_imports_the_package() -> None:
    """``import iavoid`` inside the package would run __init__ from its own imports."""
    offenders = [m for m, targets in GRAPH.items() if "iavoid" in targets and _layer(m) < FACE]
    assert not offenders


def test_no_cycles() -> None:
    state: Dict[str, int] = {}
    stack: List[str] = []

    def visit(m: str) -> None:
        state[m] = 1
        stack.append(m)
        for t in sorted(GRAPH.get(m, ())):
            if state.get(t) == 1:
                raise AssertionError("import cycle: " + " -> ".join(stack[stack.index(t) :] + [t]))
            if t not in state:
                visit(t)
        stack.pop()
        state[m] = 2

    for m in sorted(GRAPH):
        if m not in state:
            visit(m)


def test_no_dynamic_imports_of_own_modules() -> None:
    """No ``importlib.import_module("iavoid...")`` or ``__import__("iavoid...")``."""
    found = []
    for module, path in MODULES.items():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if (
                isinstance(node, ast.Call)
                and node.args
                and isinstance(node.args[0], ast.Constant)
                and isinstance(node.args[0].value, str)
                and node.args[0].value.split(".")[0] == "iavoid"
            ):
                name = ast.unparse(node.func)
                if name.endswith("import_module") or name == "__import__":
                    found.append(f"{module}: {ast.unparse(node)}")
    assert not found, found


def test_the_checks_see_the_graph() -> None:
    """The reader finds known edges (so the checks above are not vacuous)."""
    assert "iavoid._native" in GRAPH["iavoid.solvers"]
    assert "iavoid.solvers" in GRAPH["iavoid.simulate"]
    assert "iavoid.simulate" in GRAPH["iavoid.montecarlo.planning"]
    assert "iavoid.montecarlo.planning" in GRAPH["iavoid.montecarlo.runner"]
    assert "iavoid.montecarlo" in GRAPH["iavoid.reproduce"]
    assert "iavoid.plots" in GRAPH["iavoid.report"]


def test_the_harness_draws_nothing() -> None:
    """The harness writes data; the faces (report, cli, docs) draw its figures."""
    harness = [m for m in MODULES if _layer(m) == LAYERS["iavoid.reproduce"]]
    drawing = {"iavoid.plots", "iavoid.obstacle_plots", "iavoid.animate"}
    assert harness and not [m for m in harness if drawing & GRAPH[m]]


def _method_lists(tree: ast.AST, methods: Set[str]) -> List[int]:
    """Lines of tuple, list or set literals that spell out every method name."""
    return [
        node.lineno
        for node in ast.walk(tree)
        if isinstance(node, (ast.Tuple, ast.List, ast.Set))
        and node.elts
        and all(isinstance(e, ast.Constant) and isinstance(e.value, str) for e in node.elts)
        and {e.value for e in node.elts if isinstance(e, ast.Constant)} >= methods
    ]


def test_one_method_list() -> None:
    """The package names its methods through ``iavoid.solvers.METHODS`` (Rust's
    ``Method::ALL``); no module writes the whole list out again."""
    from iavoid.solvers import METHODS  # the only test here that needs the extension

    found = {
        m: lines
        for m, p in MODULES.items()
        if (lines := _method_lists(ast.parse(p.read_text(encoding="utf-8")), set(METHODS)))
    }
    assert not found, found
    spelled = ast.parse("DEFAULT = ('vo', 'rvo', 'hrvo', 'orca', 'vs', 'ia')")
    assert _method_lists(spelled, set(METHODS)) == [1]
