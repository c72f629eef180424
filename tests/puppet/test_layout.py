"""The layout shows the architecture: imports (read with the standard library's ast,
lazy ones inside functions too, type-checking-only ones aside) run one way.

- No cycle between puppet's sub-packages (app, ui, performance, control, and the
  description and files at the top), and nothing below puppet.app imports it.
- No cycle between ik's modules.
- ik knows nothing of servos; hw nothing of IK and never imports sim.
"""

from __future__ import annotations

import ast
from graphlib import CycleError, TopologicalSorter
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent.parent
LAYERS = ("app", "ui", "performance", "control", "core")  # each imports only those after it


def _type_checking(node: ast.AST) -> bool:
    return isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test)


def imports(path: Path, package: str) -> set[str]:
    """The modules `path` imports (absolute names), lazy ones included, those under
    `if TYPE_CHECKING:` left out."""
    here = ".".join(path.relative_to(ROOT).with_suffix("").parts)
    if path.name == "__init__.py":
        here = here.removesuffix(".__init__") + ".__init__"
    parts = here.split(".")[:-1]
    found: set[str] = set()

    def visit(node: ast.AST) -> None:
        if _type_checking(node):
            return
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = parts[: len(parts) - node.level + 1] if node.level else []
            module = ".".join(base + ([node.module] if node.module else []))
            if node.module is None:
                found.update(f"{module}.{alias.name}" for alias in node.names)
            else:
                found.add(module)
                found.update(f"{module}.{alias.name}" for alias in node.names)
        for child in ast.iter_child_nodes(node):
            visit(child)

    visit(ast.parse(path.read_text(), str(path)))
    return {name for name in found if name == package or name.startswith(package + ".")}


def modules(package: str) -> dict[str, Path]:
    out = {}
    for path in sorted((ROOT / package).rglob("*.py")):
        name = ".".join(path.relative_to(ROOT).with_suffix("").parts)
        out[name.removesuffix(".__init__")] = path
    return out


def layer(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 2 and parts[1] in LAYERS else "core"


def puppet_graph() -> dict[str, set[str]]:
    graph: dict[str, set[str]] = {name: set() for name in LAYERS}
    known = modules("puppet")
    for name, path in known.items():
        if name == "puppet":  # the package's front door re-exports from every layer
            continue
        for target in imports(path, "puppet"):
            target = target if target in known else target.rsplit(".", 1)[0]
            if target in known and target != "puppet" and layer(target) != layer(name):
                graph[layer(name)].add(layer(target))
    return graph


def test_puppets_sub_packages_import_one_way():
    graph = puppet_graph()
    for source, targets in graph.items():
        below = set(LAYERS[LAYERS.index(source) + 1 :])
        assert targets <= below, f"puppet.{source} imports {sorted(targets - below)}"
    TopologicalSorter(graph).static_order()  # a cycle raises


def test_iks_modules_have_no_cycle():
    known = modules("ik")
    graph = {}
    for name, path in known.items():
        if name == "ik":
            continue
        targets = {t if t in known else t.rsplit(".", 1)[0] for t in imports(path, "ik")}
        graph[name] = {t for t in targets if t in known and t not in (name, "ik")}
    try:
        list(TopologicalSorter(graph).static_order())
    except CycleError as error:
        pytest.fail(f"ik imports in a cycle: {' -> '.join(error.args[1])}")


@pytest.mark.parametrize(
    "package, forbidden", [("ik", ("hw", "sim", "puppet")), ("hw", ("ik", "sim", "puppet"))]
)
def test_the_low_layers_know_nothing_of_those_above(package, forbidden):
    for name, path in modules(package).items():
        for other in forbidden:
            assert not imports(path, other), f"{name} imports {other}"


def test_the_graph_reader_sees_a_cycle(tmp_path):
    """The test can fail: a made-up pair that imports each other is a cycle."""
    graph = {"a": {"b"}, "b": {"a"}}
    with pytest.raises(CycleError):
        list(TopologicalSorter(graph).static_order())
