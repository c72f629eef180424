"""`puppet setup` through a real pty, against the simulated bus served on another pty:
factory-fresh servos (ID 1, 57600 bps) plugged in one at a time as each prompt asks,
with the mistakes a builder makes (two at once, the wrong model), then
`puppet pose` reading the whole puppet."""

from __future__ import annotations

import os
import pty
import select
import signal
import subprocess
import sys
import time

import pytest

import puppet
import sim

from .test_cli import cli

FACTORY_BAUD = 1  # the Baud Rate item's value for 57600 bps on an X-series servo
PUPPET = [sys.executable, "-m", "puppet.app.cli"]


class Session:
    """`puppet setup arm7` in a child on a pty, and the bus it sets up."""

    def __init__(self, bus: sim.SimBus, path: str, *extra: str) -> None:
        self.bus = bus
        self.master, slave = pty.openpty()
        self.child = subprocess.Popen(
            [*PUPPET, "setup", "arm7", "--port", path, *extra],
            stdin=slave, stdout=slave, stderr=slave, close_fds=True,
        )  # fmt: skip
        os.close(slave)
        self.text = ""

    def until(self, words: str, timeout: float = 60.0) -> str:
        """The output up to and including `words` (and the rest of that line)."""
        deadline = time.monotonic() + timeout
        while words not in self.text:
            if time.monotonic() > deadline:
                raise AssertionError(f"no {words!r} in: {self.text[-2000:]}")
            ready, _, _ = select.select([self.master], [], [], 0.1)
            if ready:
                try:
                    self.text += os.read(self.master, 4096).decode("utf-8", "replace")
                except OSError:
                    break
        head, _, tail = self.text.partition(words)
        line, newline, rest = tail.partition("\n")
        self.text = rest if newline else ""
        return head + words + line

    def enter(self) -> None:
        os.write(self.master, b"\n")

    def plug(self, model: str) -> sim.SimServo:
        servo = sim.SimServo(1, model, baud_rate=FACTORY_BAUD)
        self.bus.add(servo)
        time.sleep(0.2)  # it boots
        return servo

    def close(self) -> int:
        try:
            return self.child.wait(timeout=60)
        finally:
            os.close(self.master)


@pytest.fixture
def bus_on_a_pty():
    bus = sim.SimBus([], baudrate=57600, clock="real")
    with bus.serve_pty() as path:
        yield bus, path


def test_setup_gives_each_new_servo_its_id_and_baud_rate_then_pose_reads_them_all(bus_on_a_pty):
    bus, path = bus_on_a_pty
    arm7 = puppet.load("arm7")
    done_before = arm7.servos[4:]  # set up in an earlier run: at their IDs, 1 Mbps
    for spec in done_before:
        bus.add(sim.SimServo(spec.id, spec.model, baud_rate=3))
    time.sleep(0.2)
    session = Session(bus, path)
    for k, spec in enumerate(arm7.servos[:4]):
        session.until(f"{spec.joint}: connect its {spec.model} alone")
        if k == 1:  # two fresh servos at once: their replies collide
            extra = session.plug(spec.model)
            session.plug(spec.model)
            session.enter()
            assert "more than one servo answers at ID 1 @ 57600" in session.until("try again")
            bus.remove(extra)
            session.until(f"{spec.joint}: connect its {spec.model} alone")
            session.enter()
        elif k == 2:  # the wrong model first
            wrong = session.plug("XL430-W250")
            session.enter()
            said = session.until("try again")
            assert "is a XL430-W250, not a XL330-M288" in said
            bus.remove(wrong)
            session.until(f"{spec.joint}: connect its {spec.model} alone")
            session.plug(spec.model)
            session.enter()
        else:
            session.plug(spec.model)
            session.enter()
        line = session.until(", ok")
        assert f"{spec.joint}: ID 1 @ 57600 -> ID {spec.id} @ 1000000, ok" in line
    for spec in done_before:
        said = session.until("left as it is")
        assert f"{spec.joint}: {spec.model} already at ID {spec.id} @ 1000000" in said
    assert "all 7 servos set up" in session.until("set up:")
    assert session.close() == 0
    assert sorted(s.id for s in bus.servos) == [s.id for s in arm7.servos]
    for servo in bus.servos:
        assert servo.table.value("torque_enable") == 0  # torque off throughout
        assert servo.table.value("baud_rate") == 3  # 1 Mbps
    pose = cli("pose", "arm7", "--port", path, timeout=120)
    assert pose.returncode == 0, pose.stderr
    rows = [line for line in pose.stdout.splitlines() if "joint" in line and "ok" in line]
    assert len(rows) == 7


def test_a_servo_already_set_up_is_left_and_ctrl_c_stops_with_what_was_done(bus_on_a_pty):
    bus, path = bus_on_a_pty
    arm7 = puppet.load("arm7")
    first = arm7.servos[0]
    bus.add(sim.SimServo(first.id, first.model, baud_rate=3))  # set up in an earlier run
    time.sleep(0.2)
    session = Session(bus, path)
    assert "already at ID 1 @ 1000000, left as it is" in session.until("left as it is")
    second = arm7.servos[1]
    session.until(f"{second.joint}: connect its {second.model} alone")
    session.plug(second.model)
    session.enter()
    session.until(", ok")
    session.until(f"{arm7.servos[2].joint}: connect")
    session.child.send_signal(signal.SIGINT)
    said = session.until("not yet:")
    assert f"stopped: set up {first.joint}, {second.joint}" in said
    assert session.close() == 130


def test_setup_refuses_what_it_cannot_use(tmp_path, capsys):
    from puppet.app.cli import main

    assert main(["setup", "arm7", "--port", "sim"]) == 2
    assert "a device path" in capsys.readouterr().err
    assert main(["setup", "arm7", "--port", str(tmp_path / "ttyNOPE")]) == 2
    assert main(["setup", "arm7", "--port", "/dev/null", "--joints", "elbow9"]) == 2
    assert "elbow9" in capsys.readouterr().err
