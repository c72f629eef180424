"""ik.warmup: a first run's compile outlives a short script, one worker at a time per
cache folder, and `python -m ik.warmup` / `puppet warmup` in the foreground. Real
processes, an empty NUMBA_CACHE_DIR, the real compile."""

from __future__ import annotations

import fcntl
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

import ik
from ik import compile_worker as warmup

ROOT = Path(ik.__file__).resolve().parent.parent
SHORT = "import ik, time; ik.warm_up(); time.sleep(3); print('done')"
READY = (
    "import ik; from ik import kernel_state; "
    "print(ik.kernel_ready(timeout=None), kernel_state.COMPILING.is_set())"
)


def python(code: str, cache: Path, timeout: float = 120) -> subprocess.CompletedProcess:
    env = os.environ | {"NUMBA_CACHE_DIR": str(cache), "PYTHONPATH": str(ROOT)}
    return subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=timeout, env=env
    )


def wait_free(cache: Path, timeout: float = 900.0) -> None:
    """Until no worker holds a compile lock under `cache`."""
    deadline = time.monotonic() + timeout
    for lock in cache.rglob(warmup.LOCK_NAME):
        with open(lock, "a+b") as handle:
            while True:
                try:
                    fcntl.flock(handle, fcntl.LOCK_SH | fcntl.LOCK_NB)
                    break
                except BlockingIOError:
                    assert time.monotonic() < deadline, "the worker never finished"
                    time.sleep(0.5)


@pytest.fixture(scope="module")
def compiled_by_short_scripts(tmp_path_factory):
    """Two 3 s scripts started together in an empty cache, gone long before the
    compile ends: (the cache, their results, how long they took)."""
    cache = tmp_path_factory.mktemp("numba-cache")
    env = os.environ | {"NUMBA_CACHE_DIR": str(cache), "PYTHONPATH": str(ROOT)}
    began = time.monotonic()
    scripts = [
        subprocess.Popen([sys.executable, "-c", SHORT], stdout=subprocess.PIPE, text=True, env=env)
        for _ in range(2)
    ]
    outputs = [script.communicate(timeout=120)[0] for script in scripts]
    took = time.monotonic() - began
    time.sleep(0.5)  # the worker's lock is taken by now
    wait_free(cache)
    return cache, [s.returncode for s in scripts], outputs, took


def test_a_short_first_run_leaves_the_compiled_kernel_behind(compiled_by_short_scripts):
    cache, codes, outputs, took = compiled_by_short_scripts
    assert codes == [0, 0] and all("done" in out for out in outputs)
    assert took < 20  # they did not wait for the compile
    later = python(READY, cache)
    assert later.stdout.split() == ["True", "False"], later.stderr  # ready, nothing compiled


def test_one_worker_compiles_for_both(compiled_by_short_scripts):
    cache = compiled_by_short_scripts[0]
    (log,) = cache.rglob(warmup.LOG_NAME)  # one cache folder, one lock, one log
    lines = log.read_text().strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(warmup.COMPILING), lines  # one, no error
    (lock,) = cache.rglob(warmup.LOCK_NAME)
    assert lock.parent == log.parent


def test_warmup_in_the_foreground_says_it_is_done_already(compiled_by_short_scripts):
    cache = compiled_by_short_scripts[0]
    env = os.environ | {"NUMBA_CACHE_DIR": str(cache), "PYTHONPATH": str(ROOT)}
    for argv in (
        [sys.executable, "-m", "ik.warmup"],
        [sys.executable, "-m", "puppet.app.cli", "warmup"],
    ):
        done = subprocess.run(argv, capture_output=True, text=True, timeout=120, env=env)
        assert done.returncode == 0, done.stderr
        assert "ik's kernel is compiled already" in done.stdout


def test_a_worker_that_cannot_lock_says_why(tmp_path):
    (tmp_path / warmup.LOCK_NAME).mkdir()  # the lock's place is taken by a folder
    error = warmup.compile_detached(tmp_path)
    assert error is not None and "compile worker" in error and "Is a directory" in error


def test_a_busy_worker_leaves_and_the_starter_waits_for_the_lock(tmp_path):
    lock = tmp_path / warmup.LOCK_NAME
    with open(lock, "a+b") as held:
        fcntl.flock(held, fcntl.LOCK_EX)  # as if another worker were compiling
        began = time.monotonic()
        import threading

        threading.Timer(1.0, lambda: fcntl.flock(held, fcntl.LOCK_UN)).start()
        assert warmup.compile_detached(tmp_path) is None
        assert time.monotonic() - began >= 0.9  # it waited for the holder
