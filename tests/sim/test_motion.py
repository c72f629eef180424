"""Motion through the SDK: profile timing, Drive Mode, Homing Offset, modes, hand moves."""

from __future__ import annotations

import math

import dynamixel_sdk as dxl
import pytest

import sim

from .conftest import OK, open_port, signed

PROFILE_VELOCITY, PROFILE_ACCELERATION = 100, 20  # 0.229 rpm, 214.577 rev/min² units
V = PROFILE_VELOCITY * 0.229 / 60 * 4096  # ticks/s
A = PROFILE_ACCELERATION * 214.577 / 3600 * 4096  # ticks/s²


def trapezoid(distance: float, t: float, v: float = V, a: float = A) -> float:
    """The e-Manual's velocity-based profile from rest: ticks covered after t seconds."""
    t_acc = v / a
    if distance < v * t_acc:  # triangle: never reaches v
        t_acc = math.sqrt(distance / a)
        v = a * t_acc
    t_total = distance / v + t_acc
    if t <= t_acc:
        return 0.5 * a * t * t
    if t >= t_total:
        return distance
    if t <= t_total - t_acc:
        return 0.5 * a * t_acc**2 + v * (t - t_acc)
    return distance - 0.5 * a * (t_total - t) ** 2


@pytest.fixture
def twelve() -> sim.SimBus:
    servos = [
        sim.SimServo(
            i,
            return_delay_time=0,
            profile_velocity=PROFILE_VELOCITY,
            profile_acceleration=PROFILE_ACCELERATION,
        )
        for i in range(1, 13)
    ]
    return sim.SimBus(servos)


@pytest.mark.parametrize("fast", [False, True])
def test_sync_written_goals_arrive_with_the_profile_timing(twelve, ph2, fast):
    port = open_port(twelve)
    torque = dxl.GroupSyncWrite(port, ph2, 64, 1)
    goals = dxl.GroupSyncWrite(port, ph2, 116, 4)
    read = dxl.GroupSyncRead(port, ph2, 132, 4)
    for i in range(1, 13):
        torque.addParam(i, [1])
        goals.addParam(i, list((2048 + 150 * i).to_bytes(4, "little")))
        read.addParam(i)
    assert torque.txPacket() == OK and goals.txPacket() == OK
    started = twelve.servo(1).received[-1][0]
    assert all(s.received[-1] == (started, 2048 + 150 * s.id) for s in twelve.servos)
    moving_seen = False
    for _ in range(30):
        twelve.advance(0.05)
        sampled = twelve.now() + (14 + 12) * 10e-6  # the servos read when the request ends
        assert (read.fastSyncRead() if fast else read.txRxPacket()) == OK
        for i in range(1, 13):
            expected = 2048 + trapezoid(150 * i, sampled - started)
            assert read.getData(i, 132, 4) == pytest.approx(expected, abs=3)
        moving_seen |= ph2.read1ByteTxRx(port, 12, 122)[0] == 1
    assert moving_seen
    assert ph2.read1ByteTxRx(port, 12, 122)[0] == 0  # Moving cleared at the goal


def test_present_velocity_during_the_cruise(twelve, ph2):
    port = open_port(twelve)
    ph2.write1ByteTxRx(port, 1, 64, 1)
    ph2.write4ByteTxRx(port, 1, 116, 4000)
    twelve.advance(0.6)
    assert ph2.read4ByteTxRx(port, 1, 128)[0] == PROFILE_VELOCITY


def test_time_based_profile_arrives_on_time(ph2):
    bus = sim.SimBus(
        [sim.SimServo(1, drive_mode=4, profile_velocity=1000, profile_acceleration=250)]
    )
    port = open_port(bus)
    ph2.write1ByteTxRx(port, 1, 64, 1)
    ph2.write4ByteTxRx(port, 1, 116, 3048)
    start = bus.servo(1).received[-1][0]
    bus.advance(0.5 - (bus.now() - start))
    assert ph2.read4ByteTxRx(port, 1, 132)[0] == pytest.approx(2548, abs=3)
    bus.advance(0.51)
    assert ph2.read4ByteTxRx(port, 1, 132)[0] == 3048
    assert ph2.read1ByteTxRx(port, 1, 122)[0] == 0


def test_velocity_limit_caps_the_profile(ph2):
    bus = sim.SimBus([sim.SimServo(1, velocity_limit=50, profile_velocity=200)])
    port = open_port(bus)
    ph2.write1ByteTxRx(port, 1, 64, 1)
    ph2.write4ByteTxRx(port, 1, 116, 4000)
    bus.advance(0.5)
    assert ph2.read4ByteTxRx(port, 1, 128)[0] == 50


def test_homing_offset_and_reverse_drive_mode(ph2):
    bus = sim.SimBus([sim.SimServo(1)])
    port = open_port(bus)
    ph2.write4ByteTxRx(port, 1, 20, 1000)
    assert ph2.read4ByteTxRx(port, 1, 132)[0] == 3048  # Present = horn + offset
    ph2.write1ByteTxRx(port, 1, 10, 1)
    assert signed(ph2.read4ByteTxRx(port, 1, 132)[0]) == -1048  # Present = -horn + offset
    ph2.write4ByteTxRx(port, 1, 48, 4095)
    ph2.write4ByteTxRx(port, 1, 52, 0)
    ph2.write1ByteTxRx(port, 1, 11, 4)  # extended: negative goals allowed
    ph2.write1ByteTxRx(port, 1, 64, 1)
    ph2.write4ByteTxRx(port, 1, 116, (-548) & 0xFFFFFFFF)
    bus.advance(2.0)
    assert signed(ph2.read4ByteTxRx(port, 1, 132)[0]) == -548
    assert bus.servo(1).drive.theta == pytest.approx(1548)  # the horn turned the other way


def test_extended_position_mode_turns_many_times(ph2):
    bus = sim.SimBus([sim.SimServo(1, operating_mode=4)])
    port = open_port(bus)
    ph2.write1ByteTxRx(port, 1, 64, 1)
    assert ph2.write4ByteTxRx(port, 1, 116, 2048 + 5 * 4096) == (OK, 0)
    bus.advance(5.0)
    assert ph2.read4ByteTxRx(port, 1, 132)[0] == 2048 + 5 * 4096


def test_position_mode_refuses_multi_turn_goals(ph2):
    port = open_port(sim.SimBus([sim.SimServo(1, torque_enable=1)]))
    assert ph2.write4ByteTxRx(port, 1, 116, 5000) == (OK, 6)


def test_torque_off_servo_is_moved_by_hand_and_holds_when_torque_comes_on(ph2):
    bus = sim.SimBus([sim.SimServo(1)])
    port = open_port(bus)
    bus.servo(1).move_by_hand(1234)
    assert ph2.read4ByteTxRx(port, 1, 132)[0] == 1234
    ph2.write1ByteTxRx(port, 1, 64, 1)
    assert ph2.read4ByteTxRx(port, 1, 116)[0] == 1234  # goal follows present: no jump
    bus.advance(1.0)
    assert ph2.read4ByteTxRx(port, 1, 132)[0] == 1234
    bus.servo(1).move_by_hand(1500)  # pushed with torque on: it pulls back
    bus.advance(1.0)
    assert ph2.read4ByteTxRx(port, 1, 132)[0] == 1234


def test_ax12_moves_at_moving_speed(ph1):
    bus = sim.SimBus([sim.SimServo(1, "AX-12A", moving_speed=100)], protocol=1.0)
    port = open_port(bus)
    ph1.write1ByteTxRx(port, 1, 24, 1)
    ph1.write2ByteTxRx(port, 1, 30, 900)
    bus.advance(0.5)
    speed = 100 * 0.111 / 60 * 1024 * 360 / 300  # ticks/s
    assert ph1.read2ByteTxRx(port, 1, 38)[0] == pytest.approx(100, abs=1)
    assert ph1.read2ByteTxRx(port, 1, 36)[0] == pytest.approx(512 + 0.5 * speed, abs=6)
    bus.advance(5.0)
    assert ph1.read2ByteTxRx(port, 1, 36)[0] == 900
