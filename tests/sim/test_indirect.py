"""Indirect Address / Data as the e-Manual has them, through dynamixel-sdk: Indirect Data
n reads and writes the byte its Indirect Address n names, so that scattered items are
read or written in one block."""

from __future__ import annotations

import dynamixel_sdk as dxl
import pytest

import sim

from .conftest import OK, open_port

# model: (Indirect Address 1, Indirect Data 1, count in the first block, last address)
BLOCKS = {"XL330-M288": (168, 208, 20, 227), "XC330-M288": (168, 208, 20, 227),
          "XL430-W250": (168, 224, 28, 661), "XM430-W350": (168, 224, 28, 661)}  # fmt: skip


@pytest.fixture(params=sorted(BLOCKS))
def servo(request):
    bus = sim.SimBus([sim.SimServo(1, request.param), sim.SimServo(2, request.param)])
    return request.param, bus, open_port(bus), dxl.PacketHandler(2.0)


def point(ph, port, id_, first, targets):
    """Indirect Address first, first + 1, ... at the addresses `targets`."""
    for k, target in enumerate(targets):
        assert ph.write2ByteTxRx(port, id_, first + 2 * k, target) == (OK, 0)


def test_each_indirect_address_starts_at_its_own_data(servo):
    model, _, port, ph = servo
    address, data, count, _ = BLOCKS[model]
    for k in (0, count - 1):
        assert ph.read2ByteTxRx(port, 1, address + 2 * k) == (data + k, OK, 0)
    assert ph.write1ByteTxRx(port, 1, data, 77) == (OK, 0)  # pointing at itself: a byte
    assert ph.read1ByteTxRx(port, 1, data) == (77, OK, 0)


def test_indirect_data_reads_present_position_and_temperature_in_one_block(servo):
    model, bus, port, ph = servo
    address, data, _, _ = BLOCKS[model]
    point(ph, port, 1, address, [132, 133, 134, 135, 146])
    ph.write1ByteTxRx(port, 1, 64, 1)
    ph.write4ByteTxRx(port, 1, 116, 2600)
    bus.advance(1.0)
    block, result, error = ph.readTxRx(port, 1, data, 5)
    assert (result, error) == (OK, 0)
    assert int.from_bytes(bytes(block[:4]), "little") == ph.read4ByteTxRx(port, 1, 132)[0]
    assert block[4] == ph.read1ByteTxRx(port, 1, 146)[0]
    assert abs(int.from_bytes(bytes(block[:4]), "little") - 2600) < 5


def test_indirect_data_writes_goal_position_and_its_refusals(servo):
    model, bus, port, ph = servo
    address, data, _, last = BLOCKS[model]
    point(ph, port, 2, address + 8, [116, 117, 118, 119])  # Indirect 5-8 over Goal Position
    ph.write1ByteTxRx(port, 2, 64, 1)
    assert ph.writeTxRx(port, 2, data + 4, 4, list((3000).to_bytes(4, "little"))) == (OK, 0)
    bus.advance(1.0)
    assert ph.read4ByteTxRx(port, 2, 116)[0] == 3000
    assert abs(ph.read4ByteTxRx(port, 2, 132)[0] - 3000) < 5
    assert ph.read4ByteTxRx(port, 1, 116)[0] == 2048  # the other servo's untouched
    assert ph.write2ByteTxRx(port, 2, address, 10)[1] == 4  # EEPROM: a Data Range Error
    assert ph.write2ByteTxRx(port, 2, address, last + 1)[1] == 4


def test_a_sync_read_of_indirect_data_reads_each_servo_through_its_own(servo):
    model, bus, port, ph = servo
    address, data, _, _ = BLOCKS[model]
    for id_, goal in ((1, 1500), (2, 2500)):
        point(ph, port, id_, address, [132, 133])
        ph.write1ByteTxRx(port, id_, 64, 1)
        ph.write4ByteTxRx(port, id_, 116, goal)
    bus.advance(1.0)
    group = dxl.GroupSyncRead(port, ph, data, 2)
    for id_ in (1, 2):
        group.addParam(id_)
    assert group.txRxPacket() == OK
    got = [group.getData(id_, data, 2) for id_ in (1, 2)]
    assert abs(got[0] - 1500) < 5 and abs(got[1] - 2500) < 5


def test_the_430s_second_block_reads_through_too():
    bus = sim.SimBus([sim.SimServo(1, "XM430-W350")])
    port, ph = open_port(bus), dxl.PacketHandler(2.0)
    assert ph.read2ByteTxRx(port, 1, 578) == (634, OK, 0)  # Indirect Address 29, its own data
    assert ph.write2ByteTxRx(port, 1, 578, 146) == (OK, 0)  # at Present Temperature
    assert ph.read1ByteTxRx(port, 1, 634)[0] == ph.read1ByteTxRx(port, 1, 146)[0] > 0
