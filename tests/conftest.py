"""Session-wide set-up for every test package."""

import threading
from pathlib import Path

import pytest

import ik
from ik import compiler_process

NEEDS_KERNEL = {"ik", "puppet"}  # the test packages that step a solver


@pytest.fixture(scope="session", autouse=True)
def ik_kernel_compiling():
    """Start compiling ik.kernel (one to two minutes on a fresh clone) into numba's
    cache at once, in a child process: the hw and sim tests, which never step a
    solver, run meanwhile (pyproject's testpaths puts them first). Not through
    ik.warm_up, whose thread would load the cache into this process while they
    run: that holds the GIL for tens of ms at a time, and their pty servers are
    threads of this process."""
    thread = threading.Thread(
        target=compiler_process.compile_in_child,
        args=("ik.compiled:exercise_kernel",),
        daemon=True,  # an hw-only run need not wait for it: the child ends with us
    )
    thread.start()
    return thread


@pytest.fixture(autouse=True)
def compiled_ik_kernel(request, ik_kernel_compiling):
    """Before the first ik or puppet test, wait for the compile and load it, so that
    the CLI's subprocesses load numba's cache instead of each compiling it in the
    background while its test runs against the real clock."""
    if Path(request.node.path).parent.name in NEEDS_KERNEL:
        ik_kernel_compiling.join(900)
        assert ik.kernel_ready(timeout=900)


@pytest.fixture(scope="session", autouse=True)
def no_files_left_in_the_working_directory():
    """A test that writes a default-named file (a take, a keyframe store) must do it
    in its own folder: such files in the checkout were once committed by mistake."""
    cwd = Path.cwd()
    before = set(cwd.iterdir())
    yield
    left = sorted(p.name for p in set(cwd.iterdir()) - before if not p.name.startswith("."))
    assert not left, f"tests left files in {cwd}: {', '.join(left)}"
