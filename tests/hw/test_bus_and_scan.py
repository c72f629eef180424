"""hw.scan, the pty seam, port errors and the FTDI latency check."""

from __future__ import annotations

import math
import time
import warnings

import dynamixel_sdk as dxl
import pytest

import hw
import hw.bus
import sim


def test_scan_finds_servos_on_two_baud_rates_and_both_protocols():
    bus = sim.SimBus(
        [
            sim.SimServo(1, "XL330-M288", baud_rate=1),  # 57600
            sim.SimServo(2, "XM430-W350", baud_rate=3),  # 1 Mbps
            sim.SimServo(5, "XL430-W250", baud_rate=3, protocol_type=1),
            sim.SimServo(7, "AX-12A", baud_rate=1),  # 1 Mbps in Protocol 1.0 numbering
        ]
    )
    calls = []
    found = hw.scan(
        bus.port_handler(),
        baudrates=(57600, 1_000_000),
        ids=range(10),
        progress=lambda done, total: calls.append((done, total)),
    )
    assert [(f.id, f.model, f.baudrate, f.protocol) for f in found] == [
        (1, "XL330-M288", 57600, 2.0),
        (2, "XM430-W350", 1_000_000, 2.0),
        (5, "XL430-W250", 1_000_000, 1.0),
        (7, "AX-12A", 1_000_000, 1.0),
    ]
    assert found[0].model_number == 1200 and found[0].firmware == 46
    assert found[3].firmware == 24
    assert calls[-1] == (22, 22) and [done for done, _ in calls] == list(range(1, 23))


def test_chain_over_the_pty_smoke():
    bus = sim.SimBus([sim.SimServo(i) for i in (1, 2)], clock="real")
    with bus.serve_pty() as path:
        specs = [hw.ServoSpec("a", 1, "XL330-M288"), hw.ServoSpec("b", 2, "XL330-M288")]
        with hw.ServoChain(hw.Bus(path), specs) as chain:
            chain.connect()
            chain.torque(True)
            sent = chain.write_angles([0.01, -0.01])
            assert chain.read_angles() == pytest.approx([0.0, 0.0], abs=0.02)
            assert not any(math.isnan(angle) for angle in sent)
        deadline = time.monotonic() + 10  # the pty thread handles the last bytes on its own
        while any(s.control_table["torque_enable"].value for s in bus.servos):
            assert time.monotonic() < deadline, "torque-off never reached the servos"
            time.sleep(0.01)


def test_a_device_port_waits_for_status_packets_instead_of_spinning():
    """hw opens a device path with a WaitingPortHandler: a read that finds the port
    empty waits for its next byte, where the SDK's own PortHandler reads the empty
    port in a loop for the whole wire time. Counted in reads of the serial port
    per sync read of three servos (one fast sync read status packet, 2.6 ms of
    wire at 57600 bps), through a real pty, both ports on the same servos; the
    angles read are the same."""
    bus = sim.SimBus([sim.SimServo(i, baud_rate=1) for i in (1, 2, 3)], clock="real")
    specs = [hw.ServoSpec(f"j{i}", i, "XL330-M288") for i in (1, 2, 3)]
    reads, angles, kinds = {}, {}, {}
    with bus.serve_pty() as path:
        for name, port in (("waiting", path), ("sdk", dxl.PortHandler(path))):
            chain = hw.ServoChain(hw.Bus(port, baudrate=57600), specs)
            chain.connect()
            kinds[name] = type(chain.bus.port)
            serial_port, count = chain.bus.port.ser, [0]
            read = serial_port.read

            def counted(size=1, read=read, count=count):
                count[0] += 1
                return read(size)

            serial_port.read = counted
            for _ in range(10):
                angles[name] = chain.read_angles()
            reads[name] = count[0] / 10
            chain.close()
    assert kinds == {"waiting": hw.WaitingPortHandler, "sdk": dxl.PortHandler}
    assert reads["waiting"] <= 8
    assert reads["sdk"] >= 5 * reads["waiting"], reads
    assert angles["waiting"] == pytest.approx(angles["sdk"], abs=1e-3)


def test_a_port_that_does_not_exist_is_one_clear_sentence():
    with pytest.raises(hw.BusError, match=r"cannot open /dev/ttyNOPE0: no such port"):
        hw.Bus("/dev/ttyNOPE0").open()


def test_permission_denied_says_how_to_fix_it():
    error = hw.bus.open_error("/dev/ttyUSB0", PermissionError(13, "Permission denied"))
    assert "no permission to open /dev/ttyUSB0" in str(error) and "dialout" in str(error)


def test_nothing_answering_at_this_baud_names_port_id_and_baud():
    bus = sim.SimBus([sim.SimServo(1, baud_rate=1)])  # at 57600
    chain = hw.ServoChain(hw.Bus(bus.port_handler()), [hw.ServoSpec("neck", 1, "XL330-M288")])
    with pytest.raises(hw.BusError, match=r"ID 1 \(joint 'neck'\) on sim at 1000000 bps"):
        chain.connect()


def test_latency_timer_warning_and_reply_timeouts_from_the_wire(tmp_path, monkeypatch):
    """The reply timeout is the bytes at the baud rate, 0.6 ms a reply and twice the
    adapter's latency timer, not the SDK's fixed 34 ms."""
    monkeypatch.setattr(hw.bus, "SYSFS_USB_SERIAL", tmp_path)
    bus = sim.SimBus([sim.SimServo(1)], clock="real")
    with bus.serve_pty() as path:
        timer = tmp_path / path.rsplit("/", 1)[1] / "latency_timer"
        timer.parent.mkdir()
        timer.write_text("16\n")
        with pytest.warns(UserWarning, match="latency timer is 16 ms.*echo 1 | sudo tee"):
            port = hw.Bus(path)
            port.open()
        port.port.setPacketTimeout(11)
        assert port.port.packet_timeout == pytest.approx(11 * 0.01 + 0.6 + 2 * 16)
        # Pinged here, with 32 ms to spare: the 1 ms timer below leaves a pty served by a
        # thread of this process too little time on a loaded machine.
        assert port.ping(1) == 1200
        port.close()
        timer.write_text("1\n")
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            port = hw.Bus(path)
            port.open()
        port.port.setPacketTimeout(11 * 12)  # a sync read of 12 servos' status packets
        assert port.port.packet_timeout == pytest.approx(132 * 0.01 + 12 * 0.6 + 2 * 1)
        assert hw.bus.adapter_latency_ms("/dev/pts/999") == hw.bus.PTY_LATENCY_MS
        port.close()
    assert dxl.port_handler.LATENCY_TIMER == 16  # the SDK's global is left alone


def test_a_lost_reply_costs_a_short_timeout_not_the_sdks_34_ms():
    bus = sim.SimBus([sim.SimServo(1)])
    port = hw.Bus(bus.port_handler())
    port.open()
    start = bus.now()
    assert port.ping(7) is None
    assert (bus.now() - start) * 1000 < 4.0  # 10 + 11 bytes, 0.6 ms, 2 x 1 ms


def test_a_port_that_goes_away_mid_run_is_a_bus_error():
    bus = sim.SimBus([sim.SimServo(1)], clock="real")
    with bus.serve_pty() as path:
        chain = hw.ServoChain(hw.Bus(path), [hw.ServoSpec("a", 1, "XL330-M288")])
        chain.connect()
    # the pty's other end is gone now, as when a USB adapter is pulled out
    with pytest.raises(hw.BusError, match=f"{path} failed: .*still plugged in"):
        for _ in range(3):
            chain.write_angles([0.0])
            chain.read_angles()
    chain.close()  # still safe


@pytest.mark.parametrize("protocol", [2.0, 1.0])
def test_corrupted_traffic_never_yields_a_wrong_value(protocol):
    """A corrupted request earns a CRC-error status with no data; the SDK's readTxRx and
    ping would read its CRC bytes as the value. hw must answer None, or the truth."""
    model = "XL330-M288" if protocol == 2.0 else "AX-12A"
    servo = sim.SimServo(3, model, return_delay_time=123)
    bus = sim.SimBus([servo], protocol=protocol, faults=sim.Faults(corrupt=0.3, seed=5))
    port = hw.Bus(bus.port_handler(), protocol=protocol)
    port.open()
    address = 9 if protocol == 2.0 else 5  # Return Delay Time
    number = 1200 if protocol == 2.0 else 12
    answers = {"read": set(), "ping": set()}
    for _ in range(300):
        status = port.read_at(3, address, 1)
        answers["read"].add(None if status is None else status.value())
        answers["ping"].add(port.ping(3))
    assert answers == {"read": {None, 123}, "ping": {None, number}}
