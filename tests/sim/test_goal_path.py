"""Goal Position writes take a short path in SimServo.write_request; the general
path (check_write, then the item's write) must agree with it on every packet.

Two buses get the same instruction packets through dynamixel-sdk: on one, the
servos' write rules never offer the short path. Their status packets, control
tables, received goals and horns must stay equal."""

from __future__ import annotations

import dynamixel_sdk as dxl
from hypothesis import given, settings
from hypothesis import strategies as st

import sim

from .conftest import open_port

GOAL, TORQUE, MODE, MIN_LIMIT = 116, 64, 11, 52


class GeneralPathOnly(dict):
    """A servo's write rules with the short path turned off."""

    def __setitem__(self, key: tuple[int, int], rule) -> None:
        super().__setitem__(key, rule._replace(goal=False))


def buses(model: str) -> tuple[sim.SimBus, sim.SimBus]:
    made = []
    for general in (False, True):
        servos = [sim.SimServo(i, model, return_delay_time=0) for i in (1, 2, 3)]
        if general:
            for servo in servos:
                servo.write_rules = GeneralPathOnly()
        made.append(sim.SimBus(servos))
    return made[0], made[1]


GOALS = st.integers(-5000, 9000) | st.sampled_from([0, 1000, 2999, 3000, 3001, 4095, 4096])
COMMANDS = st.one_of(
    st.tuples(st.just("write"), st.integers(1, 4), GOALS),
    st.tuples(st.just("sync"), st.lists(st.tuples(st.integers(1, 4), GOALS), max_size=4)),
    st.tuples(st.just("bytes"), st.integers(1, 3), st.integers(0, 0xFFFF)),  # half a goal
    st.tuples(st.just("torque"), st.integers(1, 3), st.integers(0, 1)),
    st.tuples(st.just("mode"), st.integers(1, 3), st.sampled_from([3, 4])),  # 4: multi-turn
    st.tuples(st.just("limit"), st.integers(1, 3), st.integers(0, 2500)),
    st.tuples(st.just("wait"), st.floats(0.0, 0.05)),
)


def run(bus: sim.SimBus, port, handler, command) -> tuple:
    kind, *args = command
    if kind == "write":
        return handler.write4ByteTxRx(port, args[0], GOAL, args[1] & 0xFFFFFFFF)
    if kind == "sync":
        group = dxl.GroupSyncWrite(port, handler, GOAL, 4)
        for id_, goal in dict(args[0]).items():
            group.addParam(id_, list((goal & 0xFFFFFFFF).to_bytes(4, "little")))
        return (group.txPacket(),)
    if kind == "bytes":
        return handler.write2ByteTxRx(port, args[0], GOAL, args[1])
    if kind in ("torque", "mode"):
        return handler.write1ByteTxRx(port, args[0], TORQUE if kind == "torque" else MODE, args[1])
    if kind == "limit":
        return handler.write4ByteTxRx(port, args[0], MIN_LIMIT, args[1])
    bus.advance(args[0])
    return ()


def seen(bus: sim.SimBus) -> list:
    return [
        (bytes(s.table.data), list(s.received), s.drive.theta, s.drive.target, s.drive.vmax)
        for s in bus.servos
    ]


@settings(max_examples=60, deadline=None)
@given(st.sampled_from(["XL330-M288", "XM430-W350", "AX-12A"]), st.lists(COMMANDS, max_size=25))
def test_the_short_path_and_the_general_path_agree(model, commands):
    protocol = sim.SimServo(1, model).spec.protocol
    if protocol == 1.0:  # Protocol 1.0 has 2-byte goals at 30, no sync write of 4 bytes
        return _agree_protocol1(model, commands)
    short, general = buses(model)
    ports = open_port(short), open_port(general)
    handler = dxl.PacketHandler(2.0)
    for command in commands:
        assert run(short, ports[0], handler, command) == run(general, ports[1], handler, command)
        assert seen(short) == seen(general)


def _agree_protocol1(model: str, commands: list) -> None:
    short, general = (sim.SimBus([sim.SimServo(1, model)], protocol=1.0) for _ in range(2))
    general.servo(1).write_rules = GeneralPathOnly()
    ports = open_port(short), open_port(general)
    handler = dxl.PacketHandler(1.0)
    for command in commands:
        if command[0] in ("write", "sync"):
            goal = command[2] if command[0] == "write" else 512
            results = [handler.write2ByteTxRx(p, 1, 30, goal & 0xFFFF) for p in ports]
            assert results[0] == results[1]
        elif command[0] == "wait":
            for bus in (short, general):
                bus.advance(command[1])
        assert seen(short) == seen(general)
