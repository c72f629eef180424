"""sim.sync_batch: a sync packet's servos in one kernel call, against the Python path.

A batch is made on the first packet of a shape and used from the second, so the
commands here come in rounds: the same goals-and-read cycle a few times over,
as a teleop host sends it, after a command that may take a servo off the
kernel's path (or put it back). Both buses must agree to the bit after every
packet, as in tests/sim/test_sync_kernel.py."""

from __future__ import annotations

import dynamixel_sdk as dxl
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import sim

from .conftest import open_port
from .test_sync_kernel import COMMANDS, GOALS, IDS, TIME_BASED, TORQUE, buses, run, state

CYCLE_READS = ["read", "fast read"]
RETURN_DELAY = 9  # Return Delay Time (2 us a unit): the servos' status packets come apart
DELAYS = st.tuples(st.just("delay"), IDS, st.integers(0, 50))
DISTURBANCES = st.one_of(COMMANDS, DELAYS)
ROUNDS = st.lists(
    st.tuples(
        DISTURBANCES,  # what may take a servo off the kernel's path, or put it back
        st.lists(st.tuples(IDS, GOALS), min_size=1, max_size=4),
        st.sampled_from(CYCLE_READS),
        st.integers(2, 4),  # cycles of the round
    ),
    min_size=1,
    max_size=8,
)


def delay(id_: int, units: int) -> list[tuple]:
    """Return Delay Time, an EEPROM item: written with torque off."""
    return [
        ("write1", id_, TORQUE, 0),
        ("write1", id_, RETURN_DELAY, units),
        ("write1", id_, TORQUE, 1),
    ]


def cycles(goals: list[tuple[int, int]], read: str, repeats: int) -> list[tuple]:
    """A round's commands: goals that move on every cycle, each cycle's read, time."""
    commands = []
    for k in range(repeats):
        commands.append(("goals", [(id_, goal + 7 * k) for id_, goal in goals]))
        commands.append((read, sorted({id_ for id_, _ in goals})))
        commands.append(("wait", 0.003))
    return commands


@pytest.mark.parametrize("profile", [None, TIME_BASED], ids=["velocity-based", "time-based"])
@settings(max_examples=150, deadline=None)
@given(rounds=ROUNDS)
def test_batched_cycles_and_the_python_path_agree(profile, rounds):
    compiled, python = buses(profile=profile)
    ports = open_port(compiled), open_port(python)
    handler = dxl.PacketHandler(2.0)
    for disturbance, goals, read, repeats in rounds:
        first = delay(*disturbance[1:]) if disturbance[0] == "delay" else [disturbance]
        for command in [*first, *cycles(goals, read, repeats)]:
            got = run(compiled, ports[0], handler, command)
            assert got == run(python, ports[1], handler, command), command
            assert state(compiled) == state(python), command
            assert compiled.now() == python.now(), command  # the status packets' timing


def per_servo_calls(bus: sim.SimBus) -> list[int]:
    """Spy on each servo's own kernel calls (the path a packet takes servo by servo):
    the IDs, one per call."""
    calls: list[int] = []
    for servo in bus.servos:
        for name in ("kernel_write", "kernel_read", "kernel_fast_read"):
            own = getattr(servo, name)
            setattr(servo, name, lambda *a, own=own, id_=servo.id: calls.append(id_) or own(*a))
    return calls


@pytest.mark.parametrize("read", CYCLE_READS)
def test_a_teleop_cycle_takes_one_kernel_call_a_packet(read):
    """From the second cycle on, no servo's part goes servo by servo; a servo taken off
    the kernel's path (an external load) is carried by Python, the others stay in
    the batch, and the horns move as the goals say."""
    compiled, python = buses(limits=(70, 70, 70))
    ports = open_port(compiled), open_port(python)
    handler = dxl.PacketHandler(2.0)
    for bus, port in zip((compiled, python), ports, strict=True):
        for command in delay(1, 10) + delay(2, 20) + delay(3, 30):  # each its own delay
            assert run(bus, port, handler, command) == (dxl.COMM_SUCCESS, 0)
    calls = per_servo_calls(compiled)

    def cycle(k: int) -> None:
        for command in cycles([(1, 2100 + k), (2, 2200 + k), (3, 2300 + k)], read, 1):
            got = run(compiled, ports[0], handler, command)
            assert got == run(python, ports[1], handler, command), command
            assert state(compiled) == state(python), command
            assert compiled.now() == python.now(), command

    cycle(0)
    assert sorted(calls) == [1, 1, 2, 2, 3, 3]  # the first of its shape: servo by servo
    calls.clear()
    for k in range(1, 5):
        cycle(k)
    assert calls == []
    for bus in (compiled, python):
        bus.servo(2).external_load = 0.2
    cycle(5)  # the batch made again: servo by servo
    calls.clear()
    for k in range(6, 10):
        cycle(k)
    assert calls == [2] * 8  # servo 2's part of each packet, and only servo 2's
    assert [s.received[-1][1] for s in compiled.servos] == [2109, 2209, 2309]


@pytest.mark.parametrize(
    "faults",
    [{"loss": 0.2}, {"corrupt": 0.2}, {"delay_jitter": 0.0004}],
    ids=["loss", "corrupt", "jitter"],
)
def test_a_batch_s_status_packets_draw_the_bus_s_faults(faults):
    """With faults injected, a batch's status packets are scheduled one by one, as
    on the Python path: the same seed loses, garbles and delays the same ones."""
    compiled, python = buses(limits=(70, 70, 70))
    for bus in (compiled, python):
        bus.faults = sim.Faults(**faults, seed=5)
    ports = open_port(compiled), open_port(python)
    handler = dxl.PacketHandler(2.0)
    results = []
    for k in range(40):  # (the batch is made on the first cycle, used from the second)
        for command in cycles([(1, 2100 + k), (2, 2200 + k), (3, 2300 + k)], "read", 1):
            got = run(compiled, ports[0], handler, command)
            assert got == run(python, ports[1], handler, command), command
            assert compiled.now() == python.now(), command
            results.append(got)
    if "delay_jitter" not in faults:  # (jitter shows in the clocks, compared above)
        reads = [got for got in results if len(got) == 2]
        assert any(result != dxl.COMM_SUCCESS for result, _ in reads)  # some were hit


def test_state_reads_between_cycles_leave_the_batches_standing():
    """A host that reads a few servos' state a tick (sync reads of a window the kernel
    does not read, a new set of servos each time) between its cycles: the cycle's
    packets stay batched."""
    compiled, python = buses(limits=(70, 70, 70))
    ports = open_port(compiled), open_port(python)
    handler = dxl.PacketHandler(2.0)
    calls, in_cycles = per_servo_calls(compiled), []
    subsets = [[1], [2], [3], [1, 2], [2, 3], [1, 3], [3, 1], [2, 1], [3, 2], [1, 2, 3]]
    for k in range(30):
        goals = [(1, 2100 + k), (2, 2200 + k), (3, 2300 + k)]
        window = ("read window", subsets[k % len(subsets)])
        for command in [*cycles(goals, "fast read", 1), window]:
            got = run(compiled, ports[0], handler, command)
            assert got == run(python, ports[1], handler, command), command
            assert state(compiled) == state(python), command
            if command is not window and k > 0:  # (the first cycle makes the batches)
                in_cycles += calls
            calls.clear()  # (the window's read goes servo by servo)
    assert in_cycles == []
