"""Session-wide set-up for every test package."""

import pytest

import ik


@pytest.fixture(scope="session", autouse=True)
def compiled_ik_kernel():
    """Compile ik.kernel once, before the first test (a minute on a fresh clone), so
    that the CLI's subprocesses load numba's cache instead of each compiling it in
    the background while its test runs against the real clock."""
    assert ik.kernel_ready(timeout=900)
