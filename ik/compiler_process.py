"""A child process that compiles ik.kernel into numba's cache for this one.

numba's compile of the kernel (a minute or two on a fresh machine) is Python
that holds the GIL: run in a thread of the caller, it starves the caller's
threads of it, a control loop or a pty's server among them, for the whole
compile. Run in a child process at low priority, it takes neither the GIL nor,
on a busy machine, the caller's CPU; the caller then loads the cache the child
wrote (under a second).
"""

from __future__ import annotations

import contextlib
import importlib
import os
import subprocess
import sys
import tempfile
import threading
from collections.abc import Iterator, Sequence
from pathlib import Path

CHILD_NICENESS = 10  # below the parent's control loop, which keeps running meanwhile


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
        for child, log in started:
            child.wait()
            child.stdin.close()
            if child.returncode != 0:
                log.seek(0)
                lines = log.read().decode(errors="replace").strip().splitlines()
                errors.append(lines[-1] if lines else f"exit code {child.returncode}")
    return errors[0] if errors else None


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
