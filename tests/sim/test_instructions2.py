"""Every Protocol 2.0 instruction on every X-series model, through dynamixel_sdk."""

from __future__ import annotations

import dynamixel_sdk as dxl
import pytest

import sim

from .conftest import OK, X_MODELS, open_port, signed

pytestmark = pytest.mark.parametrize("model", X_MODELS)

MODEL_NUMBERS = {"XL330-M288": 1200, "XL430-W250": 1060, "XM430-W350": 1020, "XC330-M288": 1240}


def make_bus(model: str, ids=(1, 2, 3), **items) -> sim.SimBus:
    return sim.SimBus([sim.SimServo(i, model, **items) for i in ids])


def test_ping_and_broadcast_ping(model, ph2):
    port = open_port(make_bus(model, ids=(1, 5, 9)))
    assert ph2.ping(port, 5) == (MODEL_NUMBERS[model], OK, 0)
    assert ph2.ping(port, 6)[1] == dxl.COMM_RX_TIMEOUT
    found, result = ph2.broadcastPing(port)
    assert result == OK
    assert found == {i: [MODEL_NUMBERS[model], 46] for i in (1, 5, 9)}


def test_read_and_write_of_each_size(model, ph2):
    port = open_port(make_bus(model))
    assert ph2.write1ByteTxRx(port, 2, 65, 1) == (OK, 0)
    assert ph2.write2ByteTxRx(port, 2, 84, 1234) == (OK, 0)
    assert ph2.write4ByteTxRx(port, 2, 112, 77) == (OK, 0)
    assert ph2.read1ByteTxRx(port, 2, 65) == (1, OK, 0)
    assert ph2.read2ByteTxRx(port, 2, 84) == (1234, OK, 0)
    assert ph2.read4ByteTxRx(port, 2, 112) == (77, OK, 0)
    assert ph2.read2ByteTxRx(port, 1, 0) == (MODEL_NUMBERS[model], OK, 0)
    assert ph2.read1ByteTxRx(port, 3, 65) == (0, OK, 0)  # the others are untouched


def test_reg_write_waits_for_action(model, ph2):
    bus = make_bus(model)
    port = open_port(bus)
    ph2.write1ByteTxRx(port, 1, 64, 1)
    assert ph2.regWriteTxRx(port, 1, 116, 4, list((2500).to_bytes(4, "little"))) == (OK, 0)
    assert ph2.read1ByteTxRx(port, 1, 69)[0] == 1  # Registered Instruction
    bus.advance(1.0)
    assert ph2.read4ByteTxRx(port, 1, 132)[0] == 2048
    assert ph2.action(port, 1) == OK
    bus.advance(1.0)
    assert ph2.read4ByteTxRx(port, 1, 132)[0] == 2500
    assert ph2.read1ByteTxRx(port, 1, 69)[0] == 0


def test_broadcast_action_moves_everyone_and_gets_no_reply(model, ph2):
    bus = make_bus(model)
    port = open_port(bus)
    for i in (1, 2, 3):
        ph2.write1ByteTxRx(port, i, 64, 1)
        ph2.regWriteTxRx(port, i, 116, 4, list((2048 + 100 * i).to_bytes(4, "little")))
    assert ph2.action(port, dxl.BROADCAST_ID) == OK
    assert bus.in_waiting == 0 and bus.next_arrival() is None
    bus.advance(1.0)
    assert [ph2.read4ByteTxRx(port, i, 132)[0] for i in (1, 2, 3)] == [2148, 2248, 2348]


def test_factory_reset_keeping_id_and_baud(model, ph2):
    port = open_port(make_bus(model, return_delay_time=0))
    ph2.write1ByteTxRx(port, 2, 65, 1)
    assert ph2.factoryReset(port, 2, 0x02) == (OK, 0)
    assert ph2.read1ByteTxRx(port, 2, 65)[1] == dxl.COMM_RX_TIMEOUT  # still booting
    port.bus.advance(0.1)
    assert ph2.read1ByteTxRx(port, 2, 65) == (0, OK, 0)
    assert ph2.read1ByteTxRx(port, 2, 9) == (250, OK, 0)  # Return Delay back to its default


def test_factory_reset_all_moves_the_servo_to_id_1_at_57600(model, ph2):
    bus = make_bus(model, ids=(7,))
    port = open_port(bus)
    assert ph2.factoryReset(port, 7, 0xFF) == (OK, 0)
    bus.advance(0.1)
    assert ph2.ping(port, 7)[1] == dxl.COMM_RX_TIMEOUT
    assert ph2.ping(port, 1)[1] == dxl.COMM_RX_TIMEOUT  # wrong baud rate now
    port.setBaudRate(57600)
    assert ph2.ping(port, 1)[1] == OK


def test_reboot_resets_ram_and_keeps_eeprom(model, ph2):
    bus = make_bus(model)
    port = open_port(bus)
    ph2.write1ByteTxRx(port, 1, 9, 20)  # EEPROM: Return Delay Time
    ph2.write1ByteTxRx(port, 1, 65, 1)  # RAM: LED
    ph2.write1ByteTxRx(port, 1, 64, 1)
    assert ph2.reboot(port, 1) == (OK, 0)
    assert ph2.ping(port, 1)[1] == dxl.COMM_RX_TIMEOUT  # booting
    bus.advance(0.1)
    assert ph2.read1ByteTxRx(port, 1, 64) == (0, OK, 0)
    assert ph2.read1ByteTxRx(port, 1, 65) == (0, OK, 0)
    assert ph2.read1ByteTxRx(port, 1, 9) == (20, OK, 0)


def test_sync_write_sync_read_and_fast_sync_read(model, ph2):
    bus = make_bus(model, ids=range(1, 7))
    port = open_port(bus)
    write = dxl.GroupSyncWrite(port, ph2, 65, 1)
    for i in range(1, 7):
        write.addParam(i, [i % 2])
    assert write.txPacket() == OK
    assert bus.in_waiting == 0 and bus.next_arrival() is None  # broadcast: no reply
    for fast in (False, True):
        read = dxl.GroupSyncRead(port, ph2, 65, 1)
        for i in range(1, 7):
            read.addParam(i)
        assert (read.fastSyncRead() if fast else read.txRxPacket()) == OK
        assert [read.getData(i, 65, 1) for i in range(1, 7)] == [1, 0, 1, 0, 1, 0]


def test_bulk_read_bulk_write_and_fast_bulk_read(model, ph2):
    bus = make_bus(model)
    port = open_port(bus)
    write = dxl.GroupBulkWrite(port, ph2)
    assert write.addParam(1, 65, 1, [1])
    assert write.addParam(2, 112, 4, list((321).to_bytes(4, "little")))
    assert write.addParam(3, 84, 2, list((999).to_bytes(2, "little")))
    assert write.txPacket() == OK
    for fast in (False, True):
        read = dxl.GroupBulkRead(port, ph2)
        read.addParam(1, 65, 1)
        read.addParam(2, 112, 4)
        read.addParam(3, 84, 2)
        assert (read.fastBulkRead() if fast else read.txRxPacket()) == OK
        assert read.getData(1, 65, 1) == 1
        assert read.getData(2, 112, 4) == 321
        assert read.getData(3, 84, 2) == 999


def test_clear_multi_turn(model, ph2):
    bus = make_bus(model, operating_mode=4)
    port = open_port(bus)
    ph2.write1ByteTxRx(port, 1, 64, 1)
    ph2.write4ByteTxRx(port, 1, 116, 2048 + 3 * 4096)
    bus.advance(5.0)
    assert ph2.read4ByteTxRx(port, 1, 132)[0] == 2048 + 3 * 4096
    ph2.write1ByteTxRx(port, 1, 64, 0)
    assert ph2.clearMultiTurn(port, 1) == (OK, 0)
    assert ph2.read4ByteTxRx(port, 1, 132)[0] == 2048


def test_unknown_instruction_gets_instruction_error(model, ph2):
    port = open_port(make_bus(model))
    packet = [0xFF, 0xFF, 0xFD, 0x00, 1, 3, 0, 0x77, 0, 0]
    _, result, error = ph2.txRxPacket(port, packet)
    assert (result, error) == (OK, 2)


def test_stuffing_in_both_directions(model, ph2):
    """-131073 is FF FF FD FF on the wire: the status packet must be stuffed, and a
    correctly stuffed write (which dynamixel-sdk 4.1 does not send) must be understood."""
    bus = make_bus(model, operating_mode=4)
    port = open_port(bus)
    body = [0xFF, 0xFF, 0xFD, 0x00, 1, 10, 0, 0x03, 116, 0, 0xFF, 0xFF, 0xFD, 0xFD, 0xFF]
    crc = ph2.updateCRC(0, body, len(body))
    port.writePort(bytes([*body, crc & 0xFF, crc >> 8]))
    port.setPacketTimeout(11)
    status, result = ph2.rxPacket(port, False)
    assert result == OK and status[8] == 0
    assert bus.servo(1).control_table["goal_position"].value == -131073
    raw = bytearray()
    ph2.readTx(port, 1, 116, 4)
    while len(raw) < 16 and not port.isPacketTimeout():
        raw += port.readPort(16 - len(raw))
    port.is_using = False  # readTx holds the port until a readRx, which we did by hand
    assert bytes(raw[9:14]) == b"\xff\xff\xfd\xfd\xff"  # stuffed on the wire
    assert raw[5] | raw[6] << 8 == 9  # LEN counts the added byte
    value, result, _ = ph2.read4ByteTxRx(port, 1, 116)
    assert result == OK and signed(value) == -131073  # and the SDK unstuffs it


def test_an_unstuffed_header_in_a_body_breaks_the_packet(model, ph2):
    """dynamixel-sdk 4.1 sends -131073 (FF FF FD FF) unstuffed: a servo takes the inner
    FF FF FD for the start of a new packet, and the write is lost."""
    bus = make_bus(model, operating_mode=4)
    port = open_port(bus)
    assert ph2.write4ByteTxRx(port, 1, 116, -131073 & 0xFFFFFFFF)[0] != OK
    assert bus.servo(1).control_table["goal_position"].value == 2048


def test_the_write_that_changes_the_id_answers_from_the_old_one(model, ph2):
    """As on a real servo (and as LeRobot's motor setup expects): the status packet of
    the write to ID comes from the old ID; the next packet needs the new one."""
    bus = make_bus(model, ids=(1,), return_delay_time=0)
    port = open_port(bus)
    assert ph2.write1ByteTxRx(port, 1, 7, 5) == (OK, 0)  # the reply, from ID 1, was taken
    assert ph2.ping(port, 1)[1] == dxl.COMM_RX_TIMEOUT
    assert ph2.ping(port, 5) == (MODEL_NUMBERS[model], OK, 0)
    assert bus.in_waiting == 0  # nothing late is left to be taken for the next answer


def test_the_write_that_changes_the_baud_rate_answers_at_the_old_one(model, ph2):
    bus = sim.SimBus([sim.SimServo(1, model)], baudrate=57600)
    port = open_port(bus, 57600)
    assert ph2.write1ByteTxRx(port, 1, 8, 3) == (OK, 0)  # 3: 1 Mbps
    assert ph2.ping(port, 1)[1] == dxl.COMM_RX_TIMEOUT  # at 57600 nobody answers now
    port.setBaudRate(1_000_000)
    assert ph2.ping(port, 1)[1] == OK


def test_two_servos_with_one_id_collide_where_both_hear(model, ph2):
    """Two factory servos (ID 1) on one bus: at one baud rate their answers garble each
    other; when one is at another baud rate, each answers alone at its own."""
    bus = sim.SimBus([sim.SimServo(1, model), sim.SimServo(1, model)], baudrate=57600)
    port = open_port(bus, 57600)
    assert ph2.ping(port, 1)[1] != OK
    first, second = bus.servos
    bus.remove(second)
    assert ph2.write1ByteTxRx(port, 1, 8, 3) == (OK, 0)  # the first to 1 Mbps
    bus.add(second)  # plugged in again: it boots
    bus.advance(0.1)
    assert ph2.ping(port, 1) == (MODEL_NUMBERS[model], OK, 0)  # the second, alone at 57600
    port.setBaudRate(1_000_000)
    assert ph2.ping(port, 1) == (MODEL_NUMBERS[model], OK, 0)  # the first
