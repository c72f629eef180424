"""Nonsense numbers and impossible settings are refused up front: one line, exit 2."""

from __future__ import annotations

import pytest

from puppet.app.cli import main

from .conftest import marionette_text, write_description


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["home", "--speed", "0"], "--speed: 0 must be a number > 0"),
        (["home", "--speed", "-1"], "--speed: -1 must be a number > 0"),
        (["home", "--speed", "nan"], "--speed: nan must be a number > 0"),
        (["home", "--port", "sim", "--speed", "50"], "faster than torso_yaw's limit"),
        (["home", "--timeout", "0"], "--timeout: 0 must be a number > 0"),
        (["pose", "--interval", "0"], "--interval: 0 must be a number > 0"),
        (["pose", "--interval", "-0.5"], "--interval: -0.5 must be a number > 0"),
        (["scan", "--port", "sim", "--ids", "300"], "outside 0-252 (253 for Protocol 1.0)"),
        (["scan", "--port", "sim", "--ids", "-1"], "is not an ID or a range"),
        (["scan", "--port", "sim", "--ids", "253"], "ID 253 exists in Protocol 1.0 only"),
        (["teleop", "--rate", "-100"], "--rate: -100 must be a rate in (0, 1000] Hz"),
    ],
)
def test_nonsense_numbers_are_one_line_and_exit_2(capsys, argv, message):
    assert run_main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and message in err


def run_main(argv):
    try:
        return main(argv)
    except SystemExit as exit:  # argparse's errors exit from inside main
        return exit.code


def test_check_refuses_a_baud_rate_no_servo_supports(tmp_path, capsys):
    path = write_description(
        tmp_path, marionette_text(**{"baudrate = 1000000": "baudrate = 1234567"})
    )
    assert run_main(["check", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "cannot run at 1234567 bps" in err and str(path) in err
