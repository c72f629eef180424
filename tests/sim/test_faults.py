"""Telemetry, hardware errors, the Bus Watchdog and bus faults, through the SDK."""

from __future__ import annotations

import dynamixel_sdk as dxl
import pytest

import sim

from .conftest import OK, open_port, signed

ALERT, RESULT_FAIL, RANGE = 0x80, 1, 4


def torque_on_at(bus, port, ph2, goal=None, id_=1):
    assert ph2.write1ByteTxRx(port, id_, 64, 1)[0] == OK
    if goal is not None:
        ph2.write4ByteTxRx(port, id_, 116, goal)


def test_current_grows_with_acceleration_and_with_external_load(ph2):
    bus = sim.SimBus([sim.SimServo(1, profile_acceleration=200, profile_velocity=300)])
    port = open_port(bus)
    torque_on_at(bus, port, ph2, goal=4000)
    bus.advance(0.01)
    accelerating = signed(ph2.read2ByteTxRx(port, 1, 126)[0], 16)
    bus.advance(3.0)
    resting = signed(ph2.read2ByteTxRx(port, 1, 126)[0], 16)
    bus.servo(1).external_load = 0.3  # pulls toward higher positions, 30 % of stall torque
    bus.advance(0.1)
    loaded = signed(ph2.read2ByteTxRx(port, 1, 126)[0], 16)
    assert accelerating > 50 and resting == 0
    assert loaded == pytest.approx(-0.3 * 1470, abs=2)  # mA: the motor pushes back


def test_temperature_rises_with_sustained_load_and_cools_without(ph2):
    bus = sim.SimBus([sim.SimServo(1)])
    port = open_port(bus)
    torque_on_at(bus, port, ph2)
    bus.servo(1).external_load = 0.8
    bus.advance(120.0)
    hot = ph2.read1ByteTxRx(port, 1, 146)[0]
    bus.servo(1).external_load = 0.0
    bus.advance(300.0)
    cooled = ph2.read1ByteTxRx(port, 1, 146)[0]
    assert hot > 55 and cooled < 27


def test_overload_sets_alert_on_every_status_cuts_torque_and_only_reboot_clears(ph2):
    bus = sim.SimBus([sim.SimServo(1), sim.SimServo(2)])
    port = open_port(bus)
    torque_on_at(bus, port, ph2)
    bus.servo(1).external_load = 1.5  # more than the stall torque
    bus.advance(0.5)
    assert ph2.ping(port, 1)[2] == 0  # not yet: an overload must be sustained
    bus.advance(1.0)
    assert ph2.ping(port, 1)[2] == ALERT
    assert ph2.read1ByteTxRx(port, 1, 70) == (0x20, OK, ALERT)  # Hardware Error: overload
    assert ph2.read1ByteTxRx(port, 1, 64) == (0, OK, ALERT)  # torque cut
    assert ph2.write1ByteTxRx(port, 1, 64, 1) == (OK, ALERT | RESULT_FAIL)
    assert ph2.ping(port, 2)[2] == 0  # the neighbour is fine
    bus.servo(1).external_load = 0.0
    assert ph2.reboot(port, 1) == (OK, ALERT)
    bus.advance(0.1)
    assert ph2.read1ByteTxRx(port, 1, 70) == (0, OK, 0)
    assert ph2.write1ByteTxRx(port, 1, 64, 1) == (OK, 0)


@pytest.mark.parametrize(
    ("fault", "bit"), [("overload", 0x20), ("overheating", 0x04), ("electrical_shock", 0x10)]
)
def test_injected_faults_latch_under_the_default_shutdown_mask(fault, bit, ph2):
    bus = sim.SimBus([sim.SimServo(1, "XL430-W250")])
    port = open_port(bus)
    torque_on_at(bus, port, ph2)
    bus.servo(1).inject(fault, duration=1.2)
    if fault == "overload":
        bus.advance(1.1)  # felt only after the overload time, driving against it
    assert ph2.read1ByteTxRx(port, 1, 70) == (bit, OK, ALERT)
    assert ph2.read1ByteTxRx(port, 1, 64)[0] == 0
    bus.advance(20.0)  # over: it has cooled down or ended
    ph2.reboot(port, 1)
    bus.advance(0.1)
    assert ph2.read1ByteTxRx(port, 1, 70) == (0, OK, 0)


def test_a_fault_outside_the_shutdown_mask_does_not_latch(ph2):
    bus = sim.SimBus([sim.SimServo(1, "XL430-W250"), sim.SimServo(2, "XL330-M288")])
    port = open_port(bus)
    for id_ in (1, 2):
        torque_on_at(bus, port, ph2, id_=id_)
        bus.servo(id_).inject("voltage")
    assert ph2.read1ByteTxRx(port, 1, 70) == (0, OK, 0)  # XL430 default Shutdown 52
    assert ph2.read1ByteTxRx(port, 2, 70) == (0x01, OK, ALERT)  # XL330 default 53
    assert ph2.read2ByteTxRx(port, 1, 144)[0] > 140  # over the Max Voltage Limit


def test_protocol_1_overload_bit_and_torque_re_enable(ph1):
    bus = sim.SimBus([sim.SimServo(1, "AX-12A")], protocol=1.0)
    port = open_port(bus)
    ph1.write1ByteTxRx(port, 1, 24, 1)
    bus.servo(1).inject("overload", duration=1.2)
    bus.advance(1.1)  # driving against it for the overload time
    assert ph1.ping(port, 1)[2] == 0x20
    assert ph1.read1ByteTxRx(port, 1, 24) == (0, OK, 0x20)
    bus.advance(0.2)
    assert ph1.write1ByteTxRx(port, 1, 24, 1) == (OK, 0)  # no reboot in 1.0: torque back on
    assert ph1.ping(port, 1)[2] == 0


def test_bus_watchdog_trips_stops_and_refuses_goals_until_cleared(ph2):
    bus = sim.SimBus([sim.SimServo(1, profile_velocity=50)])
    port = open_port(bus)
    ph2.write1ByteTxRx(port, 1, 98, 5)  # 100 ms
    torque_on_at(bus, port, ph2, goal=4000)
    bus.advance(0.05)
    assert ph2.read1ByteTxRx(port, 1, 98)[0] == 5
    bus.advance(0.2)  # silence on the bus
    assert ph2.read1ByteTxRx(port, 1, 98)[0] == 0xFF  # -1: tripped
    stopped = ph2.read4ByteTxRx(port, 1, 132)[0]
    assert ph2.write4ByteTxRx(port, 1, 116, 3000) == (OK, RANGE)
    bus.advance(1.0)
    assert ph2.read4ByteTxRx(port, 1, 132)[0] == pytest.approx(stopped, abs=30)
    assert ph2.read1ByteTxRx(port, 1, 64)[0] == 1  # torque stays on
    assert ph2.write1ByteTxRx(port, 1, 98, 0) == (OK, 0)
    assert ph2.write4ByteTxRx(port, 1, 116, 3000) == (OK, 0)


@pytest.mark.parametrize("ids", [[1, 2], [4, 1, 2], [1, 4, 2]])
def test_every_servo_that_hears_a_fast_sync_read_restarts_its_bus_watchdog(ph2, ids):
    """Past where the chain breaks (ID 4: nobody) and outside it (servo 3) too."""
    bus = sim.SimBus([sim.SimServo(i, bus_watchdog=5, torque_enable=1) for i in (1, 2, 3)])
    port = open_port(bus)
    read = dxl.GroupSyncRead(port, ph2, 132, 4)
    for i in ids:
        read.addParam(i)
    for _ in range(10):
        bus.advance(0.06)  # more than half of the 100 ms each time: silence would trip it
        read.fastSyncRead()
    assert [bus.servo(i).read(98, 1) for i in (1, 2, 3)] == [5, 5, 5]


def test_a_silent_servo_breaks_the_group_read_and_comes_back(ph2):
    bus = sim.SimBus([sim.SimServo(i) for i in (1, 2, 3)])
    port = open_port(bus)
    read = dxl.GroupSyncRead(port, ph2, 132, 4)
    for i in (1, 2, 3):
        read.addParam(i)
    bus.servo(2).inject("silent", duration=0.5)
    assert read.txRxPacket() != OK
    assert not read.isAvailable(1, 132, 4)  # the SDK's sharp edge: all IDs lost
    assert ph2.ping(port, 3)[1] == OK
    bus.advance(0.5)
    assert read.txRxPacket() == OK


def test_unplugged_servo_answers_again_powered_up_afresh(ph2):
    bus = sim.SimBus([sim.SimServo(i) for i in (1, 2)])
    port = open_port(bus)
    torque_on_at(bus, port, ph2, id_=2)
    servo = bus.remove(2)
    assert ph2.ping(port, 2)[1] == dxl.COMM_RX_TIMEOUT
    bus.add(servo)
    bus.advance(0.1)
    assert ph2.read1ByteTxRx(port, 2, 64) == (0, OK, 0)


def test_missing_servo_jumps_the_virtual_clock_to_the_sdk_timeout(ph2):
    bus = sim.SimBus([sim.SimServo(1)])
    port = open_port(bus)
    reads = []
    original = port.readPort
    port.readPort = lambda n: reads.append(n) or original(n)
    start = bus.now()
    assert ph2.ping(port, 7)[1] == dxl.COMM_RX_TIMEOUT
    timeout_ms = 11 * 0.01 + dxl.port_handler.LATENCY_TIMER * 2 + 2  # the SDK's formula
    sending_ms = 10 * 0.01  # the ping's 10 bytes at 1 Mbps
    assert (bus.now() - start) * 1000 == pytest.approx(sending_ms + timeout_ms, abs=0.002)
    assert len(reads) <= 3  # jumped, did not spin


def test_inter_byte_gap_discards_a_packet(ph2):
    bus = sim.SimBus([sim.SimServo(1)])
    port = open_port(bus)
    ping = bytes.fromhex("FF FF FD 00 01 03 00 01 19 4E")
    for gap, answered in ((0.001, True), (0.002, False)):
        port.clearPort()
        port.writePort(ping[:5])
        bus.advance(gap)
        port.writePort(ping[5:])
        bus.advance(0.01)
        assert (port.getBytesAvailable() == 14) == answered


def seeded_run(faults: sim.Faults) -> list[int]:
    bus = sim.SimBus([sim.SimServo(1)], faults=faults)
    port = open_port(bus)
    handler = dxl.PacketHandler(2.0)
    results = []
    for _ in range(200):
        try:
            results.append(handler.read4ByteTxRx(port, 1, 132)[1])
        except IndexError:  # a CRC-error status has no data, and the SDK indexes it anyway
            results.append(dxl.COMM_RX_CORRUPT)
    return results


@pytest.mark.parametrize("kind", ["loss", "corrupt", "delay_jitter"])
def test_bus_faults_are_seeded_and_reproducible(kind):
    value = 0.05 if kind == "delay_jitter" else 0.2
    first = seeded_run(sim.Faults(**{kind: value}, seed=3))
    assert first == seeded_run(sim.Faults(**{kind: value}, seed=3))
    assert first != seeded_run(sim.Faults(**{kind: value}, seed=4))
    failures = sum(result != OK for result in first)
    assert 10 < failures < 190
    assert seeded_run(sim.Faults(seed=3)).count(OK) == 200


def test_two_servos_on_one_id_both_act_and_their_answers_collide(ph2):
    bus = sim.SimBus([sim.SimServo(1), sim.SimServo(2)])
    port = open_port(bus)
    ph2.write1ByteTxOnly(port, 2, 7, 1)  # ID 2 becomes 1: two servos at ID 1
    bus.advance(0.01)
    _, result, _ = ph2.ping(port, 1)
    assert result == dxl.COMM_RX_CORRUPT  # identical packets, but never bit-aligned
    ph2.write1ByteTxOnly(port, 1, 65, 1)  # LED on: both hear it and act
    bus.advance(0.01)
    assert [s.control_table["led"].value for s in bus.servos] == [1, 1]
    assert ph2.ping(port, 2)[1] == dxl.COMM_RX_TIMEOUT


def test_a_fast_sync_read_too_long_for_any_reply_is_silent_and_the_bus_serves_on(ph2):
    """0x8000 bytes from each of two servos: no length field can declare the reply."""
    bus = sim.SimBus([sim.SimServo(1), sim.SimServo(2)])
    port = open_port(bus)
    port.writePort(list(bytes.fromhex("ff ff fd 00 fe 09 00 8a 00 00 00 80 01 02 c0 48")))
    bus.advance(0.05)
    assert not port.readPort(100)
    assert ph2.ping(port, 1)[1] == OK and ph2.ping(port, 2)[1] == OK


def test_an_overload_needs_torque_on_so_a_reboot_clears_it_and_it_trips_again(ph2):
    """Hardware Error Status is RAM: a reboot clears it, and an overload is only felt
    while the motor drives against the load; the encoder and voltage always are."""
    bus = sim.SimBus([sim.SimServo(1)])
    port = open_port(bus)
    torque_on_at(bus, port, ph2)
    bus.servo(1).inject("overload")  # a load the horn cannot move, for good
    bus.advance(0.5)
    assert ph2.read1ByteTxRx(port, 1, 70)[0] == 0  # not yet: under the overload time
    bus.advance(0.6)
    assert ph2.read1ByteTxRx(port, 1, 70)[0] == 0x20
    assert ph2.read1ByteTxRx(port, 1, 64)[0] == 0  # shut down
    ph2.reboot(port, 1)
    bus.advance(1.0)
    assert ph2.read1ByteTxRx(port, 1, 70) == (0, OK, 0)  # torque off: no overload
    bus.advance(5.0)
    assert ph2.read1ByteTxRx(port, 1, 70)[0] == 0  # however long torque stays off
    torque_on_at(bus, port, ph2)
    bus.advance(1.1)
    assert ph2.read1ByteTxRx(port, 1, 70)[0] == 0x20  # the load is still there: again
    bus.servo(1).recover()
    ph2.reboot(port, 1)
    bus.advance(1.0)
    bus.servo(1).inject("voltage")  # measured whatever the torque: latches at once
    assert ph2.read1ByteTxRx(port, 1, 64)[0] == 0
    assert ph2.read1ByteTxRx(port, 1, 70)[0] == 0x01
