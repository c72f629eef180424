"""ik.kernel_cache: what fill_cache's children compile, and which functions they optimize."""

import ast
import threading
from pathlib import Path

import pytest
from numba.core.registry import CPUDispatcher

import ik
from ik import gjk, kernel, kernel_cache, kernel_state, style_kernel

ROOT = Path(ik.__file__).resolve().parent.parent
COMPILED = {
    "kernel.py",
    "gjk.py",
    "style_kernel.py",
    "kernel_cache.py",
}  # the numba code and its cache filler


def _called_from_python() -> set[str]:
    """The ik.kernel, ik.gjk and ik.style_kernel functions that ik's, puppet's and
    bench's Python code reaches: as kernel.f, gjk.f, style_kernel.f, or KERNEL[0].f
    (ik.compiled's handle on ik.kernel)."""
    sources = [*ROOT.glob("ik/*.py"), *ROOT.glob("puppet/**/*.py"), *ROOT.glob("bench/*.py")]
    names = set()
    for path in (p for p in sources if p.name not in COMPILED):
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if not isinstance(node, ast.Attribute):
                continue
            base = node.value
            if isinstance(base, ast.Subscript):
                base = base.value
            if isinstance(base, ast.Name) and base.id in {
                "kernel",
                "gjk",
                "style_kernel",
                "KERNEL",
            }:
                names.add(node.attr)
    modules = (kernel, gjk, style_kernel)
    compiled = {n: next((getattr(m, n) for m in modules if hasattr(m, n)), None) for n in names}
    return {n for n, f in compiled.items() if isinstance(f, CPUDispatcher)}


def test_the_entry_points_are_the_compiled_functions_python_calls():
    """Only ENTRY_POINTS get numba's module-level optimization in the children: one
    called from Python and missing there would run without it."""
    assert _called_from_python() == set(kernel_cache.ENTRY_POINTS)


def test_every_part_with_a_signature_is_compiled_by_one_child():
    core, geometry = set(kernel_cache.CORE_PARTS), set(kernel_cache.GEOMETRY_PARTS)
    assert not core & geometry
    assert core | geometry == set(kernel_cache.part_signatures())


@pytest.fixture
def fresh_start(monkeypatch):
    """kernel_state as in a process that has asked for nothing yet, with no thread to
    load or compile: the test plays that thread's part."""
    for name in ("READY", "DONE", "COMPILING"):
        monkeypatch.setattr(kernel_state, name, threading.Event())
    monkeypatch.setattr(kernel_state, "_WARMING", [None])  # warm_up starts nothing
    watchdog = threading.Timer(60.0, kernel_state.DONE.set)  # a broken wait ends, and fails
    watchdog.start()
    yield
    watchdog.cancel()


def test_a_first_run_waits_for_the_cache_not_for_the_compile(fresh_start):
    threading.Timer(0.2, kernel_state.COMPILING.set).start()  # the cache missed
    assert kernel_state.kernel_ready(None, or_compiling=True) is False
    assert kernel_state.COMPILING.is_set() and not kernel_state.DONE.is_set()


def test_a_warm_start_waits_until_the_kernel_is_loaded(fresh_start):
    def loaded():
        kernel_state.READY.set()
        kernel_state.DONE.set()

    threading.Timer(0.2, loaded).start()
    assert kernel_state.kernel_ready(None, or_compiling=True) is True


def test_without_or_compiling_the_wait_is_for_the_compile_too(fresh_start):
    threading.Timer(0.1, kernel_state.COMPILING.set).start()
    threading.Timer(0.4, lambda: (kernel_state.READY.set(), kernel_state.DONE.set())).start()
    assert kernel_state.kernel_ready(None) is True


def test_a_cache_miss_is_told_before_the_compile_starts(fresh_start, monkeypatch):
    from ik import compiler_process

    calls = []

    def exercise(strict=True):
        calls.append(strict)
        if len(calls) == 1:  # the first attempt, within cache_only
            raise compiler_process.CacheMiss("step")

    def fill():
        calls.append(("compiling told", kernel_state.COMPILING.is_set()))

    monkeypatch.setattr(kernel_cache, "exercise_kernel", exercise)
    monkeypatch.setattr(kernel_cache, "compile_detached", fill)
    kernel_state.set_loader(kernel_cache.load)
    kernel_state._load()
    assert calls == [True, ("compiling told", True), False]
    assert kernel_state.READY.is_set() and kernel_state.DONE.is_set()
