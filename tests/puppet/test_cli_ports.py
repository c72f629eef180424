"""Ports that are wrong, or that die mid-run: one line, naming the port."""

from __future__ import annotations

import contextlib
import signal
import subprocess
import sys
import time

import pytest

from puppet.app.cli import main

PUPPET = [sys.executable, "-m", "puppet.app.cli"]


@pytest.mark.parametrize(
    ("port", "what"),
    [("/dev/null", "a device"), ("{tmp}", "a folder"), ("{tmp}/notes.txt", "a file")],
)
@pytest.mark.parametrize("command", ["pose", "home", "scan"])
def test_something_that_is_not_a_serial_port_is_named_as_such(
    tmp_path, capsys, port, what, command
):
    (tmp_path / "notes.txt").write_text("not a serial port\n")
    port = port.format(tmp=tmp_path)
    assert main([command, "--port", port]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and not err.startswith("\n")
    assert f"{port} is not a serial port (it is {what})" in err


@contextlib.contextmanager
def homing_on_a_pty():
    """`puppet sim arm7` serving a pty and `puppet home` slowly driving it: (server, path,
    home), once home has said it started; both ended on the way out."""
    server = subprocess.Popen(
        [*PUPPET, "sim", "arm7", "--pose", "neutral"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    path = server.stdout.readline().strip()
    home = subprocess.Popen(
        [*PUPPET, "home", "arm7", "--port", path, "--speed", "0.05"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert home.stderr.readline().startswith("homing arm7")
        yield server, path, home
    finally:
        for process in (home, server):
            if process.poll() is None:
                process.send_signal(signal.SIGINT)
                try:
                    process.communicate(timeout=20)
                except subprocess.TimeoutExpired:
                    process.kill()


def test_a_port_that_dies_mid_run_is_one_line_without_a_traceback():
    with homing_on_a_pty() as (server, path, home):
        time.sleep(0.5)
        server.send_signal(signal.SIGINT)  # the adapter is pulled out
        server.communicate(timeout=20)
        _, err = home.communicate(timeout=60)
    assert home.returncode == 2, err
    assert "Traceback" not in err
    assert path in err.strip().splitlines()[-1]


def test_pose_with_a_servo_missing_shows_the_others_marks_it_and_exits_1(monkeypatch, capsys):
    import puppet
    import puppet.app.cli as cli

    description = puppet.load("marionette")
    bus = puppet.sim_bus(description, clock="virtual")
    bus.remove(description.servo("head_tilt").id)
    real = cli.open_chain
    monkeypatch.setattr(cli, "open_chain", lambda p, port: real(p, "sim", bus=bus, clock=bus.now))
    monkeypatch.setenv("COLUMNS", "160")
    assert main(["pose", "--port", "sim"]) == 1
    captured = capsys.readouterr()
    rows = {line.split()[1]: line for line in captured.out.splitlines() if "│ " in line}
    assert "not answering" in rows["head_tilt"]
    assert "ok" in rows["head_pan"] and "ok" in rows["l_knee"]  # the others are shown
    assert captured.err.strip() == "puppet pose: not answering: head_tilt"
    assert not any(s.received for s in bus.servos)  # looking only: no goal was sent


def test_scan_given_a_puppet_maps_ids_to_joints_and_flags_missing_and_strangers(
    monkeypatch, capsys
):
    import puppet
    import puppet.app.cli as cli
    import sim

    description = puppet.load("arm7")
    bus = puppet.sim_bus(description, clock="virtual")
    bus.remove(description.servo("joint5").id)  # unplugged
    bus.remove(description.servo("joint6").id)
    bus.add(sim.SimServo(description.servo("joint6").id, "XM430-W350"))  # the wrong model
    bus.add(sim.SimServo(30, "XL330-M288"))  # not in the description
    monkeypatch.setattr(cli, "sim_bus", lambda p, clock: bus)
    monkeypatch.setenv("COLUMNS", "200")
    argv = ["scan", "--port", "sim", "--puppet", "arm7", "--baud", "1000000"]
    assert main([*argv, "--protocol", "2.0", "--ids", "0-40"]) == 1
    rows = {line.split()[1]: line for line in capsys.readouterr().out.splitlines() if "│ " in line}
    assert "joint1" in rows["1"] and "ok" in rows["1"]
    assert "joint5" in rows["5"] and "MISSING" in rows["5"]
    assert "wrong model" in rows["6"]
    assert "stranger" in rows["30"] and "-" in rows["30"]


def test_a_second_program_on_a_port_is_refused_and_told_who_holds_it():
    """`pose` while `home` drives the same bus would interleave their packets: refused,
    exit 2, naming the process that holds the port; once it is gone the port opens."""
    with homing_on_a_pty() as (_, path, home):
        second = subprocess.run(
            [*PUPPET, "pose", "arm7", "--port", path], capture_output=True, text=True, timeout=60
        )
        assert second.returncode == 2, second.stderr
        line = second.stderr.strip()
        assert line.count("\n") == 0 and "in use by another program" in line
        assert f"pid {home.pid}: " in line and "home arm7" in line
        home.send_signal(signal.SIGINT)
        home.communicate(timeout=30)
        third = subprocess.run(
            [*PUPPET, "pose", "arm7", "--port", path], capture_output=True, text=True, timeout=60
        )
        assert third.returncode == 0, third.stderr


def test_scan_into_a_log_prints_a_line_per_baud_rate_and_protocol():
    done = subprocess.run(
        [*PUPPET, "scan", "--port", "sim", "--baud", "57600", "1000000"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    assert done.stderr.splitlines() == [
        f"scanning sim at {baud} bps, Protocol {protocol}"
        for baud in (57600, 1000000)
        for protocol in (2.0, 1.0)
    ]


def test_pose_explains_a_tripped_watchdog():
    """A program that stops sending goals with torque on leaves its servos stopped by
    their Bus Watchdog: `pose` says so in words, not only "watchdog"."""
    import dynamixel_sdk as dxl

    server = subprocess.Popen(
        [*PUPPET, "sim", "arm7"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    path = server.stdout.readline().strip()
    try:
        port, packets = dxl.PortHandler(path), dxl.PacketHandler(2.0)
        assert port.openPort() and port.setBaudRate(1_000_000)
        for id_ in range(1, 8):  # watchdog 20 ms (item 98), torque on (64), and a goal
            packets.write1ByteTxRx(port, id_, 98, 1)
            packets.write1ByteTxRx(port, id_, 64, 1)
        time.sleep(0.2)
        port.closePort()
        shown = subprocess.run(
            [*PUPPET, "pose", "arm7", "--port", path], capture_output=True, text=True, timeout=60
        )
        assert "watchdog" in shown.stdout
        assert "stopped sending goals with torque on" in " ".join(shown.stdout.split())
    finally:
        server.send_signal(signal.SIGINT)
        server.communicate(timeout=20)
