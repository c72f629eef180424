"""hw.assign on the simulated bus (virtual clock: a silent baud rate costs no wait):
the lone new servo found wherever it answers, moved to its place write by write."""

from __future__ import annotations

import pytest

import sim
from hw.assign import AssignError, Place, assign, baud_value, find_lone
from hw.models import servo_model

XL330, XL430 = servo_model("XL330-M288"), servo_model("XL430-W250")


def fresh(model: str = "XL330-M288", id_: int = 1, baud: int = 1, **items) -> sim.SimServo:
    return sim.SimServo(id_, model, baud_rate=baud, **items)


def port_of(*servos: sim.SimServo):
    bus = sim.SimBus(list(servos), baudrate=57600)
    bus.advance(0.5)  # booted
    return bus, bus.port_handler()


def test_a_fresh_servo_is_found_and_moved_to_its_id_baud_rate_and_protocol():
    bus, port = port_of(fresh())
    found = find_lone(port, XL330, first=(1_000_000,))
    assert found == Place(1, 57600, 2.0)
    now = assign(port, XL330, found, Place(7, 1_000_000, 2.0))
    assert now == Place(7, 1_000_000, 2.0)
    (servo,) = bus.servos
    assert servo.id == 7 and servo.table.value("baud_rate") == baud_value(XL330, 1_000_000)
    with pytest.raises(AssignError) as none:
        find_lone(port, XL330, known=[now])
    assert none.value.kind == "none"


def test_the_protocol_type_is_written_last_and_checked_in_the_new_protocol():
    bus, port = port_of(fresh("XL430-W250"))
    now = assign(port, XL430, Place(1, 57600, 2.0), Place(4, 1_000_000, 1.0))
    assert now == Place(4, 1_000_000, 1.0)
    (servo,) = bus.servos
    assert servo.table.value("protocol_type") == 1
    with pytest.raises(AssignError, match="refused protocol_type = 1"):  # 2.0 only
        _, other = port_of(fresh())
        assign(other, XL330, Place(1, 57600, 2.0), Place(1, 57600, 1.0))


def test_a_servo_anywhere_is_found_at_its_baud_rate_and_id():
    _, port = port_of(fresh(id_=42, baud=5))  # 3 Mbps
    assert find_lone(port, XL330) == Place(42, 3_000_000, 2.0)


@pytest.mark.parametrize(
    "servos, kind, words",
    [
        ([fresh(), fresh()], "several", "more than one servo answers at ID 1 @ 57600"),
        ([fresh(), fresh(id_=9)], "several", "2 new servos answer"),
        ([fresh(id_=3), fresh(id_=4, baud=3)], "several", "2 new servos answer"),
        ([fresh("XL430-W250")], "model", "is a XL430-W250, not a XL330-M288"),
        ([], "none", "no new servo answers"),
    ],
)
def test_what_find_lone_refuses(servos, kind, words):
    _, port = port_of(*servos)
    with pytest.raises(AssignError) as refused:
        find_lone(port, XL330, first=(1_000_000,))
    assert refused.value.kind == kind and words in str(refused.value)


def test_an_unanswered_write_is_named_and_nothing_after_it_is_written():
    bus, port = port_of(fresh(status_return_level=0))  # it answers pings only
    with pytest.raises(AssignError) as refused:
        assign(port, XL330, Place(1, 57600, 2.0), Place(5, 1_000_000, 2.0))
    assert refused.value.kind == "write" and "did not answer the write" in str(refused.value)
    (servo,) = bus.servos
    assert servo.id == 1 and servo.table.value("baud_rate") == 1  # nothing else written
    with pytest.raises(AssignError, match="ID 300 is out of range"):
        assign(port, XL330, Place(1, 57600, 2.0), Place(300, 1_000_000, 2.0))
