"""sim.sync_kernel against the Python path it stands in for.

Two buses, compiled and not, get the same instruction packets through
dynamixel-sdk: sync writes of goals and sync, fast sync and fast bulk reads of
Present Position (the kernel's), mixed with everything that takes a servo off its plain path or
back (torque, the Bus Watchdog, a low temperature limit, injected faults, an
external load, the supply voltage, a hand on the horn, reboots), with the
time-based profile switched on and off (the kernel plans it too) and with time
passing. Every SDK result, control table, received goal
and the horns' and clocks' state must be equal, to the bit, after every packet."""

from __future__ import annotations

import dynamixel_sdk as dxl
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import sim

from .conftest import open_port

GOAL, PRESENT, TORQUE, WATCHDOG, TEMPERATURE_LIMIT, DRIVE_MODE = 116, 132, 64, 98, 31, 10
PROFILE_ACCELERATION, PROFILE_VELOCITY, CURRENT = 108, 112, 126
IDS = st.integers(1, 4)  # 4: nobody
GOALS = st.integers(-200, 4300)

COMMANDS = st.one_of(
    st.tuples(st.just("goals"), st.lists(st.tuples(IDS, GOALS), min_size=1, max_size=4)),
    st.tuples(st.just("goals"), st.lists(st.tuples(IDS, GOALS), min_size=1, max_size=4)),
    st.tuples(st.just("read"), st.lists(IDS, min_size=1, max_size=4, unique=True)),
    st.tuples(st.just("read"), st.lists(IDS, min_size=1, max_size=4, unique=True)),
    st.tuples(st.just("read window"), st.lists(IDS, min_size=1, max_size=3, unique=True)),
    st.tuples(st.just("fast read"), st.lists(IDS, min_size=1, max_size=4, unique=True)),
    st.tuples(st.just("fast read"), st.lists(IDS, min_size=1, max_size=4, unique=True)),
    st.tuples(st.just("fast window"), st.lists(IDS, min_size=1, max_size=3, unique=True)),
    st.tuples(st.just("fast bulk"), st.lists(IDS, min_size=1, max_size=3, unique=True)),
    st.tuples(st.just("write1"), IDS, st.sampled_from([TORQUE, DRIVE_MODE]), st.integers(0, 4)),
    st.tuples(st.just("write1"), IDS, st.just(WATCHDOG), st.integers(0, 3)),
    st.tuples(st.just("write1"), IDS, st.just(TEMPERATURE_LIMIT), st.integers(24, 27)),
    st.tuples(st.just("write4"), IDS, st.just(PROFILE_VELOCITY), st.integers(0, 40)),
    st.tuples(st.just("write4"), IDS, st.just(PROFILE_ACCELERATION), st.integers(0, 30)),
    st.tuples(st.just("inject"), st.integers(1, 3), st.sampled_from(sorted(sim.FAULTS))),
    st.tuples(st.just("recover"), st.integers(1, 3)),
    st.tuples(st.just("load"), st.integers(1, 3), st.sampled_from([0.0, 0.3, -1.5])),
    st.tuples(st.just("volts"), st.integers(1, 3), st.sampled_from([5.0, 3.0, 9.0])),
    st.tuples(st.just("hand"), st.integers(1, 3), st.integers(0, 4095)),
    st.tuples(st.just("reboot"), st.integers(1, 3)),
    st.tuples(st.just("wait"), st.sampled_from([0.0005, 0.003, 0.02, 0.3, 2.0])),
)


def group_write(port, handler, goals: list[tuple[int, int]]) -> tuple:
    group = dxl.GroupSyncWrite(port, handler, GOAL, 4)
    for id_, goal in dict(goals).items():
        group.addParam(id_, list((goal & 0xFFFFFFFF).to_bytes(4, "little")))
    return (group.txPacket(),)


def group_read(port, handler, ids: list[int], address: int, size: int, fast=False) -> tuple:
    group = dxl.GroupSyncRead(port, handler, address, size)
    for id_ in ids:
        group.addParam(id_)
    result = group.fastSyncRead() if fast else group.txRxPacket()
    data = [
        group.getData(i, address, size) if group.isAvailable(i, address, size) else None
        for i in ids
    ]
    return result, data


def bulk_read(port, handler, ids: list[int]) -> tuple:
    group = dxl.GroupBulkRead(port, handler)
    items = [(id_, PRESENT, 4) for id_ in ids[:-1]] + [(ids[-1], CURRENT, 2)]
    for item in items:
        group.addParam(*item)
    result = group.fastBulkRead()
    return result, [group.getData(*i) if group.isAvailable(*i) else None for i in items]


def run(bus: sim.SimBus, port, handler, command) -> tuple:
    kind, *args = command
    if kind == "goals":
        return group_write(port, handler, args[0])
    if kind == "read":
        return group_read(port, handler, args[0], PRESENT, 4)
    if kind == "read window":  # current, velocity and position: the Python path's
        return group_read(port, handler, args[0], CURRENT, 10)
    if kind == "fast read":
        return group_read(port, handler, args[0], PRESENT, 4, fast=True)
    if kind == "fast window":
        return group_read(port, handler, args[0], CURRENT, 10, fast=True)
    if (
        kind == "fast bulk"
    ):  # Present Position (the kernel's) of all but the last, which reads Current
        return bulk_read(port, handler, args[0])
    if kind == "write1":
        return handler.write1ByteTxRx(port, *args)
    if kind == "write4":
        return handler.write4ByteTxRx(port, *args)
    if kind == "wait":
        bus.advance(args[0])
        return ()
    if kind == "reboot":
        return handler.reboot(port, args[0])
    servo = bus.servo(args[0])
    if kind == "inject":
        servo.inject(args[1], duration=0.5)
    elif kind == "recover":
        servo.recover()
    elif kind == "load":
        servo.external_load = args[1]
    elif kind == "volts":
        servo.supply_voltage = args[1]
    else:
        servo.move_by_hand(args[1])
    return ()


def state(bus: sim.SimBus) -> list:
    return [
        (
            bytes(s.table.data),
            list(s.received),
            s.drive.state.tolist(),
            s.clock_state.tolist(),
            s.faults,
        )
        for s in bus.servos
    ]


TIME_BASED = {"drive_mode": 4, "profile_velocity": 60, "profile_acceleration": 20}  # ms


def buses(limits=(70, 25, 26), profile: dict | None = None) -> tuple[sim.SimBus, sim.SimBus]:
    """Three servos, torque on, compiled and not; by default 2 and 3 with a
    temperature limit that moving takes them over (at once, and after a few
    seconds of it). `profile`: items servo 1 starts with."""
    limits = dict(zip((1, 2, 3), limits, strict=True))
    initial = {1: profile or {}, 2: {}, 3: {}}
    return tuple(
        sim.SimBus(
            [
                sim.SimServo(
                    i,
                    return_delay_time=0,
                    torque_enable=1,
                    temperature_limit=limits[i],
                    **initial[i],
                )
                for i in (1, 2, 3)
            ],
            compiled=compiled,
        )
        for compiled in (True, False)
    )


@pytest.mark.parametrize("profile", [None, TIME_BASED], ids=["velocity-based", "time-based"])
@settings(max_examples=300, deadline=None)
@given(commands=st.lists(COMMANDS, min_size=1, max_size=40))
def test_the_kernel_and_the_python_path_agree(profile, commands):
    compiled, python = buses(profile=profile)
    ports = open_port(compiled), open_port(python)
    handler = dxl.PacketHandler(2.0)
    for command in commands:
        got = run(compiled, ports[0], handler, command)
        assert got == run(python, ports[1], handler, command), command
        assert state(compiled) == state(python), command


@pytest.mark.parametrize("velocity_ms, accel_ms", [(60, 20), (60, 0), (0, 20), (60, 45), (3, 1)])
def test_the_kernel_plans_each_time_based_profile_as_python_does(velocity_ms, accel_ms):
    """Every branch of sim.telemetry.time_based_limits (no time, no ramp, a ramp cut to
    half the time, a ramp), and a goal where the horn already is."""
    profile = {"drive_mode": 4, "profile_velocity": velocity_ms}
    compiled, python = buses(profile=profile | {"profile_acceleration": accel_ms})
    ports = open_port(compiled), open_port(python)
    handler = dxl.PacketHandler(2.0)
    for command in [("goals", [(1, 2500)]), ("wait", 0.02), ("read", [1]), ("goals", [(1, 2500)])]:
        assert run(compiled, ports[0], handler, command) == run(python, ports[1], handler, command)
        assert state(compiled) == state(python), command
    assert compiled.servo(1).drive.target == 2500


@pytest.mark.parametrize("position", [-131073, -33554433])  # FF FF FD FF, FF FF FF FD
def test_a_reply_that_needs_byte_stuffing_is_framed_as_python_does(position):
    """A horn at a position whose bytes hold a header (extended position mode): the
    kernel brings the servo up to now and leaves the stuffed part to Python, in
    the sync read's status packet and in the fast reads' one packet."""
    compiled, python = buses(limits=(70, 70, 70), profile={"operating_mode": 4})
    ports = open_port(compiled), open_port(python)
    handler = dxl.PacketHandler(2.0)
    for bus, port in zip((compiled, python), ports, strict=True):
        assert run(bus, port, handler, ("write1", 1, TORQUE, 0)) == (dxl.COMM_SUCCESS, 0)
        bus.servo(1).move_by_hand(position)
    commands = [("read", [1, 2]), ("fast read", [2, 1, 3]), ("fast bulk", [1, 2, 3])]
    for command in commands + [("wait", 0.02)] + commands:
        got = run(compiled, ports[0], handler, command)
        assert got == run(python, ports[1], handler, command), command
        assert state(compiled) == state(python), command
        if command[0] == "read":
            assert got == (dxl.COMM_SUCCESS, [position & 0xFFFFFFFF, got[1][1]])


def test_the_kernel_carries_a_teleop_cycle():
    """Sync writes and reads of moving servos go through the kernel (no Python path
    update), and the horns move as the goals say."""
    compiled, _ = buses(limits=(70, 70, 70))
    port, handler = open_port(compiled), dxl.PacketHandler(2.0)
    updates = []
    for servo in compiled.servos:
        servo.update = lambda now, update=servo.update: updates.append(now) or update(now)
    for k in range(50):
        group_write(port, handler, [(i, 2048 + 300 * i + k) for i in (1, 2, 3)])
        result, got = group_read(port, handler, [1, 2, 3], PRESENT, 4)
        assert result == dxl.COMM_SUCCESS
        compiled.advance(0.01)
    assert updates == []
    assert [s.received[-1][1] for s in compiled.servos] == [2397, 2697, 2997]
    assert np.allclose([s.drive.theta for s in compiled.servos], [2397, 2697, 2997], atol=1)


def test_the_kernel_carries_hw_s_cycle():
    """hw's cycle: goals on a time-based profile (what hw.ServoChain.connect sets) and
    fast sync reads go through the kernel, and the horns get there in Profile
    Velocity's time."""
    compiled, _ = buses(limits=(70, 70, 70))
    port, handler = open_port(compiled), dxl.PacketHandler(2.0)
    for i in (1, 2, 3):
        handler.write1ByteTxRx(port, i, DRIVE_MODE, 4)
        handler.write4ByteTxRx(port, i, PROFILE_VELOCITY, 100)  # ms to each goal
    updates = []
    for servo in compiled.servos:
        servo.update = lambda now, update=servo.update: updates.append(now) or update(now)
    for k in range(20):  # (within the Velocity Limit's 1,563 ticks/s)
        group_write(port, handler, [(i, 2048 + 40 * i + k) for i in (1, 2, 3)])
        result, got = group_read(port, handler, [1, 2, 3], PRESENT, 4, fast=True)
        assert result == dxl.COMM_SUCCESS and None not in got
        compiled.advance(0.01)
    assert updates == []
    compiled.advance(0.09)
    result, got = group_read(port, handler, [1, 2, 3], PRESENT, 4, fast=True)
    assert got == [2107, 2147, 2187]
