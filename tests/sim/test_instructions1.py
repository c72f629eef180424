"""Every Protocol 1.0 instruction on AX-12A and MX-28 (and an XL430 switched to 1.0)."""

from __future__ import annotations

import dynamixel_sdk as dxl
import pytest

import sim

from .conftest import OK, open_port

MODEL_NUMBERS = {"AX-12A": 12, "MX-28": 29}
PROTOCOL1 = ("AX-12A", "MX-28")


def make_bus(model: str, ids=(1, 2, 3), **items) -> sim.SimBus:
    return sim.SimBus([sim.SimServo(i, model, **items) for i in ids], protocol=1.0)


@pytest.mark.parametrize("model", PROTOCOL1)
def test_ping_read_write(model, ph1):
    port = open_port(make_bus(model))
    number = MODEL_NUMBERS[model]
    assert ph1.ping(port, 2) == (number, OK, 0)
    assert ph1.ping(port, 4)[1] == dxl.COMM_RX_TIMEOUT
    assert ph1.write1ByteTxRx(port, 2, 25, 1) == (OK, 0)
    assert ph1.read1ByteTxRx(port, 2, 25) == (1, OK, 0)
    assert ph1.write2ByteTxRx(port, 2, 32, 300) == (OK, 0)
    assert ph1.read2ByteTxRx(port, 2, 32) == (300, OK, 0)
    centre = 512 if model == "AX-12A" else 2048
    assert ph1.read2ByteTxRx(port, 1, 36) == (centre, OK, 0)


@pytest.mark.parametrize("model", PROTOCOL1)
def test_reg_write_and_action(model, ph1):
    bus = make_bus(model)
    port = open_port(bus)
    ph1.write1ByteTxRx(port, 1, 24, 1)
    assert ph1.regWriteTxRx(port, 1, 30, 2, [0x58, 0x02]) == (OK, 0)  # 600
    bus.advance(2.0)
    assert ph1.read2ByteTxRx(port, 1, 36)[0] == (512 if model == "AX-12A" else 2048)
    assert ph1.read1ByteTxRx(port, 1, 44)[0] == 1  # Registered
    assert ph1.action(port, 1) == OK
    bus.advance(3.0)
    assert ph1.read2ByteTxRx(port, 1, 36)[0] == 600
    assert ph1.read1ByteTxRx(port, 1, 44)[0] == 0


@pytest.mark.parametrize("model", PROTOCOL1)
def test_reset_restores_factory_values_and_id_1(model, ph1):
    bus = make_bus(model, ids=(5,), baud_rate=1)
    port = open_port(bus)
    ph1.write1ByteTxRx(port, 5, 5, 0)
    assert ph1.factoryReset(port, 5)[0] == OK
    bus.advance(0.1)
    assert ph1.ping(port, 5)[1] == dxl.COMM_RX_TIMEOUT
    if model == "MX-28":  # factory baud rate 57142 bps (value 34)
        port.setBaudRate(57600)
    assert ph1.ping(port, 1)[1] == OK
    assert ph1.read1ByteTxRx(port, 1, 5)[0] == 250


@pytest.mark.parametrize("model", PROTOCOL1)
def test_sync_write(model, ph1):
    bus = make_bus(model)
    port = open_port(bus)
    write = dxl.GroupSyncWrite(port, ph1, 25, 1)
    for i in (1, 2, 3):
        write.addParam(i, [i % 2])
    assert write.txPacket() == OK
    assert bus.next_arrival() is None
    assert [ph1.read1ByteTxRx(port, i, 25)[0] for i in (1, 2, 3)] == [1, 0, 1]


def test_bulk_read_on_mx(ph1):
    port = open_port(make_bus("MX-28"))
    ph1.write2ByteTxRx(port, 2, 32, 123)
    params = [2, 1, 36, 2, 2, 32]  # LEN ID ADDR: present position of 1, moving speed of 2
    assert ph1.bulkReadTx(port, params, len(params)) == OK
    assert ph1.readRx(port, 1, 2)[:2] == ([0x00, 0x08], OK)
    assert ph1.readRx(port, 2, 2)[:2] == ([123, 0], OK)


def test_bulk_read_is_unknown_to_the_ax(ph1):
    bus = make_bus("AX-12A")
    port = open_port(bus)
    assert ph1.bulkReadTx(port, [2, 1, 36], 3) == OK
    assert ph1.readRx(port, 1, 2)[1] == dxl.COMM_RX_TIMEOUT


def test_unknown_instruction_sets_the_instruction_bit(ph1):
    port = open_port(make_bus("AX-12A"))
    _, result, error = ph1.txRxPacket(port, [0xFF, 0xFF, 1, 2, 0x77, 0])
    assert (result, error) == (OK, 0x40)


def test_x_series_answers_protocol_1_when_told_to(ph1, ph2):
    bus = sim.SimBus([sim.SimServo(1, "XL430-W250", protocol_type=1)], protocol=2.0)
    port = open_port(bus)
    assert ph2.ping(port, 1)[1] == dxl.COMM_RX_TIMEOUT
    assert ph1.ping(port, 1) == (1060, OK, 0)
    assert ph1.read4ByteTxRx(port, 1, 132) == (2048, OK, 0)


def test_protocol_1_bus_switches_x_series_that_can(ph1):
    bus = sim.SimBus([sim.SimServo(3, "XM430-W350")], protocol=1.0)
    assert ph1.ping(open_port(bus), 3) == (1020, OK, 0)
    with pytest.raises(sim.SimError, match="XL330-M288 does not speak Protocol 1.0"):
        sim.SimBus([sim.SimServo(3, "XL330-M288")], protocol=1.0)


@pytest.mark.parametrize("model", PROTOCOL1)
def test_the_write_that_changes_the_id_answers_from_the_old_one(model, ph1):
    bus = make_bus(model, ids=(1,))
    port = open_port(bus)
    assert ph1.write1ByteTxRx(port, 1, 3, 9) == (OK, 0)  # ID (address 3), answered from 1
    assert ph1.ping(port, 1)[1] == dxl.COMM_RX_TIMEOUT
    assert ph1.ping(port, 9) == (MODEL_NUMBERS[model], OK, 0)
