"""ik.kernel_cache: what fill_cache's children compile, and which functions they optimize."""

import ast
from pathlib import Path

from numba.core.registry import CPUDispatcher

import ik
from ik import gjk, kernel, kernel_cache

ROOT = Path(ik.__file__).resolve().parent.parent
COMPILED = {"kernel.py", "gjk.py", "kernel_cache.py"}  # the numba code and its cache filler


def _called_from_python() -> set[str]:
    """The ik.kernel and ik.gjk functions that ik's, puppet's and bench's Python code
    reaches: as kernel.f, gjk.f, or _KERNEL[0].f (ik.compiled's handle on ik.kernel)."""
    sources = [*ROOT.glob("ik/*.py"), *ROOT.glob("puppet/**/*.py"), *ROOT.glob("bench/*.py")]
    names = set()
    for path in (p for p in sources if p.name not in COMPILED):
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if not isinstance(node, ast.Attribute):
                continue
            base = node.value
            if isinstance(base, ast.Subscript):
                base = base.value
            if isinstance(base, ast.Name) and base.id in {"kernel", "gjk", "_KERNEL"}:
                names.add(node.attr)
    compiled = {n: getattr(kernel, n, getattr(gjk, n, None)) for n in names}
    return {n for n, f in compiled.items() if isinstance(f, CPUDispatcher)}


def test_the_entry_points_are_the_compiled_functions_python_calls():
    """Only ENTRY_POINTS get numba's module-level optimization in the children: one
    called from Python and missing there would run without it."""
    assert _called_from_python() == set(kernel_cache.ENTRY_POINTS)


def test_every_part_with_a_signature_is_compiled_by_one_child():
    core, geometry = set(kernel_cache.CORE_PARTS), set(kernel_cache.GEOMETRY_PARTS)
    assert not core & geometry
    assert core | geometry == set(kernel_cache.part_signatures())
