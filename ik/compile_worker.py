"""Starting ik.warmup's detached compile worker, and waiting for it: what
ik.kernel_cache asks on a cache miss (ik.warmup's docstring tells the whole
story). Apart from ik.kernel, to ask numba where its cache is, it imports no
part of ik, so that ik.kernel_cache can import it and ik.warmup build on both.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import subprocess
import sys
from pathlib import Path

LOCK_NAME = "ik-kernel-compile.lock"
LOG_NAME = "ik-kernel-compile.log"
WORKER_NICENESS = 10  # below whatever started it: a control loop may be running there
LOCKED, BUSY = "locked", "busy"  # the worker's first line to its starter
COMPILING = "compiling ik.kernel"  # the compiling worker's first line in the log


def cache_folder() -> Path:
    """The folder numba caches ik.kernel in (NUMBA_CACHE_DIR, or beside the module's
    source, or a user-wide folder when that is read-only), made if missing."""
    from . import kernel

    folder = _numba_cache_path(kernel.step)
    folder.mkdir(parents=True, exist_ok=True)
    return folder


def _numba_cache_path(dispatcher) -> Path:
    # numba keeps the path it chose on the dispatcher's cache (no public accessor);
    # where that is missing, NUMBA_CACHE_DIR or the source folder's __pycache__
    cache = getattr(dispatcher, "_cache", None)
    path = getattr(cache, "_cache_path", None)
    if path:
        return Path(path)
    return Path(os.environ.get("NUMBA_CACHE_DIR") or Path(__file__).parent / "__pycache__")


@contextlib.contextmanager
def lock(path: Path, kind: int):
    """Hold an flock of `kind` (fcntl.LOCK_SH or LOCK_EX) on `path` for the block."""
    with open(path, "a+b") as handle:
        fcntl.flock(handle, kind)
        try:
            yield handle
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def compile_detached(folder: Path | None = None) -> str | None:
    """Start a worker (module docstring) and wait until no worker holds the lock;
    None if one compiled (or was compiling), else what went wrong."""
    folder = cache_folder() if folder is None else folder
    lock_path, log = folder / LOCK_NAME, folder / LOG_NAME
    try:
        with open(log, "ab") as errors:  # shared by every worker: the one compiling owns it
            worker = subprocess.Popen(
                [sys.executable, "-m", "ik.warmup", "--worker", "--folder", str(folder)],
                stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=errors,
                start_new_session=True, env=_env(),
            )  # fmt: skip
    except OSError as error:
        return f"cannot start the compile worker: {error}"
    said = worker.stdout.readline().decode().strip()
    worker.stdout.close()
    if said not in (LOCKED, BUSY):
        worker.wait()
        return f"the compile worker stopped: {_last_line(log) or f'exit {worker.returncode}'}"
    try:
        with lock(lock_path, fcntl.LOCK_SH):  # free once the compiling worker is done
            pass
    except OSError as error:
        return f"cannot wait for the compile worker: {error}"
    if said == LOCKED and worker.wait() != 0:
        return f"the compile worker failed: {_last_line(log) or f'exit {worker.returncode}'}"
    return None


def _env() -> dict[str, str]:
    """The worker's environment: this ik first on its path."""
    env = dict(os.environ)
    root = str(Path(__file__).resolve().parent.parent)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (root, env.get("PYTHONPATH")) if p)
    return env


def _last_line(path: Path) -> str:
    try:
        lines = path.read_text(errors="replace").strip().splitlines()
    except OSError:
        return ""
    return lines[-1] if lines else ""
