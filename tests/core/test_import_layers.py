"""No import cycle among ``mvp_tasks`` modules, type-checking imports included.

The graph is read from the source (``ast``), not from ``sys.modules``: an import under
``if TYPE_CHECKING:`` or inside a function is an edge as much as one at the top of a module,
so a cycle that only a type checker or a late call would run into still fails here.
"""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE_ROOT = Path(__file__).resolve().parents[2] / "mvp_tasks"


def module_name(path: Path, root: Path = PACKAGE_ROOT) -> str:
    """``mvp_tasks.a.b`` for ``root/a/b.py`` (a package for ``__init__.py``)."""
    parts = (root.name, *path.relative_to(root).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports_of(path: Path, modules: set[str], root: Path = PACKAGE_ROOT) -> set[str]:
    """The ``modules`` that ``path`` imports anywhere in its body (absolute or relative)."""
    name = module_name(path, root)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*anchor, *([base] if base else [])])
            # ``from pkg import sub`` imports the submodule when there is one
            found.update(f"{base}.{a.name}" if f"{base}.{a.name}" in modules else base for a in node.names)
    return {m for m in found if m in modules and m != name}


def import_graph(root: Path = PACKAGE_ROOT) -> dict[str, set[str]]:
    paths = sorted(root.rglob("*.py"))
    modules = {module_name(p, root) for p in paths}
    return {module_name(p, root): imports_of(p, modules, root) for p in paths}


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import cycle as a closed path [a, b, ..., a], or None (depth-first, three colours)."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return stack[stack.index(nxt):] + [nxt]
            if nxt not in state and (cycle := visit(nxt)):
                return cycle
        stack.pop()
        state[node] = 2
        return None

    for start in sorted(graph):
        if start not in state and (cycle := visit(start)):
            return cycle
    return None


def test_the_package_has_no_import_cycle():
    cycle = find_cycle(import_graph())
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_the_cycle_finder_sees_a_type_checking_cycle(tmp_path):
    pkg = tmp_path / "mvp_tasks"
    (pkg / "arm").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "arm" / "__init__.py").write_text("")
    (pkg / "interfaces.py").write_text("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n"
                                       "    from mvp_tasks.arm.clearance import Choice\n")
    (pkg / "arm" / "clearance.py").write_text("from ..interfaces import Grasp\n")
    graph = import_graph(pkg)
    assert graph["mvp_tasks.arm.clearance"] == {"mvp_tasks.interfaces"}
    assert find_cycle(graph) == ["mvp_tasks.arm.clearance", "mvp_tasks.interfaces", "mvp_tasks.arm.clearance"]
    (pkg / "interfaces.py").write_text("import numpy\n")
    assert find_cycle(import_graph(pkg)) is None
