"""Session-wide set-up for every test package."""

import os
import threading
from pathlib import Path

import pytest

import ik
import ik.kernel_cache

NEEDS_KERNEL = {"ik", "puppet"}  # the test packages that step a solver


@pytest.fixture(scope="session", autouse=True)
def ik_kernel_compiling():
    """Start compiling ik.kernel (about a minute on a fresh clone) into numba's cache
    at once, in child processes (ik.kernel_cache.fill_cache): the hw and sim tests,
    which never step a solver, run meanwhile (pyproject's testpaths puts them
    first). Not through ik.warm_up, whose thread would load the cache into this
    process while they run: that holds the GIL for tens of ms at a time, and
    their pty servers are threads of this process."""
    outcome: list[str | None] = []
    thread = threading.Thread(
        target=lambda: outcome.append(ik.kernel_cache.fill_cache()),
        daemon=True,  # an hw-only run need not wait for it: the children end with us
    )
    thread.start()
    return thread, outcome


@pytest.fixture(autouse=True)
def compiled_ik_kernel(request, ik_kernel_compiling):
    """Before the first ik or puppet test, wait for the compile and load it, so that
    the CLI's subprocesses load numba's cache instead of each compiling it in the
    background while its test runs against the real clock. On a fresh clone this
    is where a part signature that kernel.step no longer uses shows (fill_cache
    then names it)."""
    if Path(request.node.path).parent.name in NEEDS_KERNEL:
        thread, outcome = ik_kernel_compiling
        thread.join(900)
        assert outcome == [None], f"ik.kernel_cache.fill_cache: {outcome}"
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


@pytest.fixture(scope="session", autouse=True)
def user_data_in_a_temporary_folder(tmp_path_factory):
    """The user's data folder (puppet.files.user_folder, where a bundled puppet's own
    keyframes go) in a temporary folder, for this process and the CLI's children
    (platformdirs reads XDG_DATA_HOME): no test writes into the real one."""
    folder = tmp_path_factory.mktemp("user-data")
    before = os.environ.get("XDG_DATA_HOME")
    os.environ["XDG_DATA_HOME"] = str(folder)
    yield folder
    if before is None:
        os.environ.pop("XDG_DATA_HOME", None)
    else:
        os.environ["XDG_DATA_HOME"] = before
