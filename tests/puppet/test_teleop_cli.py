"""`puppet teleop` as a user starts it: the URL, Ctrl-C, and wrong input."""

from __future__ import annotations

import re
import signal
import socket
import subprocess
import sys
import time
import urllib.request

import pytest

from puppet.app.cli import main
from puppet.performance.recording import read_recording

from .browser import free_port, wait_for


def test_teleop_serves_the_web_ui_prints_its_url_and_stops_on_ctrl_c():
    port = free_port()
    process = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "puppet.app.cli",
            "teleop",
            "--port",
            "sim",
            "--http-port",
            str(port),
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        url = f"http://127.0.0.1:{port}"
        line = ""
        deadline = time.monotonic() + 60
        while url not in line:
            assert time.monotonic() < deadline and process.poll() is None
            line = process.stdout.readline()
        page = wait_for(lambda: urllib.request.urlopen(url, timeout=5).read(), what="the page")
        assert b"<html" in page.lower()  # viser's client, served by the process itself
        time.sleep(0.5)
        process.send_signal(signal.SIGINT)
        assert process.wait(30) == 0
        assert "stopped, torque off" in process.stderr.read()
    finally:
        if process.poll() is None:
            process.kill()


def test_teleop_record_and_by_hand_from_the_command_line(tmp_path):
    port, path = free_port(), tmp_path / "session.csv"
    argv = ["teleop", "--port", "sim", "--http-port", str(port), "--record", str(path)]
    process = subprocess.Popen(
        [sys.executable, "-m", "puppet.app.cli", *argv, "--by-hand", "l_elbow,l_wrist"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        said = ""
        deadline = time.monotonic() + 60
        while f"127.0.0.1:{port}" not in said:
            assert time.monotonic() < deadline and process.poll() is None
            said += process.stdout.readline()
        time.sleep(1.0)
        process.send_signal(signal.SIGINT)
        assert process.wait(30) == 0
        said += process.stdout.read()
    finally:
        if process.poll() is None:
            process.kill()
    assert f"recording to {path}" in said
    assert "by hand: l_elbow, l_wrist torque off" in said
    assert re.search(rf"recorded (\d+) rows to {re.escape(str(path))}", said)
    recording = read_recording(path)
    assert len(recording.times) > 30 and recording.joints[0] == "l_ankle"


def test_a_busy_http_port_is_one_line_naming_it_and_the_flag(capsys):
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        assert main(["teleop", "--port", "sim", "--http-port", str(port)]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and f"127.0.0.1:{port}" in err and "--http-port" in err


@pytest.mark.parametrize(
    "argv, message",
    [
        (["teleop", "nosuchpuppet", "--port", "sim"], "nosuchpuppet"),
        (["teleop", "--port", "sim", "--rate", "0"], "--rate"),
        (
            ["teleop", "--port", "sim", "--http-port", "70000"],
            "HTTP port 70000 is not a TCP port (1-65535) (choose another port with --http-port)",
        ),
        (["teleop", "--port", "/dev/nonexistent-adapter"], "/dev/nonexistent-adapter"),
        (["teleop", "--port", "sim", "--by-hand", "tail"], "no servo joint 'tail'"),
        (["teleop", "--port", "sim", "--by-hand", ","], "names no joint"),
        (["teleop", "--port", "sim", "--record", "/nonexistent/x.csv"], "does not exist"),
    ],
)
def test_wrong_input_is_one_line_and_exit_2(capsys, argv, message):
    try:
        code = main(argv)
    except SystemExit as exit:  # argparse's own refusals
        code = exit.code
    assert code == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and message in err and "Traceback" not in err


def test_only_loopback_hosts_count_as_private():
    from puppet.ui.ports import is_loopback

    assert is_loopback("127.0.0.1") and is_loopback("::1") and is_loopback("localhost")
    assert not is_loopback("0.0.0.0") and not is_loopback("192.0.2.1")
