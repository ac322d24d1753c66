"""The Rust crate's module graph is one-way (docs/architecture.md, "The parts", Rust).

Read from the source as text: every ``crate::<module>`` path in
``crates/avoid/src`` outside comments and ``#[cfg(test)]`` modules, at the level of the
crate's top-level modules (``vo/`` and ``vo.rs`` alike). A module may name modules of
its own layer or lower ones, and the modules of one layer never name each other in a
loop.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Dict, List, Set

import pytest

SRC = Path(__file__).resolve().parent.parent / "crates" / "avoid" / "src"

#: docs/architecture.md's Rust parts, bottom up.
LAYERS: Dict[str, int] = {
    "error": 1,
    "agent": 1,
    "params": 1,
    "units": 1,
    "interrupt": 1,
    "orca": 2,
    "ia": 2,
    "vs": 2,
    "vo": 2,
    "obstacle_features": 2,
    "neighbors": 2,
    "method": 3,
    "batch": 4,
    "python": 5,
}

_PATH = re.compile(r"\bcrate::([a-z_0-9]+)")
_GROUP = re.compile(r"\bcrate::\{([^}]*)\}")
_TESTS = re.compile(r"^#\[cfg\(test\)\]\s*\n\s*mod\s+\w+\s*\{", re.MULTILINE)


def _code(text: str) -> str:
    """``text`` without comments and without a trailing ``#[cfg(test)] mod``."""
    found = _TESTS.search(text)
    if found:
        text = text[: found.start()]
    return re.sub(r"//[^\n]*", "", text)


def _graph() -> Dict[str, Set[str]]:
    graph: Dict[str, Set[str]] = {}
    for path in sorted(SRC.rglob("*.rs")):
        top = path.relative_to(SRC).parts[0].removesuffix(".rs")
        if top == "lib":
            continue
        code = _code(path.read_text(encoding="utf-8"))
        named = set(_PATH.findall(code))
        for group in _GROUP.findall(code):
            named |= {part.strip().split("::")[0] for part in group.split(",") if part.strip()}
        graph.setdefault(top, set()).update(named - {top})
    return graph


GRAPH = _graph()


def test_every_module_has_a_layer() -> None:
    assert set(GRAPH) == set(LAYERS), set(GRAPH) ^ set(LAYERS)


@pytest.mark.parametrize("module", sorted(LAYERS))
def test_modules_name_only_their_layer_or_lower(module: str) -> None:
    up = sorted(t for t in GRAPH.get(module, set()) if LAYERS.get(t, 0) > LAYERS[module])
    assert not up, f"crate::{module} (layer {LAYERS[module]}) names higher layers: {up}"


def _cycles(graph: Dict[str, Set[str]]) -> List[List[str]]:
    """Every loop of ``graph`` as the path that closes it (depth-first)."""
    loops: List[List[str]] = []
    state: Dict[str, int] = {}

    def visit(node: str, path: List[str]) -> None:
        state[node] = 1
        for nxt in sorted(graph.get(node, set())):
            if state.get(nxt) == 1:
                loops.append(path[path.index(nxt) :] + [node, nxt])
            elif nxt not in state:
                visit(nxt, path + [node])
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            visit(node, [])
    return loops


def test_no_module_cycles() -> None:
    assert _cycles(GRAPH) == []


def test_the_cycle_finder_finds_a_cycle() -> None:
    """The check above can fail: the obstacle-horizon loop that e00a6fb made."""
    graph = {k: set(v) for k, v in GRAPH.items()}
    graph["obstacle_features"].add("vo")
    assert any({"vo", "obstacle_features"} <= set(c) for c in _cycles(graph))


_PY_IMPORT = re.compile(r"\bimport(?:_bound)?\(\s*(?:py\s*,\s*)?\"([^\"]+)\"")


def _python_imports() -> Dict[str, Set[str]]:
    """The Python modules each binding file imports (``py.import("x")`` and the
    like), outside comments."""
    found: Dict[str, Set[str]] = {}
    for path in sorted((SRC / "python").glob("*.rs")):
        names = set(_PY_IMPORT.findall(_code(path.read_text(encoding="utf-8"))))
        if names:
            found[path.name] = names
    return found


def test_the_binding_imports_nothing_of_the_python_package() -> None:
    """The binding takes arrays and scalars; the only Python module it imports is
    numpy (docs/architecture.md, the binding points one way)."""
    imports = _python_imports()
    assert imports == {"arrays.rs": {"numpy"}}, imports


def test_the_binding_import_reader_finds_imports() -> None:
    code = 'let m = py.import("iavoid.observations")?; PyModule::import(py, "numpy")?;'
    assert set(_PY_IMPORT.findall(code)) == {"iavoid.observations", "numpy"}
