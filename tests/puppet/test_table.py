"""`puppet table`, `puppet reboot` and `puppet factory-reset` against the simulated bus on a
pty, each result read back through dynamixel-sdk on its own; and hw's item tables
against the simulator's (written apart, from the e-Manual)."""

from __future__ import annotations

import time

import dynamixel_sdk as dxl
import pytest

import hw
import sim
from puppet.app.cli import main

OK = dxl.COMM_SUCCESS


@pytest.fixture
def served():
    """(bus, its pty path, a dynamixel-sdk PortHandler of its own on the bus)."""
    bus = sim.SimBus([sim.SimServo(3, "XL330-M288"), sim.SimServo(4, "XL430-W250")], clock="real")
    with bus.serve_pty() as path:
        port = bus.port_handler()
        assert port.openPort() and port.setBaudRate(1_000_000)
        yield bus, path, port


def run(*argv: str) -> int:
    try:
        return main(list(argv))
    except SystemExit as exit:  # argparse's
        return int(exit.code)


def test_read_prints_items_by_name_with_value_unit_and_access(served, capsys):
    _, path, _ = served
    assert run("table", "read", "3", "present_temperature", "id", "--port", path) == 0
    out = capsys.readouterr().out
    assert "XL330-M288" in out and "present_temperature" in out and "1 C" in out
    assert run("table", "read", "4", "--port", path) == 0  # the whole table
    whole = capsys.readouterr().out
    for name in ("model_number", "goal_position", "present_load", "backup_ready"):
        assert name in whole


def test_writes_land_as_the_sdk_reads_them_back(served, capsys):
    _, path, port = served
    ph = dxl.PacketHandler(2.0)
    assert run("table", "write", "3", "return_delay_time=0", "led=1", "--port", path) == 0
    assert ph.read1ByteTxRx(port, 3, 9) == (0, OK, 0) and ph.read1ByteTxRx(port, 3, 65) == (
        1,
        OK,
        0,
    )
    assert "return_delay_time: 250 -> 0" in capsys.readouterr().out
    ph.write1ByteTxRx(port, 3, 64, 1)  # torque on: EEPROM refused, nothing sent
    assert run("table", "write", "3", "led=0", "operating_mode=4", "--port", path) == 2
    assert "torque off" in capsys.readouterr().err
    assert ph.read1ByteTxRx(port, 3, 65)[0] == 1  # the RAM item beside it was not sent
    assert run("table", "write", "3", "operating_mode=4", "--torque-off", "--port", path) == 0
    assert ph.read1ByteTxRx(port, 3, 11)[0] == 4 and ph.read1ByteTxRx(port, 3, 64)[0] == 0
    assert run("table", "write", "3", "id=9", "--port", path) == 0
    assert ph.ping(port, 9)[1] == OK and ph.ping(port, 3)[1] != OK


@pytest.mark.parametrize(
    "argv, words",
    [
        (["write", "3", "led=7"], "out of its range 0..1"),
        (["write", "3", "model_number=1"], "read-only"),
        (["write", "3", "goal_postion=1"], "has no item 'goal_postion'"),
        (["write", "3", "id=4"], "ID 4 is taken"),
        (["write", "3", "led"], "give ITEM=VALUE"),
        (["write", "3", "led=on"], "whole number"),
        (["read", "12"], "no servo answers at ID 12"),
        (["read", "300"], "out of range 0-253"),
    ],
)
def test_refusals_are_one_line_and_send_nothing(served, capsys, argv, words):
    bus, path, _ = served
    before = {s.id: bytes(s.table.data) for s in bus.servos}
    assert run("table", *argv, "--port", path) == 2
    err = capsys.readouterr().err
    assert words in err and err.count("\n") == 1
    assert {s.id: bytes(s.table.data) for s in bus.servos} == before


def test_reboot_and_factory_reset(served, capsys, monkeypatch):
    bus, path, port = served
    ph = dxl.PacketHandler(2.0)
    ph.write1ByteTxRx(port, 3, 65, 1)
    ph.write1ByteTxRx(port, 3, 9, 20)
    assert run("reboot", "3", "--port", path) == 0
    assert "rebooted ID 3" in capsys.readouterr().out
    time.sleep(0.2)  # it boots (the served bus runs on the real clock)
    assert ph.read1ByteTxRx(port, 3, 65)[0] == 0 and ph.read1ByteTxRx(port, 3, 9)[0] == 20
    monkeypatch.setattr("builtins.input", lambda prompt: "n")
    assert run("factory-reset", "3", "--port", path) == 1  # not confirmed: kept
    assert ph.read1ByteTxRx(port, 3, 9)[0] == 20
    assert run("factory-reset", "3", "--keep-id-and-baud", "--yes", "--port", path) == 0
    time.sleep(0.2)
    assert ph.read1ByteTxRx(port, 3, 9)[0] == 250  # back to the factory's
    assert ph.ping(port, 3)[1] == OK  # its ID and baud rate kept


@pytest.mark.parametrize("model", sorted(hw.MODELS))
def test_hw_item_tables_agree_with_the_simulators(model):
    """Written apart from the e-Manual: every hw item sits where the simulator's does,
    with its size, access and (where hw gives one) range."""
    ours = hw.MODELS[model]
    theirs = sim.SimServo(1, model).table
    for name, item in ours.items.items():
        other = theirs.item(name)
        assert (item.address, item.size, item.access) == (other.address, other.size, other.access)
        assert item.signed == other.signed, name
        if item.low is not None and isinstance(other.lo, int):
            assert item.low == other.lo, name
        if item.high is not None and isinstance(other.hi, int):
            assert item.high == other.hi, name
