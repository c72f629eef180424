"""The `puppet` command end to end (subprocesses, the pty), and calibration in-process."""

from __future__ import annotations

import math
import os
import re
import signal
import subprocess
import sys

import pytest

import hw
import puppet
from puppet.app import calibrate
from puppet.app.cli import main

from .conftest import marionette_text, write_description

PUPPET = [sys.executable, "-m", "puppet.app.cli"]


def cli(*args: str, stdin: str | None = None, timeout: float = 120):
    return subprocess.run(
        [*PUPPET, *args],
        input=stdin,
        capture_output=True,
        text=True,
        timeout=timeout,
        env=os.environ | {"COLUMNS": "160"},
    )


def test_help_lists_every_command():
    done = cli("--help")
    for command in ("check", "scan", "calibrate", "sim", "pose"):
        assert command in done.stdout


def test_check_prints_the_table(capsys):
    assert main(["check"]) == 0
    said = capsys.readouterr().out
    assert "r_shoulder_pitch" in said and "ok: 18 servos, 17 IK joints" in said
    # the right foot stands on the table plate at home: reported, and not watched
    assert "touching at home: r_foot-base (0.0 mm)" in said
    assert "balance off; mass 0.552 kg" in said


def test_check_says_what_balance_couplings_and_obstacles_hold(tmp_path, capsys):
    extra = '\n[balance]\nenabled = true\nsupport = ["l_foot", "r_foot"]\nmargin = 0.015\n'
    extra += '\n[[coupling]]\njoint = "head_pan"\nmaster = "torso_yaw"\nratio = -1.0\n'
    extra += '\n[[obstacle]]\nname = "table"\nkind = "box"\nsize = [0.3, 0.3, 0.02]\n'
    extra += "xyz = [0.25, 0, 0.1]\n"
    path = write_description(tmp_path, marionette_text() + extra)
    assert main(["check", str(path)]) == 0
    said = capsys.readouterr().out
    assert "balance on: the CoM 15 mm inside l_foot, r_foot; mass 0.552 kg" in said
    assert "coupling: head_pan = -1 x torso_yaw +0 rad" in said
    assert "obstacle: table, a box at (0.25, 0, 0.1) m" in said


def test_bad_input_is_one_line_exit_2_and_debug_shows_the_traceback(tmp_path, capsys):
    path = write_description(tmp_path, marionette_text(**{"id = 2\n": "id = 1\n"}))
    assert main(["check", str(path)]) == 2
    assert capsys.readouterr().err.strip().splitlines() == [
        f"puppet check: error: {path}: servo #2 (joint 'l_knee'): ID 1 is also the ID of "
        "joint 'l_ankle'"
    ]
    with pytest.raises(puppet.DescriptionError):  # --debug: the exception itself
        main(["--debug", "check", str(path)])
    assert main(["pose", "--port", "/dev/ttyNOPE0"]) == 2
    err = capsys.readouterr().err
    assert "cannot open /dev/ttyNOPE0: no such port" in err and "Traceback" not in err


def test_sim_in_one_process_pose_in_another_through_the_pty():
    server = subprocess.Popen(
        [*PUPPET, "sim", "arm7"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    try:
        path = server.stdout.readline().strip()
        assert path.startswith("/dev/"), server.stderr.read()
        done = cli("pose", "arm7", "--port", path)
        assert done.returncode == 0, done.stderr
        rows = [line for line in done.stdout.splitlines() if "joint" in line and "ok" in line]
        assert len(rows) == 7  # joint1 .. joint7, each answering
        scanned = cli(
            "scan", "--port", path, "--baud", "1000000", "--protocol", "2.0", "--ids", "0-10"
        )
        assert scanned.returncode == 0 and scanned.stdout.count("XL430-W250") == 2
    finally:
        server.send_signal(signal.SIGINT)
        _, stderr = server.communicate(timeout=20)
    assert server.returncode == 0 and "Traceback" not in stderr


def test_home_moves_a_puppet_served_on_a_pty_and_stops_on_sigint():
    server = subprocess.Popen(
        [*PUPPET, "sim", "arm7", "--pose", "neutral"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        path = server.stdout.readline().strip()
        assert path.startswith("/dev/"), server.stderr.read()
        before = cli("pose", "arm7", "--port", path)
        assert "-1.200" not in before.stdout  # neutral: not at home yet
        done = cli("home", "arm7", "--port", path, "--speed", "2.0")
        assert done.returncode == 0, done.stderr
        assert re.fullmatch(
            r"home: arm7 reached home in [\d.]+ s \(\w+ [\d.]+ mrad off\)", done.stdout.strip()
        )
        pose = cli("pose", "arm7", "--port", path)
        rows = {
            line.split()[1]: float(line.split()[5])
            for line in pose.stdout.splitlines()
            if line.startswith("│ joint")
        }
        assert rows["joint4"] == pytest.approx(-1.2, abs=0.01)  # the home pose
        slow = subprocess.Popen(
            [*PUPPET, "home", "arm7", "--port", path, "--speed", "0.05"],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        assert slow.stderr.readline().startswith("homing arm7")  # its handlers are in place
        slow.send_signal(signal.SIGINT)
        out, err = slow.communicate(timeout=60)
        assert slow.returncode == 130 and "Traceback" not in err  # interrupted before home
        assert re.search(r"stopped after [\d.]+ s, \w+ [\d.]+ rad from home \(torque off\)", err)
    finally:
        server.send_signal(signal.SIGINT)
        server.communicate(timeout=20)


def test_scan_on_the_in_process_simulated_bus(capsys):
    argv = ["scan", "--port", "sim", "--baud", "57600", "1000000", "--protocol", "2.0"]
    assert main([*argv, "--ids", "0-30"]) == 0
    assert capsys.readouterr().out.count("XL330-M288") == 18


def test_calibrate_writes_a_new_description_and_never_overwrites(tmp_path):
    out = tmp_path / "mine.toml"
    enter = "\n" * 30
    refused = cli("calibrate", "marionette", "--port", "sim", "-o", str(out), stdin=enter)
    assert refused.returncode == 2 and "run it in a terminal, or give --no-sweep" in refused.stderr
    assert not out.exists()  # stdin is not a terminal: nothing was asked or written
    done = cli("calibrate", "marionette", "--port", "sim", "-o", str(out), "--no-sweep")
    assert done.returncode == 0, done.stderr
    assert "readings are simulated" in done.stdout and "not swept, range kept" in done.stdout
    written = puppet.load(out)
    assert written.servo("l_knee").offset == 2048
    before = out.read_bytes()
    again = cli("calibrate", "marionette", "--port", "sim", "-o", str(out), "--no-sweep")
    assert again.returncode == 2 and "exists; choose another -o, or --force" in again.stderr
    assert out.read_bytes() == before


@pytest.mark.parametrize(
    ("output", "force", "message"),
    [
        ("{tmp}/no/such/folder/mine.toml", False, "the folder {tmp}/no/such/folder does not exist"),
        ("/sys/mine.toml", False, "cannot write /sys/mine.toml"),
        ("{tmp}", True, "{tmp} is a folder"),
    ],
)
def test_calibrate_checks_the_output_before_the_first_question(
    tmp_path, capsys, output, force, message
):
    from puppet.app.cli import main

    output, message = output.format(tmp=tmp_path), message.format(tmp=tmp_path)
    argv = ["calibrate", "marionette", "--port", "sim", "-o", output, "--no-sweep"]
    assert main([*argv, *(["--force"] if force else [])]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and message in err and "readings are simulated" not in err
    assert not list(tmp_path.glob(".*.tmp"))  # no trial file left behind


def test_calibrate_writes_through_a_symlink(tmp_path):
    from puppet.app.cli import main

    real = tmp_path / "real.toml"
    real.write_text("# the user's old file\n")
    link = tmp_path / "link.toml"
    link.symlink_to(real)
    argv = ["calibrate", "marionette", "--port", "sim", "-o", str(link), "--no-sweep", "--force"]
    assert main(argv) == 0
    assert link.is_symlink() and puppet.load(link).name == "marionette"
    assert "offset" in real.read_text()


def test_calibration_records_offsets_and_swept_ranges(tmp_path):
    description = puppet.load("marionette")
    bus = puppet.sim_bus(description, clock="virtual")
    chain = hw.ServoChain(hw.Bus(bus.port_handler()), description.servos, clock=bus.now)
    chain.connect(configure=False)
    elbow = bus.servo(description.servo("l_elbow").id)
    elbow.move_by_hand(2100)  # its zero pose is 52 ticks off centre
    zero = calibrate.raw_ticks(chain)
    sweep_ticks = iter([2100, 1800, 1200, 900, 1500, 2130])

    def moved_on() -> bool:
        ticks = next(sweep_ticks, None)
        if ticks is not None:
            elbow.move_by_hand(ticks)
        return ticks is None

    sweeps = {"l_elbow": calibrate.sweep(chain, "l_elbow", moved_on)}
    data, notes = calibrate.calibrated(description, zero, sweeps, margin=0.05)
    written = calibrate.write(data, description, tmp_path / "cal.toml")
    spec = written.servo("l_elbow")
    tick = spec.servo.rad_per_tick
    assert spec.offset == 2100
    assert spec.min_angle == pytest.approx((900 - 2100) * tick + 0.05, abs=1e-4)
    assert spec.max_angle == pytest.approx((2130 - 2100) * tick - 0.05, abs=1e-4)
    assert any("l_knee: not swept" in note for note in notes)
    assert math.isclose(written.servo("l_knee").ticks_offset, 2048)
    with pytest.raises(puppet.DescriptionError, match="exists"):
        calibrate.write(data, description, tmp_path / "cal.toml")


def test_pose_watch_repeats_until_sigint():
    watcher = subprocess.Popen(
        [*PUPPET, "pose", "arm7", "--port", "sim", "--watch", "--interval", "0.05"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    titles = 0
    while titles < 2:  # two readings printed: it is repeating
        line = watcher.stdout.readline()
        assert line, watcher.stderr.read()
        titles += "arm7 on sim" in line
    watcher.send_signal(signal.SIGINT)
    watcher.communicate(timeout=20)
    assert watcher.returncode == 0


def test_help_texts_say_what_they_do_and_their_defaults(capsys):
    """The help that a new user met wanting: calibrate's puppet shown as optional (it
    defaults), scan described and its options explained, teleop's defaults."""

    def help_of(command: str) -> str:
        with pytest.raises(SystemExit):
            main([command, "--help"])
        return " ".join(capsys.readouterr().out.split())

    assert "[puppet]" in help_of("calibrate")
    scan = help_of("scan")
    assert "Ping every ID" in scan and "baud rates to try" in scan and "protocols to try" in scan
    teleop = help_of("teleop")
    assert (
        "(default 8080)" in teleop and "(default 100)" in teleop and "(default 127.0.0.1)" in teleop
    )


def test_rate_errors_are_worded_alike_and_ids_errors_say_it_once(capsys):
    def error_of(*argv: str) -> str:
        with pytest.raises(SystemExit) as leaving:
            main(list(argv))
        assert leaving.value.code == 2
        return capsys.readouterr().err

    teleop = error_of("teleop", "--rate", "0")
    record = error_of("record", "x.csv", "--rate", "0")
    assert (
        teleop.split("--rate:")[1].split("(see")[0] == record.split("--rate:")[1].split("(see")[0]
    )
    err = error_of("scan", "--port", "sim", "--ids", "9-1")
    assert err.count("--ids") == 1 and "runs backwards" in err


def test_play_of_a_picture_says_it_is_not_a_recording(tmp_path, capsys):
    picture = tmp_path / "wave.png"
    picture.write_bytes(b"\x89PNG\r\n\x1a\n" + bytes(range(256)))
    assert main(["play", str(picture), "--port", "sim"]) == 2
    err = capsys.readouterr().err.strip()
    assert err == f"puppet play: error: {picture}: not a recording (not CSV text)"
