"""Session-wide set-up for every test package."""

from pathlib import Path

import pytest

import ik

NEEDS_KERNEL = {"ik", "puppet"}  # the test packages that step a solver


@pytest.fixture(scope="session", autouse=True)
def ik_kernel_compiling():
    """Start compiling ik.kernel (one to two minutes on a fresh clone) in the
    background at once: the hw and sim tests, which never step a solver, run
    meanwhile (pyproject's testpaths puts them first)."""
    ik.warm_up()


@pytest.fixture(autouse=True)
def compiled_ik_kernel(request, ik_kernel_compiling):
    """Before the first ik or puppet test, wait for the compile, so that the CLI's
    subprocesses load numba's cache instead of each compiling it in the background
    while its test runs against the real clock."""
    if Path(request.node.path).parent.name in NEEDS_KERNEL:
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
