"""Ctrl-C is never lost, from the first line of `puppet` to the last."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import puppet
import puppet.app.cli as cli
import puppet.app.common as common


def test_a_ctrl_c_that_a_library_swallows_while_loading_still_stops_the_command(
    monkeypatch, capsys
):
    started = []
    real_load = common.load

    def load_like_rtree(name):
        try:  # rtree, imported by trimesh under yourdfpy, catches BaseException
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.01)
        except BaseException:
            pass
        return real_load(name)

    monkeypatch.setattr(common, "load", load_like_rtree)
    monkeypatch.setattr(cli, "Controller", lambda *a, **k: started.append(a))
    assert cli.main(["home", "--port", "sim"]) == 130
    assert not started  # it never went on to home the puppet
    err = capsys.readouterr().err.strip()
    assert err == "puppet home: interrupted"


def test_ctrl_c_during_the_imports_is_one_line_and_exit_130():
    process = subprocess.Popen(
        [sys.executable, "-m", "puppet.app.console", "check"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    time.sleep(0.3)  # inside the imports of numpy, scipy and the URDF stack
    process.send_signal(signal.SIGINT)
    out, err = process.communicate(timeout=60)
    if process.returncode == 0:  # the machine was quick: it had finished
        assert "marionette" in out
        return
    assert process.returncode == 130, err
    assert "Traceback" not in err and err.strip().count("\n") == 0
    assert "interrupted" in err


def test_the_console_script_runs_the_cli():
    assert puppet.__name__ == "puppet"
    done = subprocess.run(
        [sys.executable, "-m", "puppet.app.console", "--help"], capture_output=True, text=True
    )
    assert done.returncode == 0 and "teleop" in done.stdout


def test_puppet_names_and_submodules_load_on_first_use():
    code = (
        "import puppet, sys; assert 'puppet.control.controller' not in sys.modules; "
        "puppet.control; puppet.Controller; puppet.Jog; print(sorted(dir(puppet))[:3]); "
        "assert 'puppet.control.controller' in sys.modules"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr


def test_a_ctrl_c_inside_an_import_waits_for_the_import_to_finish(tmp_path, monkeypatch):
    """A KeyboardInterrupt raised inside an extension's initialisation is an ImportError
    ("initialization failed") or a module left half made for the next import: the
    handler lets the import finish and raises just after it."""
    from puppet.app import interrupts

    (tmp_path / "slow_to_import.py").write_text(
        "import os, signal, time\n"
        "os.kill(os.getpid(), signal.SIGINT)\n"
        "deadline = time.monotonic() + 0.3\n"
        "while time.monotonic() < deadline:\n"
        "    pass\n"
        "WHOLE = True\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    previous = signal.signal(signal.SIGINT, interrupts.on_sigint)
    interrupts.INTERRUPTED.clear()
    imported = []
    try:
        try:
            import slow_to_import

            imported.append(slow_to_import)
            time.sleep(2.0)  # the interrupt is delivered again once the import is done
            raise AssertionError("the Ctrl-C was lost")
        except KeyboardInterrupt:
            pass
    finally:
        signal.signal(signal.SIGINT, previous)
        sys.modules.pop("slow_to_import", None)
    assert interrupts.INTERRUPTED.is_set()
    assert imported and imported[0].WHOLE  # the import ran to its end: nothing half made


def test_a_ctrl_c_a_library_swallowed_while_opening_the_port_still_stops_home(monkeypatch, capsys):
    """The Ctrl-C came, and something swallowed its KeyboardInterrupt, before `home`
    took over the signals: it must stop at once, torque off, one line, exit 130
    (it used to ignore it and home the puppet to the end)."""
    real_open = cli.open_chain
    buses = []

    def open_swallowing(*args, **kwargs):
        chain, bus = real_open(*args, **kwargs)
        buses.append(bus)
        try:
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.05)
        except BaseException:
            pass
        return chain, bus

    monkeypatch.setattr(cli, "open_chain", open_swallowing)
    assert cli.main(["home", "--port", "sim", "--speed", "0.05"]) == 130
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith("puppet home: stopped after") and "Traceback" not in "".join(err)
    (bus,) = buses
    assert all(s.control_table["torque_enable"].value == 0 for s in bus.servos)


# ---- Ctrl-C swept over the first seconds of the commands -------------------------------

WAVE = str(puppet.load("marionette").path.with_name("marionette-wave.csv"))
# From 0.25 s: before that Python itself is starting (site's .pth files), and no
# handler of ours can be there yet.
DELAYS = sorted(np.random.default_rng(29).uniform(0.25, 2.5, 6).round(3))
# The servo commands start moving 2.5-4 s in (imports, the port, the compiled step):
# their sweep runs on into the motion.
SERVO_DELAYS = sorted(np.random.default_rng(30).uniform(0.25, 4.5, 5).round(3))
STARTS = ("homing ", "playing ")  # a command's own first line, before its stop line


def served_sim():
    """`puppet sim` serving the marionette on a pty: (process, path)."""
    server = subprocess.Popen(
        [sys.executable, "-m", "puppet.app.console", "sim", "marionette"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    return server, server.stdout.readline().strip()


def torque_on(path: str) -> list[int]:
    """The IDs whose Torque Enable reads 1 on the served bus (through dynamixel-sdk)."""
    import dynamixel_sdk as dxl

    description = puppet.load("marionette")
    port = dxl.PortHandler(path)
    assert port.openPort() and port.setBaudRate(description.bus.baudrate)
    packets = dxl.PacketHandler(2.0)
    try:
        on = []
        for spec in description.servos:
            value, result, _ = packets.read1ByteTxRx(port, spec.id, 64)
            assert result == dxl.COMM_SUCCESS, spec.joint
            on += [spec.id] if value else []
        return on
    finally:
        port.closePort()


def interrupted(args: list[str], delay: float) -> tuple[int, str]:
    process = subprocess.Popen(
        [sys.executable, "-m", "puppet.app.console", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        stdin=subprocess.DEVNULL,
        text=True,
    )
    time.sleep(delay)
    process.send_signal(signal.SIGINT)
    try:
        _, err = process.communicate(timeout=30)
    except subprocess.TimeoutExpired:  # it ignored the Ctrl-C
        process.kill()
        _, err = process.communicate()
        return -1, err
    return process.returncode, err


def assert_one_line(code: int, err: str, what: str) -> None:
    """Exit 130 (or 0: done), no traceback, and one line besides the command's own start
    line (or its progress, which a pipe does not get)."""
    lines = [line for line in err.splitlines() if line.strip() and not line.startswith(STARTS)]
    assert code in (0, 130), f"{what}: exit {code}: {err[-800:]}"
    assert "Traceback" not in err and len(lines) <= 1, f"{what}: {err[-800:]}"


@pytest.mark.parametrize("command", ["teleop", "home", "play"])
def test_ctrl_c_at_any_moment_of_a_servo_command_is_one_line_and_torque_off(command):
    """SIGINT swept over the first 4.5 s (imports, loading, opening the port, torque on,
    the loop and its motion): exit 130 (or 0 if the work was done), one line, no
    traceback, and every servo torque-off after it, read back from the bus. (`play`
    holds the pose torque-on when stopped, on purpose, so that a puppet does not
    slump: with --release it ends torque-off, which is what is swept here.)"""
    from .browser import free_port

    server, path = served_sim()
    args = {
        "teleop": ["teleop", "--port", path, "--http-port", str(free_port())],
        "home": ["home", "--port", path, "--speed", "0.05"],
        "play": ["play", WAVE, "--port", path, "--release"],
    }[command]
    seen = set()
    try:
        for delay in SERVO_DELAYS:
            code, err = interrupted(args, delay)
            assert_one_line(code, err, f"{command} interrupted after {delay} s")
            assert torque_on(path) == [], f"{command} after {delay} s left torque on"
            seen.add(any(line.startswith(STARTS) for line in err.splitlines()))
    finally:
        server.send_signal(signal.SIGINT)
        server.communicate(timeout=20)
    if command != "teleop":  # the sweep reached the motion as well as the start
        assert seen == {True, False}


def test_ctrl_c_at_any_moment_of_plot_is_one_line(tmp_path):
    """plot imports matplotlib, whose extensions must never be cut short."""
    for delay in DELAYS:
        output = tmp_path / f"p{delay}.png"
        code, err = interrupted(["plot", WAVE, "-o", str(output)], delay)
        assert_one_line(code, err, f"plot interrupted after {delay} s")
        assert code == 130 or output.exists()
