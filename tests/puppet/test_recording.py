"""Recordings: the CSV format, crash safety, and every refusal (one line, exit 2)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
import warnings

import numpy as np
import pandas as pd
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from puppet.app.cli import main
from puppet.performance.recording import (
    FLUSH_S,
    FileExists,
    RecordingError,
    RecordingWriter,
    TruncatedRowWarning,
    read_recording,
)

JOINTS = ("a", "b")


def write(path, rows, joints=JOINTS, puppet="marionette"):
    with RecordingWriter(path, puppet, joints, rate_hz=100, source="commanded") as writer:
        for t, *angles in rows:
            writer.write(t, angles)


def test_the_format_is_metadata_header_rows_and_pandas_reads_it(tmp_path):
    path = tmp_path / "take.csv"
    write(path, [(0.0, 0.1, -0.2), (0.01, 0.11, -0.21)])
    lines = path.read_text().splitlines()
    meta = [line for line in lines if line.startswith("#")]
    assert lines[: len(meta)] == meta  # metadata first
    keys = {line[1:].split(":")[0].strip() for line in meta}
    assert {"puppet", "joints", "rate_hz", "date", "tool", "columns"} <= keys
    assert lines[len(meta)] == "time,a,b"
    frame = pd.read_csv(path, comment="#")
    assert list(frame.columns) == ["time", "a", "b"]
    assert frame["b"].tolist() == [-0.2, -0.21]
    recording = read_recording(path)
    assert recording.joints == JOINTS and recording.source == "commanded"
    assert recording.puppet == "marionette" and recording.rate_hz == 100
    np.testing.assert_allclose(recording.angles, [[0.1, -0.2], [0.11, -0.21]])


def test_an_existing_file_is_never_overwritten_without_force(tmp_path):
    path = tmp_path / "take.csv"
    path.write_text("precious\n")
    with pytest.raises(FileExists, match="already exists"):  # the CLI adds "give --force"
        write(path, [(0.0, 0.0, 0.0)])
    assert path.read_text() == "precious\n"
    with RecordingWriter(path, "p", JOINTS, rate_hz=100, force=True) as writer:
        writer.write(0.0, [0.0, 0.0])
    assert read_recording(path).angles.shape == (1, 2)


def test_a_row_cut_by_a_crash_is_dropped_with_a_warning(tmp_path):
    path = tmp_path / "take.csv"
    write(path, [(0.0, 0.1, 0.2), (0.01, 0.1, 0.2), (0.02, 0.1, 0.2)])
    text = path.read_text()
    path.write_text(text[: -len("0.2000000\n") + 3])  # cut inside the last number
    with pytest.warns(TruncatedRowWarning, match="line 11: the last row was cut short"):
        recording = read_recording(path)
    assert len(recording.times) == 2


@pytest.mark.parametrize(
    "damage, message",
    [
        (lambda t: t.replace("0.010000,", "0.000000,"), "line 10: time 0.0 s does not increase"),
        (lambda t: t.replace("0.010000,0.1000000", "0.010000,nan"), "line 10: not a finite"),
        (lambda t: t.replace("0.010000,0.1000000", "0.010000,x"), "line 10: not a finite"),
        (lambda t: t.replace("0.010000,0.1000000,", "0.010000,"), "line 10: 2 fields"),
        (lambda t: t.replace("time,a,b", "when,a,b"), "the header must be time"),
        (lambda t: t.replace("# puppet-recording: 1\n", ""), "not a puppet recording"),
        (lambda t: t.replace("# columns: commanded", "# columns: wished"), "columns must be"),
        (lambda t: t.replace("time,a,b", "time,a,a"), "unique"),
    ],
)
def test_anything_else_malformed_is_refused_naming_the_line(tmp_path, damage, message):
    path = tmp_path / "take.csv"
    write(path, [(0.0, 0.1, 0.2), (0.01, 0.1, 0.2), (0.02, 0.1, 0.2)])
    path.write_text(damage(path.read_text()))
    with pytest.raises(RecordingError, match=message):
        read_recording(path)


def exit_code(argv: list[str]) -> int:
    try:
        return main(argv)
    except SystemExit as done:  # argparse's refusals
        return int(done.code)


def test_cli_refusals_are_one_line_exit_2_and_nothing_on_disk_changes(tmp_path, capsys):
    good = tmp_path / "good.csv"
    write(good, [(0.0, 0.1, 0.2), (0.01, 0.1, 0.2)], joints=("l_elbow", "l_wrist"))
    garbled = tmp_path / "garbled.csv"
    garbled.write_text(good.read_text().replace("0.010000,", "0.010000,zz,"))
    nan = tmp_path / "nan.csv"
    nan.write_text(good.read_text().replace("0.010000,0.1000000", "0.010000,nan"))
    back = tmp_path / "back.csv"
    back.write_text(good.read_text().replace("0.010000,", "0.000000,"))
    other = tmp_path / "other.csv"
    write(other, [(0.0, 0.1), (0.01, 0.2)], joints=("joint1",), puppet="arm7")
    png = tmp_path / "plot.png"
    png.write_bytes(b"keep me")
    before = {p: p.read_bytes() for p in tmp_path.iterdir()}
    cases = [
        (["play", str(garbled), "--port", "sim"], "garbled.csv: line 10: 4 fields"),
        (["play", str(nan), "--port", "sim"], "nan.csv: line 10: not a finite number"),
        (["play", str(back), "--port", "sim"], "back.csv: line 10: time 0.0 s does not"),
        (["play", str(other), "marionette", "--port", "sim"], "none of its joints is a servo"),
        (["plot", str(good), "-o", str(png)], "plot.png: already exists"),
        (["keyframe", "build", "rest", "wave_up", "-o", str(good)], "good.csv: already exists"),
        (["record", "--port", "sim", "-o", str(good)], "good.csv: already exists"),
        (["teleop", "--port", "sim", "--record", str(good)], "good.csv: already exists"),
        (["play", str(tmp_path / "none.csv"), "--port", "sim"], "none.csv: no such file"),
        (["play", str(good), "--speed", "5"], "argument --speed: 5 must be within 0.25-4.0"),
        (["keyframe", "build", "rest", "wave_up", "-o", "x.csv", "--rate", "1e9"], "(0, 1000] Hz"),
        (["keyframe", "build", "rest", "up", "-o", "x.csv", "--duration", "1e9"], "(0, 3600] s"),
        (["record", "--port", "sim", "-o", "x.csv", "--rate", "0"], "a rate in (0, 1000] Hz"),
        # /sys: even root cannot make a file there, though os.access says it may
        (["plot", str(good), "-o", "/sys/take.png"], "/sys/take.png: cannot write there"),
        (["record", "--port", "sim", "-o", "/sys/take.csv"], "/sys/take.csv: cannot write"),
        (["teleop", "--port", "sim", "--record", "/sys/take.csv"], "/sys/take.csv: cannot"),
        (["keyframe", "build", "rest", "wave_up", "-o", "/sys/m.csv"], "/sys/m.csv: cannot"),
    ]
    for argv, message in cases:
        assert exit_code(argv) == 2, argv
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and message in err[0], (argv, err)
    assert {p: p.read_bytes() for p in tmp_path.iterdir()} == before


RECORDER = """
import sys, time
import puppet
from puppet.performance.recorder import StateRecorder
description = puppet.load("marionette")
chain, bus = puppet.open_chain(description, "sim")
controller = puppet.Controller(description, chain)
controller.start()
recorder = StateRecorder(controller, sys.argv[1])
# After each tick: the time of the row just queued, as the recorder counts it.
controller.subscribe(lambda s: print(s.time - recorder.started, flush=True))
hand = description.model.link_pose(controller.state.commanded, "l_hand")[:3, 3]
k = 0
while True:
    k += 1
    controller.drag("l_hand", hand + [0, 0.02 * (k % 50) / 50, 0])
    time.sleep(0.01)
"""


def test_a_recorder_killed_with_sigkill_loses_at_most_the_last_100_ms(tmp_path):
    path = tmp_path / "take.csv"
    process = subprocess.Popen(
        [sys.executable, "-c", RECORDER, str(path)], stdout=subprocess.PIPE, text=True
    )
    try:
        first = process.stdout.readline()
        assert float(first) >= 0, first
        time.sleep(1.5)
        os.kill(process.pid, signal.SIGKILL)
        printed = process.stdout.read().split()  # every tick up to the kill
        process.wait(timeout=10)
    finally:
        process.kill()
    queued_last = float(printed[-1])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TruncatedRowWarning)  # a cut last row is allowed
        recording = read_recording(path)
    assert queued_last > 1.0
    assert recording.times[-1] >= queued_last - 0.1  # at most the last 100 ms lost
    rows_per_s = len(recording.times) / recording.duration
    assert 50 < rows_per_s < 120  # one row per tick, from the start
    assert FLUSH_S < 0.1


def test_puppet_record_reads_the_measured_pose_for_its_duration(tmp_path, capsys):
    path = tmp_path / "measured.csv"
    assert main(["record", "--port", "sim", "-o", str(path), "--duration", "0.5"]) == 0
    assert f"wrote {path}:" in capsys.readouterr().out
    recording = read_recording(path)
    assert recording.source == "measured" and recording.rate_hz == 50
    assert 15 <= len(recording.times) <= 27 and recording.duration <= 0.5 + 1e-6


def test_record_follows_a_joint_moved_by_hand_and_sends_no_goal(tmp_path):
    import threading

    import puppet
    from puppet.app.perform_cli import _record_rows

    description = puppet.load("marionette")
    bus = puppet.sim_bus(description)
    chain, _ = puppet.open_chain(description, "sim", bus=bus)
    spec = description.servo("l_elbow")
    elbow = bus.servo(spec.id)
    stop = threading.Event()

    def hand():
        start = elbow.read(132, 4)
        for k in range(40):
            elbow.move_by_hand(start - 10 * k)
            time.sleep(0.01)

    with chain:
        chain.connect(configure=False)
        chain.torque(False)
        for servo in bus.servos:
            servo.received.clear()
        mover = threading.Thread(target=hand)
        path = tmp_path / "by_hand.csv"
        with RecordingWriter(path, "marionette", chain.joints, rate_hz=100, source="measured") as w:
            mover.start()
            _record_rows(chain, w, 100, 0.6, stop)
        mover.join()
    recording = read_recording(path)
    moved = recording.column("l_elbow")
    assert moved[0] - moved[-1] == pytest.approx(390 * spec.servo.rad_per_tick, abs=0.01)
    assert np.ptp(recording.column("r_elbow")) == 0
    assert not any(servo.received for servo in bus.servos)  # it only reads


def _take(tmp_path):
    path = tmp_path / "take.csv"
    with RecordingWriter(path, "marionette", JOINTS, rate_hz=100, force=True) as writer:
        for k in range(6):
            if k == 2:
                from puppet.control import commands as cmd

                writer.write_command(0.02, cmd.Drag.of("l_hand", [0.0, 0.1, 0.2]))
            writer.write(0.01 * k, [0.1 * k, -0.2])
    return path


@settings(
    max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    edits=st.lists(
        st.tuples(st.floats(0, 1), st.integers(0, 3), st.sampled_from(list(",#\n.-e9xn :{}"))),
        min_size=1,
        max_size=4,
    )
)
def test_any_damage_is_read_or_refused_in_one_line_never_a_crash(tmp_path, edits):
    """Random cuts, deletions and insertions: read_recording parses, warns about a cut
    last row, or raises RecordingError; nothing else, and NaN never gets through."""
    text = _take(tmp_path).read_text()
    for where, how, char in edits:
        at = int(where * len(text))
        if how == 0:
            text = text[:at]  # a crash
        elif how == 1:
            text = text[:at] + text[at + 1 :]
        else:
            text = text[:at] + char + text[at:]
    damaged = tmp_path / "damaged.csv"
    damaged.write_text(text)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TruncatedRowWarning)
        try:
            recording = read_recording(damaged)
        except RecordingError as error:
            assert "\n" not in str(error) and str(damaged) in str(error)
            return
    assert np.all(np.isfinite(recording.angles)) and np.all(np.diff(recording.times) > 0)
    assert recording.angles.shape[1] == len(recording.joints)


def test_play_and_plot_take_a_file_cut_by_a_crash_with_one_warning_line(tmp_path, capsys):
    path = tmp_path / "cut.csv"
    times = np.arange(0, 0.5, 0.01)
    with RecordingWriter(path, "marionette", ("jaw",), rate_hz=100) as writer:
        for t in times:
            writer.write(t, [t / 2])
    path.write_text(path.read_text()[:-4])  # the crash cut the last row
    assert main(["plot", str(path), "-o", str(tmp_path / "cut.png")]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "warning" in err[0] and "the last row was cut short" in err[0]
    assert main(["play", str(path), "--port", "sim"]) == 0
    err = [line for line in capsys.readouterr().err.splitlines() if "warning" in line]
    assert len(err) == 1


def test_puppet_record_killed_with_sigkill_keeps_all_but_the_last_100_ms(tmp_path):
    path = tmp_path / "measured.csv"
    process = subprocess.Popen(
        [sys.executable, "-m", "puppet.app.cli", "record", "--port", "sim", "-o", str(path)],
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert process.stderr.readline().startswith("recording marionette")
        began = time.monotonic()  # no earlier than the child's time 0
        time.sleep(1.5)
        os.kill(process.pid, signal.SIGKILL)
        ran = time.monotonic() - began  # no longer than the child ran
        process.wait(timeout=10)
    finally:
        process.kill()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TruncatedRowWarning)
        recording = read_recording(path)
    assert recording.source == "measured"
    assert recording.times[-1] >= ran - 0.1
