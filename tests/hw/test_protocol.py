"""hw.protocol and items by name: the two protocols as objects, `Bus.read` / `Bus.write`
and `ServoChain.write_item` on the simulated bus, judged by the servos' own tables
and by what crossed the wire."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import hw
import sim
from hw.protocol import PROTOCOLS, Protocol1, Protocol2, protocol_for

HW = Path(hw.__file__).parent


def served(*servos: sim.SimServo, protocol: float = 2.0) -> tuple[sim.SimBus, hw.Bus, list]:
    """A simulated bus of `servos`, an hw.Bus on it, and the list of frames it sends."""
    bus = sim.SimBus(list(servos))
    bus.advance(0.5)  # booted
    frames: list[bytes] = []
    transmit = bus.transmit

    def record(data: bytes, baudrate: float) -> None:
        frames.append(bytes(data))
        transmit(data, baudrate)

    bus.transmit = record
    link = hw.Bus(bus.port_handler(), protocol=protocol)
    link.open()
    return bus, link, frames


def test_a_bus_picks_its_protocol_once_and_refuses_others():
    assert isinstance(hw.Bus("/dev/null", protocol=2.0).protocol, Protocol2)
    assert isinstance(hw.Bus("/dev/null", protocol=1).protocol, Protocol1)
    assert protocol_for(PROTOCOLS[1.0]) is PROTOCOLS[1.0]
    for wrong in (3.0, "two", None):
        with pytest.raises(hw.BusError, match="is not 1.0 or 2.0"):
            hw.Bus("/dev/null", protocol=wrong)


@pytest.mark.parametrize("version", [1.0, 2.0])
def test_the_protocol_objects_say_what_differs(version):
    p = PROTOCOLS[version]
    assert p.version == version and str(p) == str(version)
    assert p.top_id == (252 if version == 2.0 else 253)
    # the ERR byte of a corrupted instruction, and of a refused write
    crc = 3 if version == 2.0 else 0x10
    assert p.crc_error(crc) and not p.crc_error(0)
    assert p.refusal(0) is None
    assert p.refusal(7 if version == 2.0 else 0x08) == (
        "access error" if version == 2.0 else "range error"
    )
    if version == 2.0:
        assert p.refusal(0x80) is None  # the Alert bit alone refuses nothing
        assert not p.crc_error(0x80 | 1)


def test_no_protocol_version_is_compared_outside_hw_protocol():
    """Every difference between the protocols is asked of the Protocol object."""
    found = []
    for path in sorted(HW.glob("*.py")):
        if path.name == "protocol.py":
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Compare):
                values = [node.left, *node.comparators]
                if any(
                    isinstance(v, ast.Constant)
                    and v.value in (1.0, 2.0)
                    and isinstance(v.value, float)
                    for v in values
                ):
                    found.append(f"{path.name}:{node.lineno}")
    assert not found, found


@pytest.mark.parametrize(
    "version, models", [(2.0, ("XL330-M288", "XL430-W250")), (1.0, ("AX-12A", "MX-28"))]
)
def test_items_read_by_name_match_each_servos_table(version, models):
    servos = [sim.SimServo(i + 1, m) for i, m in enumerate(models * 2)]
    bus, link, _ = served(*servos, protocol=version)
    for name in ("present_position", "model_number", "present_temperature", "id"):
        got = link.read(name, [1, 2, 3, 4])
        assert got == {s.id: s.table.value(name) for s in servos}, name
    assert link.read("id", 3) == {3: 3}
    with pytest.raises(hw.BusError, match="no servo answers at ID 9"):
        link.read("id", [2, 9])  # nothing tells which table ID 9 has
    link.models[9] = link.model(1)
    assert link.read("id", [2, 9]) == {2: 2}  # a known servo that does not answer: left out


def test_an_item_whose_tables_differ_is_read_from_each_place():
    # Velocity Limit: the same address, but not the same range on the two models
    servos = [sim.SimServo(1, "XL330-M288"), sim.SimServo(2, "XL430-W250")]
    servos[1].table.set("velocity_limit", 200)
    _, link, _ = served(*servos)
    assert link.read("velocity_limit", [1, 2]) == {
        1: servos[0].table.value("velocity_limit"),
        2: 200,
    }
    with pytest.raises(hw.BusError, match=r"ID 2 \(XL430-W250\) has no item 'current_limit'"):
        link.read("current_limit", [1, 2])


def test_writes_by_name_reach_the_servos_and_bad_ones_send_nothing():
    servos = [sim.SimServo(i, "XL330-M288") for i in (1, 2, 3)]
    _, link, frames = served(*servos)
    link.write("led", {1: 1, 3: 1})
    assert [s.table.value("led") for s in servos] == [1, 0, 1]
    link.write("goal_position", {2: 1000})
    assert servos[1].table.value("goal_position") == 1000
    sent = len(frames)
    for name, values, words in [
        ("led", {1: 1, 2: 2}, "ID 2: led = 2 is out of range 0..1"),
        ("present_position", {1: 0}, "present_position is read-only"),
        ("no_such_item", {1: 0}, "has no item 'no_such_item'"),
        ("led", {1: 0.5}, "out of range"),
    ]:
        with pytest.raises(hw.BusError, match=words):
            link.write(name, values)
    assert len(frames) == sent and servos[0].table.value("led") == 1


def test_a_refused_single_write_names_the_refusal():
    servo = sim.SimServo(1, "XL330-M288")
    _, link, _ = served(servo)
    link.write("torque_enable", {1: 1})
    with pytest.raises(hw.BusError, match="ID 1 refused return_delay_time = 0: access error"):
        link.write("return_delay_time", {1: 0})


def test_a_model_is_learnt_once_and_follows_an_id_change():
    servo = sim.SimServo(1, "XL430-W250")
    _, link, frames = served(servo)
    assert link.model(1).name == "XL430-W250"
    pings = len(frames)
    link.read("id", 1)
    assert len(frames) == pings + 1  # the read only: no second ping
    link.write("id", {1: 6})
    assert servo.id == 6 and link.models[6].name == "XL430-W250" and 1 not in link.models
    assert link.read("model_number", 6) == {6: 1060}
    with pytest.raises(hw.BusError, match="no servo answers at ID 1"):
        link.read("id", 1)


def test_the_chain_writes_items_by_joint_and_keeps_its_own():
    servos = [sim.SimServo(i, "XL330-M288") for i in (1, 2)]
    _, link, frames = served(*servos)
    specs = [hw.ServoSpec("a", 1, "XL330-M288"), hw.ServoSpec("b", 2, "XL330-M288")]
    with hw.ServoChain(link, specs) as chain:
        chain.connect()
        chain.write_item("position_p_gain", {"a": 400, "b": 500})
        assert [s.table.value("position_p_gain") for s in servos] == [400, 500]
        chain.torque(True)
        sent = len(frames)
        for name, values, words in [
            ("goal_position", {"a": 0}, "set by the chain itself"),
            ("torque_enable", {"a": 0}, "set by the chain itself"),
            ("max_position_limit", {"b": 100}, "set by the chain itself"),
            ("profile_velocity", {"a": 0}, "set by the chain itself"),
            ("temperature_limit", {"a": 60}, "EEPROM item, written with torque off"),
            ("led", {"c": 1}, "c"),
        ]:
            with pytest.raises((hw.BusError, hw.SpecError), match=words):
                chain.write_item(name, values)
        assert len(frames) == sent
        chain.torque(False)
        chain.write_item("temperature_limit", {"a": 60})
        assert servos[0].table.value("temperature_limit") == 60


def test_models_given_by_name_are_used_without_a_ping():
    bus = sim.SimBus([sim.SimServo(4, "XL330-M288")])
    bus.advance(0.5)
    link = hw.Bus(bus.port_handler(), models={4: "XL330-M288"})
    link.open()
    assert link.models[4] is hw.MODELS["XL330-M288"]
    assert link.read("id", 4) == {4: 4}
    with pytest.raises(hw.BusError, match="unknown servo model 'XL999'"):
        hw.Bus("/dev/null", models={1: "XL999"})
