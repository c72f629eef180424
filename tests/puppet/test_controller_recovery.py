"""Servos that come back: from outside their limits, from a lossy resume, from a hand,
from an unplug or a power bounce. Each fault here was found by a fuzz (issue 30).

Judged by what the simulated servos received (goals, Torque Enable, registers),
read through the real dynamixel-sdk, and by `state.faults`.
"""

from __future__ import annotations

import pytest

import sim
from hw.configure import desired_items

from .conftest import run, torque_values, virtual_controller


def ticks_of(spec, angle: float) -> int:
    return round(spec.to_ticks(angle))


def angle_of(spec, ticks: float) -> float:
    return spec.to_angle(ticks)


def assert_comes_back_at_speed(controller, bus, joint: str, start: float, since: int = 0):
    """Every goal `joint` received from `since` on stays between where it started
    (rad) and its range, and within its speed limit of the one before."""
    spec = controller.puppet.servo(joint)
    k = controller.layout.slot(joint)
    speed = controller.layout.speed[k]
    low, high = controller.layout.lower[k], controller.layout.upper[k]
    tick = spec.servo.rad_per_tick
    goals = list(bus.servo(spec.id).received)[since:]
    assert goals, f"{joint} received no goal"
    previous_t, previous = goals[0][0] - controller.period, start
    for when, goal in goals:
        angle = angle_of(spec, goal)
        assert min(low, start) - tick <= angle <= max(high, start) + tick, (joint, angle)
        step = abs(angle - previous)
        assert step <= speed * (when - previous_t) + 1.01 * tick, (joint, previous, angle)
        previous_t, previous = when, angle


def position(bus, spec) -> float:
    return angle_of(spec, bus.servo(spec.id).control_table["present_position"].value)


# ---- fault 1: narrowed servo limits -------------------------------------------------------


@pytest.mark.parametrize(
    ("joint", "angle"), [("head_tilt", 1.2), ("head_tilt", -1.0), ("jaw", -1.0)]
)
def test_a_joint_outside_its_servo_limits_at_power_up_comes_back_at_its_speed(joint, angle):
    """hw clamped the measured position into the tick limits before rate-limiting:
    head_tilt (±0.6) standing at 1.2 rad got 0.5998 as its first goal."""
    controller, bus = virtual_controller()
    spec = controller.puppet.servo(joint)
    bus.servo(spec.id).move_by_hand(ticks_of(spec, angle))
    run(controller, bus, 150)
    assert_comes_back_at_speed(controller, bus, joint, angle)
    k = controller.layout.slot(joint)
    low, high = controller.layout.lower[k], controller.layout.upper[k]
    assert low - 0.01 <= position(bus, spec) <= high + 0.01  # the servo took the goals
    assert not controller.state.faults


@pytest.mark.parametrize(("joint", "angle"), [("head_tilt", 1.2), ("jaw", -1.0), ("jaw", 1.4)])
def test_a_joint_pushed_outside_its_servo_limits_during_an_estop_comes_back_at_its_speed(
    joint, angle
):
    controller, bus = virtual_controller()
    run(controller, bus, 5)
    controller.estop()
    run(controller, bus, 3)
    spec = controller.puppet.servo(joint)
    bus.servo(spec.id).move_by_hand(ticks_of(spec, angle))
    since = len(bus.servo(spec.id).received)
    controller.resume()
    run(controller, bus, 150)
    assert_comes_back_at_speed(controller, bus, joint, angle, since)
    k = controller.layout.slot(joint)
    assert controller.layout.lower[k] - 0.01 <= position(bus, spec)
    assert position(bus, spec) <= controller.layout.upper[k] + 0.01


def test_servo_limits_widened_for_the_way_back_are_narrowed_again_at_the_next_resume():
    controller, bus = virtual_controller()
    spec = controller.puppet.servo("head_tilt")
    servo = bus.servo(spec.id)
    servo.move_by_hand(ticks_of(spec, 1.2))
    run(controller, bus, 2)
    table = servo.control_table
    assert table["max_position_limit"].value >= ticks_of(spec, 1.2) - 1  # the way back
    run(controller, bus, 100)
    controller.estop()
    controller.resume()
    run(controller, bus, 2)
    low, high = spec.tick_limits
    assert (table["min_position_limit"].value, table["max_position_limit"].value) == (low, high)


# ---- fault 2: a lossy resume ---------------------------------------------------------------


@pytest.mark.parametrize("seed", range(12))
def test_a_resume_on_a_lossy_bus_never_snaps_a_joint_back_to_its_pre_stop_pose(seed):
    """If the position read was lost during the resume, torque came on and the stale
    goal was the start: l_elbow moved by hand to -1.7 rad got -0.649 first."""
    controller, bus = virtual_controller()
    run(controller, bus, 5)
    controller.estop()
    run(controller, bus, 3)
    spec = controller.puppet.servo("l_elbow")
    bus.servo(spec.id).move_by_hand(ticks_of(spec, -1.7))
    since = {s.id: len(s.received) for s in bus.servos}
    start = {s.joint: position(bus, s) for s in controller.puppet.servos}
    controller.resume()
    bus.faults = sim.Faults(loss=0.25, seed=seed)
    run(controller, bus, 1)  # the resume's tick, lossy
    bus.faults = sim.Faults()
    run(controller, bus, 60)
    for s in controller.puppet.servos:
        assert_comes_back_at_speed(controller, bus, s.joint, start[s.joint], since[s.id])
    assert torque_values(bus) == [1] * len(bus.servos)


def stopped(joint: str):
    """A controller after a few ticks and an e-stop: (controller, bus, spec, servo) of
    `joint`."""
    controller, bus = virtual_controller()
    run(controller, bus, 5)
    controller.estop()
    run(controller, bus, 2)
    spec = controller.puppet.servo(joint)
    return controller, bus, spec, bus.servo(spec.id)


def test_a_servo_that_is_not_read_at_resume_stays_off_until_it_is():
    controller, bus, spec, servo = stopped("l_elbow")
    servo.move_by_hand(ticks_of(spec, -1.7))
    servo.inject("silent", 0.3)  # through the resume: it comes back, missing or not
    since = len(servo.received)
    controller.resume()
    run(controller, bus, 1)
    assert servo.control_table["torque_enable"].value == 0
    run(controller, bus, 60)
    assert servo.control_table["torque_enable"].value == 1
    assert_comes_back_at_speed(controller, bus, "l_elbow", -1.7, since)


# ---- fault 7: by hand with a silent servo -------------------------------------------------


@pytest.mark.parametrize("silence", [0.05, 0.3, 1.0])
def test_a_joint_taken_by_hand_while_its_servo_is_silent_is_released_once_it_answers(silence):
    """The torque-off was sent once and never read back: a servo silent for 0.3 s
    kept torque on indefinitely, with nothing in state.faults."""
    controller, bus = virtual_controller()
    run(controller, bus, 5)
    spec = controller.puppet.servo("l_elbow")
    servo = bus.servo(spec.id)
    servo.inject("silent", silence)
    controller.by_hand(["l_elbow"])
    state = run(controller, bus, 2)
    assert "l_elbow" not in state.by_hand  # not released yet: the UIs must not say so
    assert "l_elbow" in {f.joint for f in state.faults}
    run(controller, bus, round(silence / controller.period) + 20)
    assert servo.control_table["torque_enable"].value == 0
    state = run(controller, bus, 2)
    assert "l_elbow" in state.by_hand
    assert "l_elbow" not in {f.joint for f in state.faults}


@pytest.mark.parametrize("seed", range(8))
def test_a_release_by_hand_on_a_lossy_bus_is_repeated_until_it_holds(seed):
    controller, bus = virtual_controller()
    run(controller, bus, 5)
    bus.faults = sim.Faults(loss=0.3, seed=seed)
    controller.by_hand(["l_elbow", "jaw"])
    run(controller, bus, 10)
    bus.faults = sim.Faults()
    state = run(controller, bus, 3)
    for joint in ("l_elbow", "jaw"):
        spec = controller.puppet.servo(joint)
        assert bus.servo(spec.id).control_table["torque_enable"].value == 0, joint
        assert joint in state.by_hand


# ---- fault 8: a servo that rejoins --------------------------------------------------------


def test_a_rejoined_servo_starts_from_where_it_is_and_never_leaves_its_range():
    """The torso pushed to 3.1 rad (range ±1.5), unplugged on its way back, turned to
    1.4 rad by hand and replugged was driven out to 2.23 rad by a stale command."""
    controller, bus = virtual_controller()
    run(controller, bus, 5)
    controller.estop()
    spec = controller.puppet.servo("torso_yaw")
    servo = bus.servo(spec.id)
    servo.move_by_hand(ticks_of(spec, 3.1))
    controller.resume()
    run(controller, bus, 10)  # on its way back at 3 rad/s
    bus.remove(spec.id)
    run(controller, bus, 10)
    assert "torso_yaw" in controller.chain.missing
    servo.move_by_hand(ticks_of(spec, 1.4))
    since = len(servo.received)
    bus.add(servo)
    run(controller, bus, 60)
    assert "torso_yaw" not in controller.chain.missing
    assert_comes_back_at_speed(controller, bus, "torso_yaw", 1.4, since)
    k = controller.layout.slot("torso_yaw")
    goals = [angle_of(spec, g) for _, g in list(servo.received)[since:]]
    assert max(goals) <= controller.layout.upper[k] + 1e-3


# ---- fault 9: telemetry on a jittery bus --------------------------------------------------


def test_every_servo_gets_telemetry_on_a_jittery_bus():
    """With 2 ms reply jitter and state_every=1, r_wrist and jaw got telemetry on 0 %
    of ticks: their faults were never reported."""
    controller, bus = virtual_controller(state_every=1)
    bus.faults = sim.Faults(delay_jitter=0.002, seed=3)
    seen = dict.fromkeys(controller.chain.joints, 0)
    for _ in range(100):
        state = run(controller, bus, 1)
        for joint in state.servos:
            seen[joint] += 1
    assert min(seen.values()) >= 10, seen


@pytest.mark.parametrize("joint", ["r_wrist", "jaw"])
def test_a_fault_of_the_last_servo_on_a_jittery_bus_is_reported_in_bounded_time(joint):
    controller, bus = virtual_controller(state_every=1)
    bus.faults = sim.Faults(delay_jitter=0.002, seed=5)
    run(controller, bus, 5)
    spec = controller.puppet.servo(joint)
    bus.servo(spec.id).inject("overheating")
    reported = None
    for k in range(60):
        state = run(controller, bus, 1)
        if (joint, "overheating") in {(f.joint, f.what) for f in state.faults}:
            reported = k
            break
    assert reported is not None and reported <= 40


@pytest.mark.parametrize("seed", range(10))
def test_an_estop_on_a_lossy_jittery_bus_is_confirmed_by_every_servo_within_a_few_ticks(seed):
    """A servo whose read-back was lost counted as confirmed: on a 30 % lossy bus the
    jaw kept torque on for 12 ticks after an e-stop."""
    controller, bus = virtual_controller(state_every=1)
    run(controller, bus, 5)
    bus.faults = sim.Faults(loss=0.3, delay_jitter=0.002, seed=seed)
    controller.estop()
    run(controller, bus, 3)
    assert torque_values(bus) == [0] * len(bus.servos)


# ---- fault 10: a power bounce -------------------------------------------------------------


def profile_velocity(controller, joint: str) -> int:
    """The Profile Velocity hw sets on the joint's servo (its spec as the chain has it)."""
    return dict(desired_items(controller.chain.spec(joint)))["profile_velocity"]


def bounce(controller, bus, joint: str):
    """Power the servo off and on between two reads (RAM back to defaults)."""
    spec = controller.puppet.servo(joint)
    servo = bus.servo(spec.id)
    servo.reboot(bus.now())
    bus.advance(sim.servo.BOOT_S + 0.005)
    return servo


@pytest.mark.parametrize("joint", ["l_elbow", "jaw", "head_tilt"])
def test_a_servo_that_bounces_is_set_up_again_before_its_torque_comes_back(joint):
    """After a bounce shorter than three reads its Bus Watchdog and Profile Velocity
    stayed 0, and an estop and resume turned torque on with them still 0."""
    controller, bus = virtual_controller()
    run(controller, bus, 5)
    servo = bounce(controller, bus, joint)
    table = servo.control_table
    assert table["profile_velocity"].value == 0  # the bounce's defaults
    run(controller, bus, 2 * controller.state_every)
    assert table["profile_velocity"].value == profile_velocity(controller, joint)
    assert table["bus_watchdog"].value > 0
    assert table["torque_enable"].value == 1  # driving again, from where it is
    faults = run(controller, bus, 2).faults
    assert joint not in {f.joint for f in faults}


def test_a_bounce_during_an_estop_is_set_up_again_at_the_resume():
    controller, bus = virtual_controller(state_every=1000)  # telemetry never sees it
    run(controller, bus, 5)
    controller.estop()
    run(controller, bus, 2)
    servo = bounce(controller, bus, "l_elbow")
    controller.resume()
    run(controller, bus, 1)
    table = servo.control_table
    assert table["torque_enable"].value == 1
    assert table["profile_velocity"].value == profile_velocity(controller, "l_elbow")
    assert table["bus_watchdog"].value > 0


def test_a_servo_that_missed_the_estop_is_turned_off_as_soon_as_it_hears_again():
    """While hw still listed it as missing (until its next probe), nothing sent it the
    torque-off it missed: it drove on."""
    controller, bus = virtual_controller()
    controller.chain.probe_every = 50  # probes far apart, as on a chain with many missing
    run(controller, bus, 5)
    spec = controller.puppet.servo("l_knee")
    servo = bus.servo(spec.id)
    servo.inject("silent", 0.2)
    run(controller, bus, 5)  # missing now
    assert "l_knee" in controller.chain.missing
    controller.estop()
    run(controller, bus, 2)
    assert servo.control_table["torque_enable"].value == 1  # it did not hear
    end = bus.now() + 0.2
    while bus.now() < end:
        run(controller, bus, 1)
    run(controller, bus, 2)
    assert "l_knee" in controller.chain.missing  # not probed yet
    assert servo.control_table["torque_enable"].value == 0


def test_a_shut_down_servo_read_late_after_a_resume_stays_off_and_is_said_once(caplog):
    controller, bus, spec, servo = stopped("l_elbow")
    servo.inject("electrical_shock", 0.05)  # latched: it refuses torque until rebooted
    servo.inject("silent", 0.3)  # not read at the resume: missing, then back
    controller.resume()
    with caplog.at_level("WARNING", logger="hw"):
        state = run(controller, bus, 60)
    assert servo.control_table["torque_enable"].value == 0
    assert ("l_elbow", "electrical_shock") in {(f.joint, f.what) for f in state.faults}
    said = [r for r in caplog.records if "l_elbow" in r.getMessage() and "torque" in r.getMessage()]
    assert len(said) <= 2, [r.getMessage() for r in said]
    controller.chain.reboot(["l_elbow"])  # the error cleared: torque comes back
    state = run(controller, bus, 10)
    assert servo.control_table["torque_enable"].value == 1
    assert "l_elbow" not in {f.joint for f in state.faults}
