"""Every refusal the e-Manual lists returns its error and leaves the servo unchanged."""

from __future__ import annotations

import dynamixel_sdk as dxl
import pytest

import sim

from .conftest import OK, P1_MODELS, X_MODELS, open_port

RANGE, LENGTH, LIMIT, ACCESS, CRC = 4, 5, 6, 7, 3


def writable(servo: sim.SimServo) -> dict[str, int]:
    return {name: item.value for name, item in servo.control_table.items() if item.access == "RW"}


@pytest.fixture(params=X_MODELS)
def x_bus(request) -> sim.SimBus:
    return sim.SimBus(
        [
            sim.SimServo(
                1, request.param, min_position_limit=1000, max_position_limit=3000, torque_enable=1
            )
        ]
    )


def refused(bus, call, error):
    servo = bus.servo(1)
    before = writable(servo)
    received = len(servo.received)
    result = call(open_port(bus))
    assert result == (OK, error)
    assert writable(servo) == before
    assert len(servo.received) == received


def test_value_out_of_range(x_bus, ph2):
    refused(x_bus, lambda port: ph2.write1ByteTxRx(port, 1, 68, 3), RANGE)  # Status Return Level


def test_goal_outside_position_limits_is_refused_and_does_not_move(x_bus, ph2):
    refused(x_bus, lambda port: ph2.write4ByteTxRx(port, 1, 116, 3001), LIMIT)
    x_bus.advance(2.0)
    assert x_bus.servo(1).control_table["present_position"].value == 2048


def test_goal_velocity_beyond_velocity_limit(x_bus, ph2):
    limit = x_bus.servo(1).control_table["velocity_limit"].value
    refused(x_bus, lambda port: ph2.write4ByteTxRx(port, 1, 104, limit + 1), LIMIT)


def test_eeprom_write_while_torque_is_on(x_bus, ph2):
    refused(x_bus, lambda port: ph2.write4ByteTxRx(port, 1, 48, 3500), ACCESS)


def test_read_only_item(x_bus, ph2):
    refused(x_bus, lambda port: ph2.write4ByteTxRx(port, 1, 132, 100), ACCESS)


def test_reserved_address(x_bus, ph2):
    refused(x_bus, lambda port: ph2.write1ByteTxRx(port, 1, 14, 1), ACCESS)


def test_one_bad_item_refuses_the_whole_write(x_bus, ph2):
    data = [*(10).to_bytes(4, "little"), *(40000).to_bytes(4, "little")]  # accel ok, velocity not
    refused(x_bus, lambda port: ph2.writeTxRx(port, 1, 108, 8, data), RANGE)


def test_bad_crc_gets_a_crc_error_status(x_bus, ph2):
    def call(port):
        packet = [0xFF, 0xFF, 0xFD, 0x00, 1, 6, 0, 0x03, 65, 0, 1, 0x00, 0x00]  # wrong CRC
        port.writePort(bytes(packet))
        port.setPacketTimeout(11)
        status, result = ph2.rxPacket(port, False)
        return result, status[8]

    refused(x_bus, call, CRC)


def test_read_with_a_wrong_parameter_count(x_bus, ph2):
    packet = [0xFF, 0xFF, 0xFD, 0x00, 1, 6, 0, 0x02, 132, 0, 4, 0, 0]  # 3 params, not 4
    _, result, error = ph2.txRxPacket(open_port(x_bus), packet)
    assert (result, error) == (OK, LENGTH)


def test_status_return_level(ph2):
    bus = sim.SimBus(
        [sim.SimServo(1, status_return_level=0), sim.SimServo(2, status_return_level=1)]
    )
    port = open_port(bus)
    assert ph2.ping(port, 1)[1] == OK  # ping always answers
    assert ph2.read1ByteTxRx(port, 1, 65)[1] == dxl.COMM_RX_TIMEOUT
    assert ph2.write1ByteTxRx(port, 1, 65, 1)[0] == dxl.COMM_RX_TIMEOUT
    assert bus.servo(1).control_table["led"].value == 1  # done, just not answered
    assert ph2.read1ByteTxRx(port, 2, 65) == (0, OK, 0)
    assert ph2.write1ByteTxRx(port, 2, 65, 1)[0] == dxl.COMM_RX_TIMEOUT


def test_return_delay_time_is_honoured(ph2):
    bus = sim.SimBus([sim.SimServo(1, return_delay_time=0), sim.SimServo(2)])
    port = open_port(bus)
    elapsed = []
    for id_ in (1, 2):
        start = bus.now()
        assert ph2.ping(port, id_)[1] == OK
        elapsed.append(bus.now() - start)
    assert elapsed[1] - elapsed[0] == pytest.approx(250 * 2e-6, abs=1e-9)
    assert elapsed[0] == pytest.approx((10 + 14) * 10e-6, abs=1e-9)  # bytes at 1 Mbps


@pytest.mark.parametrize("instruction", [0x03, 0x04, 0x05, 0x08])
def test_broadcast_gets_no_reply_except_where_the_manual_says(instruction, ph2):
    bus = sim.SimBus([sim.SimServo(i) for i in (1, 2)])
    port = open_port(bus)
    params = [65, 0, 1] if instruction in (0x03, 0x04) else []
    packet = [0xFF, 0xFF, 0xFD, 0x00, 0xFE, len(params) + 3, 0, instruction, *params, 0, 0]
    assert ph2.txRxPacket(port, packet)[1] == OK
    assert bus.next_arrival() is None and bus.in_waiting == 0


# ---- Protocol 1.0 ---------------------------------------------------------------------


@pytest.fixture(params=P1_MODELS)
def p1_bus(request) -> sim.SimBus:
    return sim.SimBus(
        [
            sim.SimServo(
                1,
                request.param,
                cw_angle_limit=100,
                ccw_angle_limit=900,
                goal_position=500,
                present_position=500,
                torque_enable=1,
            )
        ],
        protocol=1.0,
    )


def test_p1_value_out_of_range(p1_bus, ph1):
    refused(p1_bus, lambda port: ph1.write2ByteTxRx(port, 1, 34, 2000), 0x08)


def test_p1_goal_outside_angle_limits(p1_bus, ph1):
    refused(p1_bus, lambda port: ph1.write2ByteTxRx(port, 1, 30, 950), 0x02)
    p1_bus.advance(2.0)
    assert p1_bus.servo(1).control_table["present_position"].value == 500


def test_p1_read_only_and_locked_eeprom(p1_bus, ph1):
    refused(p1_bus, lambda port: ph1.write2ByteTxRx(port, 1, 36, 10), 0x08)
    port = open_port(p1_bus)
    assert ph1.write1ByteTxRx(port, 1, 47, 1) == (OK, 0)  # Lock
    refused(p1_bus, lambda port: ph1.write1ByteTxRx(port, 1, 5, 0), 0x08)


def test_p1_bad_checksum(p1_bus, ph1):
    def call(port):
        port.writePort(bytes([0xFF, 0xFF, 1, 4, 0x03, 25, 1, 0x00]))
        port.setPacketTimeout(6)
        status, result = ph1.rxPacket(port)
        return result, status[4]

    refused(p1_bus, call, 0x10)


def test_protocol2_refuses_a_write_of_part_of_an_item_with_data_length_error(ph2):
    """The e-Manual's example of error 0x05: two bytes of the 4-byte Goal Position."""
    bus = sim.SimBus([sim.SimServo(1, goal_position=2048)])
    port = open_port(bus)
    assert ph2.write1ByteTxRx(port, 1, 64, 1)[0] == OK  # torque on, so goals count
    result, error = ph2.write2ByteTxRx(port, 1, 116, 100)
    assert result == OK and error == 5
    assert bus.servo(1).control_table["goal_position"].value == 2048  # unchanged
    assert ph2.write2ByteTxRx(port, 1, 118, 0)[1] == 5  # its upper half: refused too
    assert ph2.write4ByteTxRx(port, 1, 116, 100)[1] == 0  # the whole item: accepted


def test_protocol1_keeps_accepting_a_low_byte_write_as_its_e_manual_allows(ph1):
    bus = sim.SimBus([sim.SimServo(1, "AX-12A")], protocol=1.0)
    port = open_port(bus)
    result, error = ph1.write1ByteTxRx(port, 1, 30, 100)  # Goal Position's low byte
    assert result == OK and error == 0
