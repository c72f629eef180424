"""Imports run one way: between the packages as the brief lays them out, and inside
each package with no cycle (function-level imports count: they are cycles put off)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("ik", "sim", "hw", "puppet")
ALLOWED = {  # which of our packages each may import
    "ik": set(),
    "sim": set(),
    "hw": set(),
    "puppet": {"ik", "sim", "hw"},
}


def modules(package: str) -> dict[str, Path]:
    folder = ROOT / package
    out = {}
    for path in folder.rglob("*.py"):
        parts = path.relative_to(ROOT).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out[name] = path
    return out


def imports(name: str, path: Path) -> set[str]:
    """The modules `name` imports (absolute names), anywhere in its file."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
    typing_only = {  # `if TYPE_CHECKING:` blocks import nothing at run time
        id(inner)
        for node in ast.walk(tree)
        if isinstance(node, ast.If) and ast.unparse(node.test).endswith("TYPE_CHECKING")
        for inner in ast.walk(node)
    }
    for node in ast.walk(tree):
        if id(node) in typing_only:
            continue
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = package.split(".")
            if node.level:
                base = base[: len(base) - node.level + 1]
                stem = ".".join(base + ([node.module] if node.module else []))
            else:
                stem = node.module or ""
            found.add(stem)
            found.update(f"{stem}.{alias.name}" for alias in node.names)
    return found


def graph(package: str) -> dict[str, set[str]]:
    """Module -> the modules of the same package it imports (a package's own
    __init__ excluded: importing a submodule runs it first anyway)."""
    mods = modules(package)
    return {
        name: {m for m in imports(name, path) if m in mods and m != package and m != name}
        for name, path in mods.items()
    }


@pytest.mark.parametrize("package", PACKAGES)
def test_packages_import_only_what_lies_below_them(package):
    for name, path in modules(package).items():
        ours = {m.split(".")[0] for m in imports(name, path)} & set(PACKAGES)
        wrong = ours - ALLOWED[package] - {package}
        assert not wrong, f"{name} imports {sorted(wrong)}"


@pytest.mark.parametrize("package", ["ik", "sim", "hw"])
def test_no_import_cycle_inside_a_package(package):
    edges = graph(package)
    state: dict[str, int] = {}  # 1: on the path, 2: done

    def visit(node: str, path: list[str]) -> None:
        state[node] = 1
        for nxt in sorted(edges.get(node, ())):
            if state.get(nxt) == 1:
                cycle = path[path.index(nxt) :] + [nxt]
                pytest.fail(f"import cycle: {' -> '.join(cycle)}")
            if nxt not in state:
                visit(nxt, [*path, nxt])
        state[node] = 2

    for start in sorted(edges):
        if start not in state:
            visit(start, [start])
