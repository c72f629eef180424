"""A child process that compiles ik.kernel into numba's cache for this one.

numba's compile of the kernel (a minute or two on a fresh machine) is Python
that holds the GIL: run in a thread of the caller, it starves the caller's
threads of it, a control loop or a pty's server among them, for the whole
compile. Run in a child process at low priority, it takes neither the GIL nor,
on a busy machine, the caller's CPU; the caller then loads the cache the child
wrote (under a second).

Children started together (compile_in_children) can tell each other when a
part is in the cache (announce, wait_for), so that one compiles a function
that calls what the other compiles only once that is there to load.
"""

from __future__ import annotations

import contextlib
import importlib
import os
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Collection, Iterator, Sequence
from pathlib import Path

CHILD_NICENESS = 10  # below the parent's control loop, which keeps running meanwhile
SIGNALS = "IK_COMPILE_SIGNALS"  # environment: the folder where siblings' announcements go
_ENDED = "(a sibling ended)"  # written there by the parent: no more announcements may come


class CacheMiss(Exception):
    """numba was about to compile, within `cache_only`: what was asked for is not
    in its cache."""


@contextlib.contextmanager
def cache_only() -> Iterator[None]:
    """Within, the calling thread's first numba compile raises CacheMiss instead:
    numba announces a compile only once its cache has missed. Other threads'
    compiles go on as before."""
    from numba.core import event  # here: compile_in_child's caller need not import numba

    class MissListener(event.Listener):
        def on_start(self, started: event.Event) -> None:
            if threading.get_ident() == thread:
                raise CacheMiss(started.data["dispatcher"].py_func.__qualname__)

        def on_end(self, ended: event.Event) -> None:
            pass

    thread, listener = threading.get_ident(), MissListener()
    event.register("numba:compile", listener)
    try:
        yield
    finally:
        event.unregister("numba:compile", listener)


def compile_in_child(target: str) -> str | None:
    """Run `target` ("module:function", which compiles what it calls) in a child
    Python at niceness CHILD_NICENESS, and wait for it. Returns None, or what
    went wrong (the child's last line of error output). The child exits when
    this process does, whichever way: it watches its stdin for the end."""
    return compile_in_children([target])


def compile_in_children(targets: Sequence[str]) -> str | None:
    """compile_in_child for several targets at once, one child each (numba compiles
    on one core a process); None once all succeeded, else the first error."""
    if not sys.executable:
        return "no Python executable to run"
    root = str(Path(__file__).resolve().parent.parent)  # where `import ik` finds this ik
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (root, env.get("PYTHONPATH")) if p)
    started, errors = [], []
    with contextlib.ExitStack() as logs:
        env[SIGNALS] = logs.enter_context(tempfile.TemporaryDirectory(prefix="ik-compile-"))
        for target in targets:
            log = logs.enter_context(tempfile.TemporaryFile())  # not a pipe: never blocks
            code = f"import ik.compiler_process as p; p.serve({target!r})"
            try:
                child = subprocess.Popen(
                    [sys.executable, "-c", code],
                    stdin=subprocess.PIPE,  # left open: its end is this process's end
                    stdout=subprocess.DEVNULL,
                    stderr=log,
                    env=env,
                )
            except OSError as e:
                errors.append(f"cannot start {sys.executable}: {e}")
                break
            started.append((child, log))
        for child, log in _as_they_end(started, Path(env[SIGNALS], _ENDED)):
            child.stdin.close()
            if child.returncode != 0:
                log.seek(0)
                lines = log.read().decode(errors="replace").strip().splitlines()
                errors.append(lines[-1] if lines else f"exit code {child.returncode}")
    return errors[0] if errors else None


def _as_they_end(started: list, ended: Path) -> Iterator:
    """Each (child, log) of `started` as its child exits; at the first exit, `ended`
    is written, which ends every sibling's wait_for."""
    running = list(started)
    while running:
        for item in [item for item in running if item[0].poll() is not None]:
            running.remove(item)
            ended.touch()
            yield item
        time.sleep(0.02)


def announce(name: str) -> None:
    """Tell this child's siblings (compile_in_children's) that `name` is in the cache."""
    folder = os.environ.get(SIGNALS)
    if folder:
        Path(folder, name).touch()


def wait_for(name: str, timeout: float = 900.0) -> bool:
    """Wait until a sibling announces `name` (True), or one has ended (False: if it
    had not announced it by then, it never will, and the caller compiles `name`
    itself); TimeoutError after `timeout` s. False at once outside
    compile_in_children's children."""
    folder = os.environ.get(SIGNALS)
    deadline = time.monotonic() + timeout
    while folder:
        if Path(folder, name).exists():
            return True
        if Path(folder, _ENDED).exists():
            return False
        if time.monotonic() > deadline:
            raise TimeoutError(f"no sibling announced {name!r} in {timeout:g} s")
        time.sleep(0.02)
    return False


@contextlib.contextmanager
def optimizing_only(entry_points: Collection[str]) -> Iterator[None]:
    """Within, numba runs its module-level optimization (inlining, then O3 over the
    whole library) only on the libraries of the functions named in
    `entry_points` (by __qualname__): those called from Python.

    numba finalizes a function's library by linking in the libraries of all it
    calls and optimizing the whole. Down a call tree seven deep, a leaf is
    optimized seven times, and every time but the last in a library that is
    only ever linked into another, to be optimized there again. Skipped, such
    a library keeps its functions as numba's function passes left them, and
    an entry point's own optimization inlines and optimizes them as a whole,
    as before. Another function, called from Python, runs without that
    optimization across its calls (correct, slower). A private numba API (as
    of numba 0.68): where it is missing, compiles go on as before."""
    from numba.core import codegen

    library = getattr(codegen, "CPUCodeLibrary", None)
    optimize = getattr(library, "_optimize_final_module", None)
    if optimize is None:
        yield
        return

    def optimize_entry_points(self) -> None:
        if self.name in entry_points:
            optimize(self)

    library._optimize_final_module = optimize_entry_points
    try:
        yield
    finally:
        library._optimize_final_module = optimize


def serve(target: str) -> None:
    """The child's body: run `target`, unless the parent goes first."""
    threading.Thread(target=_exit_with_parent, daemon=True).start()
    with contextlib.suppress(OSError, AttributeError):
        os.nice(CHILD_NICENESS)
    module, function = target.split(":")
    getattr(importlib.import_module(module), function)()


def _exit_with_parent() -> None:
    # os.read, not sys.stdin: a daemon thread blocked in a buffered read makes
    # the interpreter's exit abort ("could not acquire lock for <stdin>").
    while os.read(0, 4096):
        pass
    os._exit(3)  # the parent's end of the pipe closed: it is gone
