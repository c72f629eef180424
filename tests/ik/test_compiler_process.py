"""ik.compiler_process: the first compile runs in a child, which fills numba's cache."""

import os
import re
import signal
import subprocess
import sys
import textwrap
import threading
import time

import numba
import pytest

from ik import compiler_process as child

TARGET = """
    import os, sys, time

    import numba


    @numba.njit(cache=True)
    def twice(x):
        return 2.0 * x


    def warm():
        twice(2.0)


    def hang():
        with open(os.environ["PID_FILE"], "w") as f:
            f.write(str(os.getpid()))
        time.sleep(600)


    def after_the_other():
        from ik import compiler_process as p

        announced = p.wait_for("twice", timeout=60)
        with open(os.environ["LOG_FILE"], "a") as f:
            f.write(f"waited:{announced}\\n")


    def announce_late():
        from ik import compiler_process as p

        time.sleep(1.0)
        with open(os.environ["LOG_FILE"], "a") as f:
            f.write("announced\\n")
        p.announce("twice")


    def fail_late():
        time.sleep(1.0)
        with open(os.environ["LOG_FILE"], "a") as f:
            f.write("failed\\n")
        raise SystemExit("gave up")
"""


@pytest.fixture
def target(tmp_path, monkeypatch):
    """A module with one cached function, importable here and in the child; numba
    caches it beside itself (tmp_path/__pycache__), for both processes."""
    name = "warm_target_" + re.sub(r"\W", "_", tmp_path.name)  # one per test: sys.modules
    (tmp_path / f"{name}.py").write_text(textwrap.dedent(TARGET))
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setenv("PYTHONPATH", str(tmp_path))
    return name


def test_cache_only_turns_this_threads_compile_into_a_cache_miss():
    @numba.njit
    def plus_one(x):
        return x + 1

    @numba.njit
    def plus_two(x):
        return x + 2

    other = []
    with child.cache_only(), pytest.raises(child.CacheMiss, match="plus_one"):
        thread = threading.Thread(target=lambda: other.append(plus_two(1)))
        thread.start()
        thread.join()
        plus_one(1)
    assert other == [3]  # another thread compiled, within the same block
    assert plus_one(1) == 2  # and this thread compiles again once out of it


def test_the_child_fills_the_cache_this_process_then_loads(target):
    assert child.compile_in_child(f"{target}:warm") is None
    module = __import__(target)
    with child.cache_only():  # a compile here would raise CacheMiss
        assert module.twice(2.0) == 4.0


def test_a_child_that_fails_says_why(target):
    error = child.compile_in_child(f"{target}:nowhere")
    assert "AttributeError" in error and "nowhere" in error


def test_children_run_side_by_side_and_the_first_failure_is_told(target):
    error = child.compile_in_children([f"{target}:warm", f"{target}:nowhere"])
    assert "nowhere" in error
    module = __import__(target)
    with child.cache_only():  # the other child's work stands
        assert module.twice(3.0) == 6.0


def test_the_child_ends_with_its_parent(target, tmp_path):
    """Killed, the parent cannot tell the child: the child sees its stdin end."""
    pid_file = tmp_path / "child.pid"
    code = f"import ik.compiler_process as p; p.compile_in_child({target + ':hang'!r})"
    env = dict(os.environ, PID_FILE=str(pid_file))
    parent = subprocess.Popen([sys.executable, "-c", code], env=env)
    deadline = time.monotonic() + 60
    while not pid_file.exists() or not pid_file.read_text():
        assert time.monotonic() < deadline, "the child never started"
        time.sleep(0.05)
    pid = int(pid_file.read_text())
    assert os.getpriority(os.PRIO_PROCESS, pid) >= child.CHILD_NICENESS
    parent.send_signal(signal.SIGKILL)
    parent.wait()
    while _alive(pid):
        assert time.monotonic() < deadline, f"the child {pid} outlived its parent"
        time.sleep(0.05)


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(") ")[-1][0] != "Z"  # a zombie has exited
    except FileNotFoundError:
        return False


def test_a_child_waits_for_what_its_sibling_announces(target, tmp_path, monkeypatch):
    log = tmp_path / "log"
    monkeypatch.setenv("LOG_FILE", str(log))
    targets = [f"{target}:after_the_other", f"{target}:announce_late"]
    assert child.compile_in_children(targets) is None
    assert log.read_text().split() == ["announced", "waited:True"]


def test_a_wait_ends_when_the_sibling_that_would_announce_ends(target, tmp_path, monkeypatch):
    log = tmp_path / "log"
    monkeypatch.setenv("LOG_FILE", str(log))
    error = child.compile_in_children([f"{target}:after_the_other", f"{target}:fail_late"])
    assert error == "gave up"
    assert log.read_text().split() == ["failed", "waited:False"]


def test_outside_the_children_a_wait_returns_at_once(monkeypatch):
    monkeypatch.delenv(child.SIGNALS, raising=False)
    child.announce("nothing")  # goes nowhere
    assert child.wait_for("nothing", timeout=0.0) is False  # no TimeoutError either


def test_a_wait_that_nothing_ends_times_out(tmp_path, monkeypatch):
    monkeypatch.setenv(child.SIGNALS, str(tmp_path))
    with pytest.raises(TimeoutError, match="'nothing'"):
        child.wait_for("nothing", timeout=0.1)
    child.announce("nothing")
    assert child.wait_for("nothing", timeout=0.1) is True


def _calls_in(dispatcher) -> str:
    """The call instructions in the LLVM IR of dispatcher's one compiled version."""
    (ir,) = dispatcher.inspect_llvm().values()
    return "\n".join(line for line in ir.splitlines() if " call " in line)


def test_only_the_entry_points_get_the_module_optimization():
    """Outside optimizing_only, numba's module pass inlines leaf into middle; within,
    middle keeps its call (its module is left as linked), and entry, an entry
    point, inlines both."""

    def make():
        @numba.njit
        def leaf(x):
            return x * 3.0 + 1.0

        @numba.njit
        def middle(x):
            return leaf(x) - leaf(x + 1.0)

        @numba.njit
        def entry(x):
            return middle(x) * 2.0

        return leaf, middle, entry

    leaf, middle, entry = make()
    with child.optimizing_only({entry.py_func.__qualname__}):
        assert entry(1.0) == -6.0
    assert "leaf" in _calls_in(middle)
    assert "leaf" not in _calls_in(entry) and "middle" not in _calls_in(entry)
    leaf, middle, entry = make()
    assert entry(1.0) == -6.0  # the control: without it, middle inlines leaf too
    assert "leaf" not in _calls_in(middle)
