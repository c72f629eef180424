"""Whether ik.kernel (numba) is loaded, and starting it: the state every part of ik asks.

warm_up() runs, once per process and in a background thread, the loader that
ik.kernel_cache registers (set_loader): it loads the kernel from numba's cache,
or fills the cache first. Until READY is set, solvers step with the numpy code.
This module imports no other part of ik, so that each of them can ask it.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

READY = threading.Event()  # set once ik.kernel is compiled (or loaded from its cache)
DONE = threading.Event()  # set once that has succeeded or failed
COMPILING = threading.Event()  # set once the cache missed: a compile is under way
KERNEL: list = []  # ik.kernel, once READY is set (an import per call costs a microsecond)
_LOADER: list[Callable[[], None]] = []
_WARMING: list[threading.Thread | None] = []
_WARM_LOCK = threading.Lock()


def set_loader(load: Callable[[], None]) -> None:
    """The function warm_up's thread runs: it returns once the kernel is in KERNEL, or
    raises (the failure is then reported as a thread exception)."""
    _LOADER[:] = [load]


def warm_up() -> None:
    """Load ik.kernel in a background thread (the registered loader: from numba's
    cache, or compiled into it first on a first run).

    Until it is ready, compiled solvers step with ik.solver's numpy code, which
    gives the same commands: a first run never waits for the compile, and a later
    start (under a second to load the cache) does not either."""
    with _WARM_LOCK:
        if _WARMING:
            return
        thread = threading.Thread(target=_load, name="ik-kernel-compile", daemon=True)
        _WARMING.append(thread)
        thread.start()


def _load() -> None:
    try:
        _LOADER[0]()
        READY.set()
    finally:
        DONE.set()  # ready or not: the numpy step serves on if not


def kernel_ready(timeout: float | None = 0.0, *, or_compiling: bool = False) -> bool:
    """Whether the compiled step is ready; waits up to `timeout` s (None: until the
    compile has succeeded or failed; a failure is reported as a thread exception).
    or_compiling: wait only while the kernel may still come from numba's cache,
    and stop as soon as the cache has missed (a first run: a compile that nobody
    need wait for, as the numpy step serves meanwhile)."""
    warm_up()
    if not or_compiling:
        DONE.wait(timeout)
        return READY.is_set()
    deadline = None if timeout is None else time.monotonic() + timeout
    while not (DONE.is_set() or COMPILING.is_set()):
        left = None if deadline is None else deadline - time.monotonic()
        if left is not None and left <= 0:
            break
        DONE.wait(0.02 if left is None else min(0.02, left))
    return READY.is_set()
