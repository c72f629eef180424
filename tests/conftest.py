"""Session-wide set-up for every test package."""

from pathlib import Path

import pytest

import ik


@pytest.fixture(scope="session", autouse=True)
def compiled_ik_kernel():
    """Compile ik.kernel once, before the first test (a minute on a fresh clone), so
    that the CLI's subprocesses load numba's cache instead of each compiling it in
    the background while its test runs against the real clock."""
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
