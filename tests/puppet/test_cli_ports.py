"""Ports that are wrong, or that die mid-run: one line, naming the port."""

from __future__ import annotations

import signal
import subprocess
import sys
import time

import pytest

from puppet.cli import main

PUPPET = [sys.executable, "-m", "puppet.cli"]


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


def test_a_port_that_dies_mid_run_is_one_line_without_a_traceback():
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
        time.sleep(0.5)
        server.send_signal(signal.SIGINT)  # the adapter is pulled out
        server.communicate(timeout=20)
        _, err = home.communicate(timeout=60)
    finally:
        for process in (server, home):
            if process.poll() is None:
                process.kill()
    assert home.returncode == 2, err
    assert "Traceback" not in err
    assert path in err.strip().splitlines()[-1]


def test_pose_with_a_servo_missing_shows_the_others_marks_it_and_exits_1(monkeypatch, capsys):
    import puppet
    import puppet.cli as cli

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
    import puppet.cli as cli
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
