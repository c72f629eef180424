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
