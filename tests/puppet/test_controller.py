"""The controller on the simulated bus (virtual clock), read back through the SDK."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ik
import puppet
from puppet.control.state import TickClock

from .conftest import run, virtual_controller


def measured_q(description: puppet.Puppet, bus) -> np.ndarray:
    """The simulated servos' present positions, read as a host would, in model order."""
    import hw

    chain = hw.ServoChain(hw.Bus(bus.port_handler()), description.servos, clock=bus.now)
    chain.connect(configure=False)
    angles = dict(zip(chain.joints, chain.read_angles(), strict=True))
    return np.array([angles[joint] for joint in description.model.joint_names])


def test_drag_a_hand_with_both_feet_pinned_moves_the_servos_there():
    controller, bus = virtual_controller()
    description, model = controller.puppet, controller.model
    start = controller.tick().commanded
    feet = {link: model.link_pose(start, link)[:3, 3] for link in ("l_foot", "r_foot")}
    hand = model.link_pose(start, "l_hand")[:3, 3]
    target = hand + np.array([0.04, 0.02, 0.05])
    state = run(
        controller,
        bus,
        300,
        lambda k: controller.drag("l_hand", hand + (target - hand) * min(1.0, k / 150)),
    )
    assert state.dragging == "l_hand" and state.drag_error < 1e-3
    bus.advance(0.5)
    q = measured_q(description, bus)
    assert np.linalg.norm(model.link_pose(q, "l_hand")[:3, 3] - target) < 0.002
    for link, where in feet.items():
        assert np.linalg.norm(model.link_pose(q, link)[:3, 3] - where) < 0.002
    assert not state.faults


def test_start_up_from_an_arbitrary_measured_pose_does_not_jump():
    rng = np.random.default_rng(4)
    description = puppet.load("marionette")
    model = description.model
    q = rng.uniform(model.lower * 0.8, model.upper * 0.8)
    items = {}
    for spec in description.servos:
        if spec.joint in model.joint_names:
            ticks = round(spec.to_ticks(q[model.joint_index(spec.joint)]))
            items[spec.id] = {"present_position": ticks}
    controller, bus = virtual_controller(bus_items=items)
    state = run(controller, bus, 5)
    assert state.commanded == pytest.approx(q, abs=0.003)
    for servo in bus.servos:
        goals = [goal for _, goal in servo.received]
        present = items.get(servo.id, {}).get("present_position")
        if present is not None:
            assert max(abs(goal - present) for goal in goals) <= 2


def test_estop_leaves_every_servo_torque_off_until_resume():
    controller, bus = virtual_controller()
    hand = controller.model.link_pose(controller.tick().commanded, "l_hand")[:3, 3]
    run(controller, bus, 20, lambda k: controller.drag("l_hand", hand + [0.0, 0.0, 0.002 * k]))
    controller.estop()
    assert all(s.control_table["torque_enable"].value == 0 for s in bus.servos)
    received = [len(s.received) for s in bus.servos]
    state = run(controller, bus, 20, lambda k: controller.drag("l_hand", hand + [0.03, 0, 0]))
    assert state.estopped and not state.torque
    assert [len(s.received) for s in bus.servos] == received  # no goals while stopped
    controller.resume()
    state = run(controller, bus, 5)
    assert not state.estopped and state.torque
    assert all(s.control_table["torque_enable"].value == 1 for s in bus.servos)


def test_a_faulty_servo_is_reported_while_the_others_keep_following():
    controller, bus = virtual_controller(state_every=5)
    start = controller.tick().commanded
    hand = controller.model.link_pose(start, "l_hand")[:3, 3]
    bus.servo(8).inject("overload")  # head_pan
    bus.remove(9)  # head_tilt unplugged
    state = run(controller, bus, 150, lambda k: controller.drag("l_hand", hand + [0, 0, 0.03]))
    faults = {(f.joint, f.what) for f in state.faults}
    assert ("head_pan", "overload") in faults and ("head_tilt", "not answering") in faults
    arm = [controller.model.joint_index(j) for j in ("l_shoulder_pitch", "l_elbow")]
    assert state.measured[arm] == pytest.approx(state.commanded[arm], abs=0.02)
    assert state.drag_error < 1e-3


def test_a_blocked_servo_is_reported_as_stalled():
    controller, bus = virtual_controller(stall_time=0.3)
    controller.tick()
    bus.servo(12).external_load = 3.0  # l_elbow pushed far beyond its stall torque
    controller.set_joint("l_elbow", -1.5)
    state = run(controller, bus, 60)
    stalled = [f for f in state.faults if f.what == "stalled"]
    assert [f.joint for f in stalled] == ["l_elbow"]


def test_home_moves_at_the_safe_speed_and_set_joint_drives_the_jaw():
    controller, bus = virtual_controller(home_speed=0.5)
    controller.tick()
    controller.set_joint("l_elbow", -1.5)
    controller.set_joint("jaw", 0.4)
    state = run(controller, bus, 100)
    i = controller.model.joint_index("l_elbow")
    assert state.commanded[i] == pytest.approx(-1.5)
    assert state.direct_commanded["jaw"] == pytest.approx(0.4)
    assert state.direct_measured["jaw"] == pytest.approx(0.4, abs=0.01)
    controller.home()
    previous = state.commanded
    for _ in range(300):
        state = controller.tick()
        bus.advance(controller.period)
        assert np.max(np.abs(state.commanded - previous)) <= 0.5 * controller.period + 1e-12
        previous = state.commanded
    assert not state.homing
    assert state.commanded == pytest.approx(controller.puppet.home)
    assert state.direct_commanded["jaw"] == pytest.approx(0.0)


def test_commands_are_checked_in_the_callers_thread():
    controller, _ = virtual_controller()
    with pytest.raises(ik.ModelError, match="unknown link 'l_hnd'"):
        controller.drag("l_hnd", [0, 0, 0])
    with pytest.raises(ValueError, match="drag target is not finite"):
        controller.drag("l_hand", [0, math.nan, 0])
    with pytest.raises(puppet.DescriptionError, match="no servo joint 'tail'"):
        controller.set_joint("tail", 0.1)
    with pytest.raises(ValueError, match="priority must be one of"):
        controller.set_priority("hand_first")


def test_state_is_immutable_and_subscribers_get_every_tick():
    controller, bus = virtual_controller()
    seen = []
    unsubscribe = controller.subscribe(seen.append)
    controller.subscribe(lambda state: 1 / 0)  # a broken UI must not stop the loop
    run(controller, bus, 5)
    unsubscribe()
    run(controller, bus, 2)
    assert [s.tick for s in seen] == [0, 1, 2, 3, 4]
    state = seen[-1]
    with pytest.raises(ValueError):
        state.commanded[0] = 1.0
    with pytest.raises(TypeError):
        state.servos["l_knee"] = None
    assert state.timing.ticks == 5
    assert state.timing.period == pytest.approx(np.mean(np.diff([s.time for s in seen])))


def test_priority_and_pins_change_at_the_next_tick():
    controller, bus = virtual_controller()
    controller.tick()
    controller.set_priority("pins_first")
    controller.pin("head")
    controller.unpin("l_foot")
    state = controller.tick()
    assert state.priority == "pins_first"
    assert set(state.pins) == {"r_foot", "head"}


def test_threaded_loop_on_the_real_clock_stops_torque_off():
    description = puppet.load("arm7")
    chain, bus = puppet.open_chain(description, "sim")
    controller = puppet.Controller(description, chain)
    controller.start()
    tool = description.model.link_pose(controller.state.commanded, "tool")[:3, 3]
    controller.drag("tool", tool + [0.0, 0.02, -0.02])
    deadline = time.monotonic() + 10
    while controller.state.tick < 50:
        assert time.monotonic() < deadline and controller.running
        time.sleep(0.01)
    controller.stop()
    assert not controller.running and controller.error is None
    assert all(s.control_table["torque_enable"].value == 0 for s in bus.servos)
    chain.close()


def test_the_first_tick_of_a_start_is_not_an_overrun():
    """Its one-time costs (here a subscriber that takes 0.2 s once, four periods)
    come before the schedule starts; the ticks after it keep to the schedule."""
    ik.kernel_ready(timeout=None)  # its load would hold the GIL for a second mid-test
    description = puppet.load("arm7")
    chain, _ = puppet.open_chain(description, "sim")
    controller = puppet.Controller(description, chain, rate_hz=20.0)
    slow_once = [0.2]
    controller.subscribe(lambda state: time.sleep(slow_once.pop()) if slow_once else None)
    controller.start()
    deadline = time.monotonic() + 10
    while controller.state.tick < 6:
        assert time.monotonic() < deadline and controller.running
        time.sleep(0.01)
    controller.stop()
    chain.close()
    assert not slow_once and controller.state.timing.overruns == 0


def test_a_stream_of_goals_moves_the_servo_smoothly_between_ticks():
    """The time-based profile matched to the tick: inside each 10 ms tick the simulated
    horn keeps moving, at about the commanded speed, instead of stopping and starting."""
    controller, bus = virtual_controller()
    controller.tick()
    controller.set_joint("l_elbow", -1.8)
    horn = bus.servo(controller.puppet.servo("l_elbow").id)
    speeds = []
    start = bus.now()
    for tick in range(1, 22):
        controller.tick()
        while bus.now() < start + tick * controller.period:  # ticks every 10 ms of sim time
            bus.advance(min(0.001, start + tick * controller.period - bus.now()))
            horn.update(bus.now())
            if 5 <= tick < 20:
                speeds.append(abs(horn.drive.velocity) / horn.spec.ticks_per_rev * 2 * math.pi)
    commanded = controller.model.velocity_limit[controller.model.joint_index("l_elbow")]
    assert min(speeds) > 0.9 * commanded  # never slows down between goals
    assert max(speeds) < 1.1 * commanded  # nor lurches to catch up


def test_stop_then_tick_starts_again_from_the_measured_pose():
    controller, bus = virtual_controller()
    run(controller, bus, 3)
    controller.stop()
    assert all(s.control_table["torque_enable"].value == 0 for s in bus.servos)
    elbow = bus.servo(controller.puppet.servo("l_elbow").id)
    elbow.move_by_hand(elbow.read(132, 4) - 200)  # moved by hand while stopped
    state = run(controller, bus, 2)
    assert state.torque and all(s.control_table["torque_enable"].value == 1 for s in bus.servos)
    i = controller.model.joint_index("l_elbow")
    assert state.commanded[i] == pytest.approx(state.measured[i], abs=0.01)


def test_a_bus_that_goes_away_stops_the_loop_torque_off_after_the_grace():
    import hw

    description = puppet.load("arm7")
    serving = puppet.sim_bus(description).serve_pty()
    path = serving.__enter__()
    chain, _ = puppet.open_chain(description, path)
    controller = puppet.Controller(description, chain, bus_grace=0.2)
    controller.start()
    deadline = time.monotonic() + 10
    while controller.state.tick < 10:
        assert time.monotonic() < deadline
        time.sleep(0.01)
    serving.__exit__(None, None, None)  # the adapter is pulled out
    while controller.running:
        assert time.monotonic() < deadline, "the loop did not give up on a dead port"
        time.sleep(0.01)
    assert isinstance(controller.error, hw.BusError) and path in str(controller.error)
    chain.close()


def test_the_whole_stack_under_bus_faults_keeps_every_goal_within_limits():
    import sim

    description = puppet.load("marionette")
    bus = sim.SimBus(
        puppet.control.wiring.sim_servos(description),
        faults=sim.Faults(loss=0.02, corrupt=0.02, delay_jitter=0.0002, seed=7),
    )
    chain, _ = puppet.open_chain(description, "sim", bus=bus, clock=bus.now)
    controller = puppet.Controller(description, chain, clock=bus.now)
    hand = description.model.link_pose(controller.tick().commanded, "l_hand")[:3, 3]
    state = run(
        controller,
        bus,
        1500,
        lambda k: controller.drag(
            "l_hand", hand + 0.03 * np.array([0, math.sin(k / 60), 1 - math.cos(k / 60)])
        ),
    )
    assert state.tick == 1500 and controller.error is None
    for spec in chain.specs:
        low, high = spec.tick_limits
        received = bus.servo(spec.id).received
        goals = np.array([goal for _, goal in received])
        times = np.array([t for t, _ in received])
        assert low <= goals.min() and goals.max() <= high
        steps = np.abs(np.diff(goals)) * spec.servo.rad_per_tick
        assert np.all(steps <= spec.speed_limit * np.diff(times) + spec.servo.rad_per_tick)
    assert len(chain.missing) <= 1  # lost packets do not leave servos marked missing


def test_an_estop_after_a_resume_request_wins():
    controller, bus = virtual_controller()
    run(controller, bus, 2)
    controller.estop()
    controller.resume()
    controller.estop()  # pressed again before the resume reached a tick
    state = run(controller, bus, 3)
    assert state.estopped and all(s.control_table["torque_enable"].value == 0 for s in bus.servos)
    controller.resume()
    assert not run(controller, bus, 2).estopped


def test_a_started_controller_runs_blas_on_one_thread():
    """BLAS threads would take the core the loop needs; start() limits them to one."""
    from threadpoolctl import threadpool_info

    description = puppet.load("arm7")
    chain, _ = puppet.open_chain(description, "sim")
    controller = puppet.Controller(description, chain)
    controller.start()
    try:
        blas = [pool for pool in threadpool_info() if pool["user_api"] == "blas"]
        assert blas and all(pool["num_threads"] == 1 for pool in blas)
    finally:
        controller.stop()
        chain.close()


def test_tick_timing_is_numpys_mean_period_and_99th_percentile_jitter():
    """TickClock computes its statistics in plain Python; numpy is the reference."""

    @settings(max_examples=60, deadline=None)
    @given(st.lists(st.floats(0.0, 0.05), min_size=1, max_size=260))
    def check(periods):
        clock = TickClock(0.01, window=200)
        t = 0.0
        clock.record(t)
        for period in periods:
            t += period
            clock.record(t)
        timing = clock.timing()
        kept = np.diff(np.array(clock.starts))
        assert timing.period == pytest.approx(kept.mean(), rel=1e-9, abs=1e-12)
        expected = np.percentile(np.abs(kept - 0.01), 99)
        assert timing.jitter == pytest.approx(expected, rel=1e-9, abs=1e-12)
        assert timing.ticks == len(periods) + 1

    check()


def test_a_pin_on_z_is_posted_reported_recorded_and_bad_axes_refused():
    from puppet.control import commands as cmd

    controller, bus = virtual_controller()
    run(controller, bus, 2)
    controller.pin("r_hand", "z")
    state = run(controller, bus, 2)
    assert state.pin_axes["r_hand"] == "z" and "r_hand" in state.pins
    assert controller.solver.pins["r_hand"].axes == "z"
    with pytest.raises(ValueError, match="'w' is not made of"):
        controller.pin("r_hand", "w")
    text = cmd.to_json(cmd.Pin("r_hand", axes="xy rz"))
    assert cmd.from_json(text) == cmd.Pin("r_hand", None, "xy rz")
    assert cmd.from_json('{"command":"Pin","link":"r_hand","target":null}').axes == "pose"
    from puppet.performance.recorder import session_commands

    pins = {c.link: c for c in session_commands(controller) if isinstance(c, cmd.Pin)}
    assert pins["r_hand"].axes == "z"
