"""Filling numba's cache with ik.kernel so that it outlives the process that asked.

    python -m ik.warmup        # (or `puppet warmup`) compile now, with a progress line

A first `import ik` that finds the cache empty (ik.kernel_cache.load) starts a
*worker*: `python -m ik.warmup --worker`, detached from its starter (a session
of its own, no terminal, at low priority). It compiles the kernel in
ik.kernel_cache's child processes and exits; the starter steps with the numpy
code meanwhile and loads the cache once the worker is done. A script that ends
first leaves the worker running, so the next run finds the kernel compiled.

One worker at a time per cache folder: it holds an exclusive lock on LOCK_NAME
there for as long as it compiles; a second that cannot take it says "busy" and
leaves. A starter waits for the lock to be free (a shared lock), whichever
worker holds it, then loads what is there. A worker that fails leaves its last
line in LOG_NAME beside the lock, and the starter reports it and compiles in
its own process instead (as ik.kernel_cache does when its children fail).
"""

from __future__ import annotations

import argparse
import contextlib
import fcntl
import os
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path

from .compile_worker import BUSY, COMPILING, LOCK_NAME, LOCKED, WORKER_NICENESS, cache_folder, lock


def _worker(folder: Path) -> int:
    """The detached worker's body: the lock, then the compile (module docstring)."""
    with open(folder / LOCK_NAME, "a+b") as handle:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            print(BUSY, flush=True)
            return 0
        print(LOCKED, flush=True)
        _let_go_of_stdout()
        with contextlib.suppress(OSError):
            os.ftruncate(2, 0)  # the log is this worker's now: a fresh one
        print(f"{COMPILING} (pid {os.getpid()})", file=sys.stderr, flush=True)
        with contextlib.suppress(OSError):
            os.nice(WORKER_NICENESS)
        from . import kernel_cache

        error = kernel_cache.fill_cache()
        if error is not None:
            print(error, file=sys.stderr, flush=True)
            return 1
        kernel_cache.exercise_kernel(strict=False)  # what the children left out, if any
        return 0


def _let_go_of_stdout() -> None:
    """The starter reads one line; after it, stdout goes nowhere (the starter may end)."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    os.close(devnull)


def compile_now(say: Callable[[str], None] = print) -> float:
    """Compile in the foreground (waiting for a worker that is at it first), saying
    how it goes; the seconds it took. RuntimeError if the compile fails."""
    from . import compiler_process, kernel_cache

    began = time.monotonic()
    folder = cache_folder()
    try:
        with compiler_process.cache_only():
            kernel_cache.exercise_kernel()
        say(f"ik's kernel is compiled already ({folder})")
        return time.monotonic() - began
    except compiler_process.CacheMiss:
        pass
    with _ticking(say, began), lock(folder / LOCK_NAME, fcntl.LOCK_EX):
        error = kernel_cache.fill_cache()
    if error is not None:
        raise RuntimeError(f"compiling ik's kernel failed: {error}")
    kernel_cache.exercise_kernel(strict=False)
    took = time.monotonic() - began
    say(f"ik's kernel compiled in {took:.0f} s into {folder}")
    return took


@contextlib.contextmanager
def _ticking(say: Callable[[str], None], began: float):
    """A progress line while the block runs: rewritten in place on a terminal, else
    one line every 10 s."""
    done = threading.Event()
    terminal = sys.stdout.isatty() and say is print

    def tick() -> None:
        every = 0.5 if terminal else 10.0
        while not done.wait(every):
            text = f"compiling ik's kernel (numba, two processes): {time.monotonic() - began:.0f} s"
            if terminal:
                print(f"\r{text}", end="", flush=True)
            else:
                say(text)

    thread = threading.Thread(target=tick, daemon=True)
    thread.start()
    try:
        yield
    finally:
        done.set()
        thread.join()
        if terminal:
            print("\r\033[K", end="", flush=True)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m ik.warmup", description="Compile ik's kernel into numba's cache now."
    )
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--folder", type=Path, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.worker:
        return _worker(args.folder or cache_folder())
    try:
        compile_now()
    except RuntimeError as error:
        print(error, file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
