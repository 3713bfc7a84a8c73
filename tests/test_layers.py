"""The package's import rule, read from the code (ast), never by importing it.

Imports run one way: cli -> views -> runs -> control, plants; control and plants never
import each other; the ground modules (config, resources) import nothing of the package.
A deferred import inside a function counts: it still ties the two modules.
"""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "rcsmflc"
GROUND = {"config", "resources"}
#: what each part may import besides itself and the ground (the package root is the API face)
ALLOWED = {
    "control": set(),
    "plants": set(),
    "runs": {"control", "plants"},
    "views": {"runs", "control", "plants"},
    "gym": {"runs", "control", "plants", "views"},
    "cli": {"runs", "control", "plants", "views"},
    "__init__": {"runs", "control", "plants", "views"},
    "config": set(),
    "resources": set(),
}


def module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports_of(path: Path, modules: set[str]) -> set[str]:
    """The package's modules that ``path`` imports (relative or absolute, at any depth)."""
    me = module_name(path)
    pkg = me if path.name == "__init__.py" else me.rsplit(".", 1)[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        names = []
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = pkg.split(".")[: len(pkg.split(".")) - node.level + 1] if node.level else []
            head = ".".join(base + ([node.module] if node.module else []))
            names = [head] + [f"{head}.{a.name}" for a in node.names]
        for n in names:
            while n and n not in modules:
                n = n.rsplit(".", 1)[0] if "." in n else ""
            if n and n != me:
                out.add(n)
    return out


def graph() -> dict[str, set[str]]:
    files = sorted(PACKAGE.rglob("*.py"))
    modules = {module_name(p) for p in files}
    return {module_name(p): imports_of(p, modules) for p in files}


def part(module: str) -> str:
    """The part a module belongs to: its sub-package, or the top-level module's own name."""
    parts = module.split(".")
    return "__init__" if len(parts) == 1 else parts[1]


def test_no_import_circle():
    """No module of the package reaches itself through its imports."""
    g = graph()
    state: dict[str, int] = {}
    circle: list[str] = []

    def visit(m: str, path: list[str]) -> bool:
        state[m] = 1
        for d in sorted(g[m]):
            if state.get(d) == 1:
                circle.extend(path[path.index(d):] + [m, d] if d in path else [m, d])
                return True
            if d not in state and visit(d, path + [m]):
                return True
        state[m] = 2
        return False

    for m in sorted(g):
        if m not in state and visit(m, []):
            break
    assert not circle, " -> ".join(circle)


def test_each_part_imports_only_what_it_may():
    """control and plants import nothing of each other nor above; runs no views; views no
    cli; the ground modules nothing of the package (the table in docs/design.md)."""
    bad = []
    for m, deps in graph().items():
        for d in deps:
            if d == "rcsmflc" and part(m) != "__init__":
                bad.append(f"{m} -> {d} (the package's face is for users, not its modules)")
            elif d != "rcsmflc" and part(d) not in ALLOWED[part(m)] | GROUND | {part(m)}:
                bad.append(f"{m} -> {d}")
    assert not bad, "\n".join(sorted(bad))


def test_the_laws_know_no_physics_and_no_viewer():
    """No module of control/ imports MuJoCo, dm_control, Rerun, yourdfpy or matplotlib: a law
    computes u from numbers, whatever the plant or the viewer."""
    heavy = ("mujoco", "dm_control", "rerun", "yourdfpy", "matplotlib")
    found = []
    for path in sorted((PACKAGE / "control").rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import) else
                     [node.module or ""] if isinstance(node, ast.ImportFrom) and not node.level
                     else [])
            found += [f"{path.name}: {n}" for n in names if n.split(".")[0] in heavy]
    assert not found, found
