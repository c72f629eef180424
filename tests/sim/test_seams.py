"""The pty seam, `python -m sim`, thread safety and bad input to the simulator's API."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time

import dynamixel_sdk as dxl
import pytest
import serial
from hypothesis import given, settings
from hypothesis import strategies as st

import sim

from .conftest import OK, open_port

PING_1 = bytes.fromhex("FF FF FD 00 01 03 00 01 19 4E")


def test_serial_on_the_pty_gets_the_status_packet_byte_for_byte():
    bus = sim.SimBus([sim.SimServo(1, model_number=1030, firmware_version=38)], clock="real")
    with bus.serve_pty() as path, serial.Serial(path, 1_000_000, timeout=1.0) as port:
        port.write(PING_1)
        reply = port.read(14)
    assert reply == bytes.fromhex("FF FF FD 00 01 07 00 55 00 06 04 26 65 5D")  # the e-Manual's


def test_serial_on_the_pty_sync_reads(ph2):
    bus = sim.SimBus([sim.SimServo(i, present_position=100 * i) for i in (1, 2)], clock="real")
    body = [0xFF, 0xFF, 0xFD, 0x00, 0xFE, 9, 0, 0x82, 132, 0, 4, 0, 1, 2]
    crc = ph2.updateCRC(0, body, len(body))
    with bus.serve_pty() as path, serial.Serial(path, 1_000_000, timeout=1.0) as port:
        port.write(bytes([*body, crc & 0xFF, crc >> 8]))
        replies = port.read(2 * 15)
    assert [replies[4], replies[19]] == [1, 2]
    assert [int.from_bytes(replies[at : at + 4], "little") for at in (9, 24)] == [100, 200]


def test_real_clock_servos_move_in_wall_clock_time(ph2):
    bus = sim.SimBus([sim.SimServo(1, profile_velocity=100)], clock="real")
    port = open_port(bus)
    ph2.write1ByteTxRx(port, 1, 64, 1)
    ph2.write4ByteTxRx(port, 1, 116, 4000)
    started = bus.servo(1).received[-1][0]
    time.sleep(0.3)
    moved = ph2.read4ByteTxRx(port, 1, 132)[0] - 2048
    elapsed = bus.now() - started  # at least the 0.3 s slept
    cruise = 100 * 0.229 / 60 * 4096  # ticks/s; acceleration is unlimited
    assert elapsed >= 0.3
    assert moved == pytest.approx(min(1952, cruise * elapsed), rel=0.05)


def test_sdk_port_handler_on_the_pty_pings_and_sync_reads(ph2):
    bus = sim.SimBus([sim.SimServo(i, present_position=1000 + i) for i in (1, 2, 3)], clock="real")
    with bus.serve_pty() as path:
        port = dxl.PortHandler(path)
        assert port.openPort()
        try:
            assert ph2.ping(port, 2) == (1200, OK, 0)
            read = dxl.GroupSyncRead(port, ph2, 132, 4)
            for i in (1, 2, 3):
                read.addParam(i)
            assert read.txRxPacket() == OK
            assert [read.getData(i, 132, 4) for i in (1, 2, 3)] == [1001, 1002, 1003]
        finally:
            port.closePort()


def test_the_pty_honours_the_host_baud_rate(ph2):
    bus = sim.SimBus([sim.SimServo(1, baud_rate=1)], clock="real")  # 57600 bps
    with bus.serve_pty() as path:
        port = dxl.PortHandler(path)
        assert port.openPort()
        try:
            assert ph2.ping(port, 1)[1] == dxl.COMM_RX_TIMEOUT  # the SDK opens at 1 Mbps
            assert port.setBaudRate(57600)
            assert ph2.ping(port, 1)[1] == OK
        finally:
            port.closePort()


def test_python_m_sim_serves_until_sigint(ph2):
    process = subprocess.Popen(
        [sys.executable, "-m", "sim", "--model", "XM430-W350", "--ids", "1-3,7"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        path = process.stdout.readline().strip()
        assert os.path.exists(path)
        port = dxl.PortHandler(path)
        assert port.openPort()
        found, result = ph2.broadcastPing(port)
        port.closePort()
        assert result == OK and sorted(found) == [1, 2, 3, 7]
        assert {model for model, _ in found.values()} == {1020}
    finally:
        process.send_signal(signal.SIGINT)
        _, stderr = process.communicate(timeout=10)
    assert process.returncode == 0
    assert "Traceback" not in stderr


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--model", "XL999"], "unknown servo model 'XL999'"),
        (["--ids", "1-x"], "--ids: '1-x' is not an ID"),
        (["--ids", "250-260"], "servo ID 253 out of range 0-252"),
    ],
)
def test_python_m_sim_bad_input_is_one_line_and_exit_2(args, message):
    done = subprocess.run(
        [sys.executable, "-m", "sim", *args], capture_output=True, text=True, timeout=30
    )
    assert done.returncode == 2
    assert message in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1


def test_scan_finds_each_servo_at_its_own_baud_rate_and_protocol(ph1, ph2):
    bus = sim.SimBus(
        [
            sim.SimServo(1, baud_rate=1),
            sim.SimServo(2, baud_rate=3),
            sim.SimServo(3, "XL430-W250", baud_rate=3, protocol_type=1),
            sim.SimServo(4, "AX-12A", baud_rate=16),
        ]
    )  # 117647 bps
    port = open_port(bus)
    found = set()
    for baud in (57600, 115200, 1_000_000):
        port.setBaudRate(baud)
        for protocol, handler in ((2.0, ph2), (1.0, ph1)):
            for id_ in range(1, 6):
                if handler.ping(port, id_)[1] == OK:
                    found.add((id_, baud, protocol))
    assert found == {(1, 57600, 2.0), (2, 1_000_000, 2.0), (3, 1_000_000, 1.0), (4, 115200, 1.0)}


def test_one_thread_talks_while_another_plugs_injects_and_advances(ph2):
    bus = sim.SimBus([sim.SimServo(i) for i in range(1, 7)])
    port = open_port(bus)
    errors: list[BaseException] = []
    stop = threading.Event()

    def talk():
        try:
            write = dxl.GroupSyncWrite(port, ph2, 116, 4)
            read = dxl.GroupSyncRead(port, ph2, 132, 4)
            for i in range(1, 7):
                write.addParam(i, list((2048).to_bytes(4, "little")))
                read.addParam(i)
            while not stop.is_set():
                write.txPacket()
                if read.txRxPacket() == OK:
                    assert all(read.getData(i, 132, 4) == 2048 for i in range(1, 7))
        except BaseException as error:  # noqa: BLE001 (reported to the main thread)
            errors.append(error)

    talker = threading.Thread(target=talk)
    talker.start()
    for round_ in range(200):
        servo = bus.remove(1 + round_ % 6)
        bus.advance(0.01)
        bus.servo(1 + (round_ + 1) % 6).inject("silent", duration=0.005)
        bus.add(servo)
    stop.set()
    talker.join(timeout=30)
    assert not talker.is_alive() and not errors
    assert sorted(servo.id for servo in bus.servos) == [1, 2, 3, 4, 5, 6]


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: sim.SimServo(1, "XL999"), "unknown servo model 'XL999'"),
        (lambda: sim.SimServo(253), "servo ID 253 out of range 0-252"),
        (lambda: sim.SimServo(-1, "AX-12A"), "servo ID -1 out of range 0-253"),
        (lambda: sim.SimServo(1, goal_postion=3), "no control-table item 'goal_postion'"),
        (lambda: sim.SimBus([sim.SimServo(1), sim.SimServo(1)]).servo(1), "2 servos on the bus"),
        (lambda: sim.SimServo(1).inject("meltdown"), "unknown fault 'meltdown'"),
        (lambda: sim.Faults(loss=1.5), "Faults.loss=1.5 is not a probability"),
        (lambda: sim.SimBus(clock="sundial"), "clock 'sundial'"),
        (lambda: sim.SimBus(clock="real").advance(1.0), "advance() needs the virtual clock"),
        (lambda: sim.SimBus(protocol=3.0), "protocol 3.0 is not 1.0 or 2.0"),
        (lambda: sim.SimBus().servo(4), "no servo with ID 4"),
    ],
)
def test_bad_input_to_the_api_is_a_clear_error(make, message):
    with pytest.raises(sim.SimError, match=message.replace("(", r"\(").replace(")", r"\)")):
        make()


def test_control_table_items_say_where_and_what():
    servo = sim.SimServo(1, "XM430-W350", max_position_limit=3000)
    goal = servo.control_table["goal_position"]
    assert (goal.address, goal.size, goal.access, goal.value) == (116, 4, "RW", 2048)
    assert servo.control_table["max_position_limit"].eeprom
    assert not servo.control_table["bus_watchdog"].eeprom
    assert servo.control_table["goal_current"].range == (-1193, 1193)
    assert servo.read(116, 4) == 2048 and servo.read(0, 2) == 1020
    servo.write(116, 4, 2500)
    assert servo.received[-1] == (0.0, 2500)


@settings(max_examples=60, deadline=None)
@given(chunks=st.lists(st.binary(min_size=1, max_size=64), min_size=1, max_size=20))
def test_any_bytes_on_the_wire_leave_the_bus_working(chunks):
    """Garbage, half packets and wrong headers from any program: no exception, and
    after the servos' inter-byte timeout a proper ping is answered in both protocols."""
    servos = [sim.SimServo(1), sim.SimServo(2, "AX-12A")]
    bus = sim.SimBus(servos)
    port = open_port(bus)
    line = ("id", "baud_rate", "status_return_level")
    before = [{item: s.control_table[item].value for item in line} for s in servos]
    for chunk in chunks:
        port.writePort(chunk)
        bus.advance(0.0001)
    bus.advance(0.1)  # past any inter-byte timeout, and a reboot the garbage may have asked
    port.clearPort()
    for servo, handler, was in zip(
        servos, (dxl.PacketHandler(2.0), dxl.PacketHandler(1.0)), before, strict=True
    ):
        if {item: servo.control_table[item].value for item in line} == was:
            assert handler.ping(port, servo.id)[1] == OK  # unless a valid packet re-set it


def test_the_pty_keeps_serving_after_a_packet_the_bus_cannot_handle(monkeypatch):
    """Whatever one packet does to the simulated bus, the serving thread goes on."""
    bus = sim.SimBus([sim.SimServo(1, model_number=1030, firmware_version=38)], clock="real")
    transmit = bus.transmit
    poisoned = bytes.fromhex("ff ff fd 00 fe 09 00 8a 00 00 00 80 01 02 c0 48")

    def fragile(data, baudrate):
        if poisoned in bytes(data):
            raise ValueError("bytes must be in range(0, 256)")  # as _fast_reply once did
        transmit(data, baudrate)

    monkeypatch.setattr(bus, "transmit", fragile)
    with bus.serve_pty() as path, serial.Serial(path, 1_000_000, timeout=1.0) as port:
        port.write(poisoned)
        port.read(1)  # nothing comes back
        port.write(PING_1)
        assert len(port.read(14)) == 14


@pytest.mark.parametrize(
    "broken",
    [
        bytes.fromhex("FF FF FD 00 01 07 00 02 84"),  # a read cut short
        bytes.fromhex("FF FF FD 00 01 FF 7F"),  # a header that claims 32 KB to come
    ],
)
def test_the_pty_drops_a_partial_packet_once_the_line_has_been_quiet(broken):
    """The real-clock pty follows the servos' 1.5 ms inter-byte rule too: a ping after a
    quiet line is answered, not swallowed as the rest of the broken packet."""
    bus = sim.SimBus([sim.SimServo(1, model_number=1030, firmware_version=38)], clock="real")
    with bus.serve_pty() as path, serial.Serial(path, 1_000_000, timeout=0.5) as port:
        port.write(broken)
        time.sleep(0.01)
        answered = 0
        for _ in range(5):
            port.write(PING_1)
            answered += len(port.read(14)) == 14
    assert answered == 5
