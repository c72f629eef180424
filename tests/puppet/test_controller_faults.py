"""One test per fault that trying the controller as a user, and fuzzing it, found.

Each ran red on the controller before the redesign around one servo vector and
a pure motion step (puppet.control.motion). Judged by what the simulated servos hold or
received, read through the real dynamixel-sdk.
"""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest

import ik
import puppet
import sim

from .conftest import await_ticks, run, torque_values, virtual_controller


def goal_steps(controller, bus):
    """Per servo joint: (largest goal step between consecutive goals, rad, and its
    allowance: the joint's speed limit times the time between them, plus one tick)."""
    out = {}
    layout = controller.layout
    for k, joint in enumerate(layout.joints):
        spec = controller.puppet.servo(joint)
        received = bus.servo(spec.id).received
        t = np.array([when for when, _ in received])
        goals = np.array([goal for _, goal in received], dtype=float)
        if len(goals) < 2:
            continue
        step = np.abs(np.diff(goals)) * spec.servo.rad_per_tick
        allowed = layout.speed[k] * np.diff(t) + spec.servo.rad_per_tick
        out[joint] = float(np.max(step - allowed))
    return out


# ---- emergency stop ----------------------------------------------------------------------


def test_estop_before_the_first_tick_keeps_every_servo_torque_off():
    controller, bus = virtual_controller()
    controller.estop()
    state = run(controller, bus, 1)
    assert state.estopped and not state.torque
    assert torque_values(bus) == [0] * len(bus.servos)
    assert all(not s.received for s in bus.servos)  # no goal was ever sent
    controller.resume()
    state = run(controller, bus, 2)
    assert state.torque and not state.estopped
    assert torque_values(bus) == [1] * len(bus.servos)


def test_estop_during_start_on_the_real_clock_cuts_torque_before_start_returns():
    description = puppet.load("marionette")
    chain, bus = puppet.open_chain(description, "sim")
    controller = puppet.Controller(description, chain)
    connecting = threading.Event()
    identify = chain._identify

    def identify_and_tell(spec):
        connecting.set()
        return identify(spec)

    chain._identify = identify_and_tell
    starting = threading.Thread(target=controller.start)
    starting.start()
    assert connecting.wait(10)
    controller.estop()
    mid_connect = not chain._connected  # the estop did not wait for the whole connect
    starting.join()
    try:
        await_ticks(controller, 5)
        assert mid_connect
        assert controller.state.estopped and not controller.state.torque
        assert torque_values(bus) == [0] * len(bus.servos)
    finally:
        controller.stop()
        chain.close()


def test_an_estop_right_after_a_resume_always_wins_on_the_real_clock():
    description = puppet.load("arm7")
    chain, bus = puppet.open_chain(description, "sim")
    controller = puppet.Controller(description, chain)
    controller.start()
    rng = np.random.default_rng(3)
    try:
        for _ in range(40):
            controller.estop()
            controller.resume()
            time.sleep(rng.uniform(0.0, 0.012))
            controller.estop()
            await_ticks(controller, 2)
            assert controller.state.estopped and not controller.state.torque
            assert torque_values(bus) == [0] * len(bus.servos)
    finally:
        controller.stop()
        chain.close()


def test_a_lost_estop_packet_is_sent_again_until_the_servos_confirm():
    controller, bus = virtual_controller()
    run(controller, bus, 2)
    bus.faults = sim.Faults(loss=1.0, seed=1)  # the torque-off sync write is lost
    controller.estop()
    bus.faults = sim.Faults()
    assert 1 in torque_values(bus)
    state = run(controller, bus, 1)
    assert state.estopped and torque_values(bus) == [0] * len(bus.servos)


# ---- commands that passed post() and crashed the loop ------------------------------------


@pytest.mark.parametrize(
    "position, rotation, message",
    [
        ([0.0, 0.05, 0.15], np.diag([1.0, 1.0, -1.0]), "mirror"),
        ([0.0, 0.05, 0.15], np.eye(3) + 3e-6, "not a rotation matrix"),
        ([1e308] * 3, None, "further than"),
    ],
)
def test_bad_drags_are_refused_when_posted_and_by_the_solver(position, rotation, message):
    controller, _ = virtual_controller()
    with pytest.raises(ValueError, match=message):
        controller.drag("l_hand", position, rotation)
    solver = ik.PinDragSolver(controller.model)
    with pytest.raises(ik.SolverError, match=message):
        solver.drag("l_hand", position, rotation)


def test_an_error_in_the_motion_step_holds_the_pose_and_the_loop_goes_on():
    controller, bus = virtual_controller()
    run(controller, bus, 2)

    def broken(vector, dt, measured=None):
        raise RuntimeError("a bug in a new task")

    controller.motion.step = broken
    held = controller.state.commanded.copy()
    state = run(controller, bus, 5)
    assert state.error == "RuntimeError: a bug in a new task"
    assert np.array_equal(state.commanded, held) and state.torque
    assert np.all(np.isfinite(state.measured[controller.layout.ik_coords]))


def test_start_after_the_loop_gave_up_turns_torque_on_and_clears_the_error():
    import hw

    description = puppet.load("arm7")
    chain, bus = puppet.open_chain(description, "sim")
    controller = puppet.Controller(description, chain, bus_grace=0.1)
    controller.start()
    await_ticks(controller, 5)
    deadline = time.monotonic() + 10
    chain.bus.port.closePort()  # every transaction now fails
    while controller.running:
        assert time.monotonic() < deadline
        time.sleep(0.01)
    assert isinstance(controller.error, hw.BusError)
    chain.bus.open()
    controller.start()
    try:
        tick = controller.state.tick
        while controller.state.tick < tick + 5:
            assert time.monotonic() < deadline
            time.sleep(0.01)
        assert controller.error is None and controller.state.torque
        assert torque_values(bus) == [1] * len(bus.servos)
        assert not [f for f in controller.state.faults if f.what == "stalled"]
    finally:
        controller.stop()
        chain.close()


# ---- speed -------------------------------------------------------------------------------


def test_a_jog_during_a_drag_never_adds_up_past_the_joint_speed_limit():
    controller, bus = virtual_controller()
    start = controller.tick().commanded
    hand = controller.model.link_pose(start, "l_hand")[:3, 3]
    knee = controller.model.joint_index("l_knee")
    controller.set_joint("l_knee", start[knee] - 0.8)

    def drag(k):
        controller.drag("l_hand", hand + [0.0, 0.04 * np.sin(k / 10), 0.03])

    run(controller, bus, 80, drag)
    over = goal_steps(controller, bus)
    assert max(over.values()) <= 1e-9, over


def test_resume_with_a_joint_pushed_past_its_limit_brings_it_back_at_its_speed():
    controller, bus = virtual_controller()
    run(controller, bus, 2)
    controller.estop()
    spec = controller.puppet.servo("l_elbow")  # URDF range [-2.0, 0.1], 6 rad/s
    elbow = bus.servo(spec.id)
    elbow.move_by_hand(round(spec.to_ticks(0.9)))  # 0.8 rad past the URDF's upper limit
    for servo in bus.servos:
        servo.received.clear()
    controller.resume()
    state = run(controller, bus, 40)
    i = controller.model.joint_index("l_elbow")
    assert state.commanded[i] <= controller.model.upper[i] + 1e-12
    first = elbow.received[0][1] * spec.servo.rad_per_tick
    step = controller.model.velocity_limit[i] * controller.period + spec.servo.rad_per_tick
    assert abs(first - round(spec.to_ticks(0.9)) * spec.servo.rad_per_tick) <= step
    over = goal_steps(controller, bus)
    assert max(over.values()) <= 1e-9, over


# ---- home and jogs through the solver ----------------------------------------------------


def test_home_is_not_undone_by_a_pin_taken_before_it():
    controller, bus = virtual_controller(home_speed=2.0)
    start = controller.tick().commanded
    hand = controller.model.link_pose(start, "l_hand")[:3, 3]
    run(controller, bus, 80, lambda k: controller.drag("l_hand", hand + [0.0, 0.02, 0.04]))
    controller.release()
    controller.pin("l_hand")
    controller.home()
    state = run(controller, bus, 300)
    assert not state.homing and "l_hand" in state.pins
    home = controller.puppet.home
    assert np.max(np.abs(state.commanded - home)) < 1e-3
    state = run(controller, bus, 100)
    assert np.max(np.abs(state.commanded - home)) < 1e-3  # and it stays there


def test_a_jog_that_cannot_arrive_says_blocked_and_one_that_can_says_reached():
    controller, bus = virtual_controller()
    controller.set_priority("pins_first")
    controller.pin("pelvis")  # with the feet: the left leg cannot bend at all
    start = run(controller, bus, 2).commanded
    knee = controller.model.joint_index("l_knee")
    target = start[knee] - 0.4
    controller.set_joint("l_knee", target)
    seen = []
    run(controller, bus, 200, lambda k: seen.append(controller.state.jog))
    jog = controller.state.jog
    assert jog is not None and jog.joint == "l_knee" and jog.target == pytest.approx(target)
    assert jog.blocked and not jog.reached
    assert abs(controller.state.commanded[knee] - target) > 1e-3
    assert not any(j is not None and j.reached for j in seen)

    controller.set_priority("drag_first")  # the jog wins; the pins give way
    controller.set_joint("l_knee", target)
    assert run(controller, bus, 1).jog == puppet.Jog("l_knee", target)  # a new jog, active
    reached = []
    run(controller, bus, 200, lambda k: reached.append(controller.state))
    done = [s for s in reached if s.jog is not None and s.jog.reached]
    assert done and abs(done[0].commanded[knee] - target) <= 1e-3
    assert controller.state.jog is None  # an arrived jog is no longer active


# ---- faults reported as what they are ----------------------------------------------------


def test_a_servo_replugged_as_another_model_says_which_model_answers():
    controller, bus = virtual_controller()
    run(controller, bus, 2)
    spec = controller.puppet.servo("head_pan")
    bus.remove(spec.id)
    run(controller, bus, 5)
    bus.add(sim.SimServo(spec.id, "XL430-W250"))
    state = run(controller, bus, 20)
    faults = {(f.joint, f.what) for f in state.faults}
    assert ("head_pan", "wrong model: XL430-W250 answers") in faults


def test_torque_cut_from_outside_is_reported_as_torque_off():
    controller, bus = virtual_controller()
    run(controller, bus, 2)
    spec = controller.puppet.servo("l_elbow")
    item = bus.servo(spec.id).control_table["torque_enable"]
    bus.servo(spec.id).write(item.address, item.size, 0)  # another program on the bus
    state = run(controller, bus, 2 * controller.state_every)
    assert ("l_elbow", "torque off") in {(f.joint, f.what) for f in state.faults}
    assert state.torque  # the others still drive
    for servo in bus.servos:
        servo.write(item.address, item.size, 0)
    state = run(controller, bus, 2 * controller.state_every)
    assert not state.torque


def test_two_servos_answering_to_one_id_are_named_as_such():
    controller, bus = virtual_controller()
    run(controller, bus, 2)
    controller.estop()
    moved = controller.puppet.servo("head_pan")
    other = controller.puppet.servo("head_tilt")
    item = bus.servo(moved.id).control_table["id"]
    bus.servo(moved.id).write(item.address, item.size, other.id)  # ID rewritten by hand
    controller.resume()
    state = run(controller, bus, 60)
    faults = {(f.joint, f.what) for f in state.faults}
    assert ("head_pan", "not answering") in faults
    assert ("head_tilt", f"garbled answers: two servos on ID {other.id}?") in faults


def test_a_lossy_bus_costs_retries_not_missing_servos():
    """5 % loss and 5 % corruption: every seed connects, no plugged-in servo is flagged
    missing for more than 3 ticks in a row (bench/lossy_bus.py measures the rate)."""
    description = puppet.load("marionette")
    for seed in range(3):
        faults = sim.Faults(loss=0.05, corrupt=0.05, seed=seed)
        bus = sim.SimBus(puppet.control.wiring.sim_servos(description), faults=faults)
        chain, _ = puppet.open_chain(description, "sim", bus=bus, clock=bus.now)
        controller = puppet.Controller(description, chain, clock=bus.now)
        runs: dict[str, int] = {}
        for _ in range(300):
            controller.tick()
            bus.advance(controller.period)
            runs = {joint: runs.get(joint, 0) + 1 for joint in chain.missing}
            assert max(runs.values(), default=0) <= 3, (seed, runs)
        chain.close()


def test_torque_off_on_purpose_is_no_fault_when_it_comes_back_on():
    """An e-stop turns torque off on purpose; after resume, the telemetry read while it
    was off (a few servos a tick) must not report "torque off" until each servo's
    turn to be read comes round again."""
    controller, bus = virtual_controller(state_every=6)
    run(controller, bus, 12)  # every servo's telemetry read, torque on
    controller.estop()
    run(controller, bus, 12)  # and read again, torque off
    controller.resume()
    seen = []
    for _ in range(12):
        seen.extend(controller.tick().faults)
        bus.advance(controller.period)
    assert torque_values(bus) == [1] * len(bus.servos)
    assert not [f for f in seen if f.what == "torque off"]


# ---- issue 30: safety faults found by the fuzz ------------------------------------------


def test_a_posted_resume_loses_to_a_later_estop():
    """post(Resume()) with its default estop=None was honoured whatever e-stops came
    after it: the last of resume and e-stop wins, however it is posted."""
    controller, bus = virtual_controller()
    run(controller, bus, 3)
    controller.estop()
    run(controller, bus, 3)
    controller.post(puppet.Resume())
    controller.estop()  # after the resume, before its tick
    state = run(controller, bus, 5)
    assert state.estopped and not state.torque
    assert torque_values(bus) == [0] * len(bus.servos)
    controller.post(puppet.Resume())  # and alone, it resumes
    state = run(controller, bus, 3)
    assert state.torque and torque_values(bus) == [1] * len(bus.servos)


@pytest.mark.parametrize("angle", [[0.3], (0.3,), np.array([0.3]), None, "0.3", 0.3 + 1j, True])
def test_a_joint_angle_that_is_not_a_real_number_is_a_value_error_at_post(angle):
    """A list, tuple or array was accepted and made every tick raise; None and a string
    raised TypeError from post; a complex angle lost its imaginary part."""
    controller, bus = virtual_controller()
    run(controller, bus, 2)
    sent = [len(s.received) for s in bus.servos]
    with pytest.raises(ValueError, match="jaw"):
        controller.post(puppet.SetJoint("jaw", angle))
    state = run(controller, bus, 5)
    assert state.error is None and state.jog is None
    jaw = bus.servo(controller.puppet.servo("jaw").id)
    assert jaw.control_table["goal_position"].value == jaw.control_table["present_position"].value
    assert [len(s.received) for s in bus.servos] > sent  # the loop goes on sending


@pytest.mark.parametrize("times", [[np.nan, 1.0], [0.0, np.nan], [0.0, np.inf], [0.0, 0.0]])
def test_a_trajectory_with_times_that_are_not_finite_and_increasing_is_refused(times):
    """NaN first made every tick raise with the pose held; NaN or inf last played
    forever. Refused where the trajectory is made, before it reaches a servo."""
    from puppet.control.trajectory import Trajectory

    controller, _ = virtual_controller()
    width = len(controller.layout.joints)
    with pytest.raises(ValueError, match="times"):
        Trajectory(np.array(times), np.zeros((2, width)))


def test_commands_with_numpy_fields_are_recorded_like_any_other(tmp_path):
    """SetJoint with a numpy float and Drag with an array (accepted by the controller)
    killed the recorder's writer thread: rows stopped, recorder.error stayed None."""
    from puppet.performance.recorder import StateRecorder
    from puppet.performance.recording import read_recording

    controller, bus = virtual_controller()
    run(controller, bus, 3)
    path = tmp_path / "take.csv"
    recorder = StateRecorder(controller, path)
    hand = controller.model.link_pose(controller.state.commanded, "l_hand")[:3, 3]
    controller.post(puppet.SetJoint("jaw", np.float32(0.3)))
    controller.post(puppet.Drag("l_hand", hand + np.array([0.0, 0.01, 0.0])))
    run(controller, bus, 150)
    recorder.stop()
    assert recorder.error is None
    recording = read_recording(path)
    assert len(recording.times) >= 150
    kinds = {type(c).__name__: c for _, c in recording.commands}
    assert kinds["SetJoint"].angle == pytest.approx(0.3) and "Drag" in kinds


def test_a_writer_failure_is_said_at_once_and_the_rows_so_far_are_kept(tmp_path):
    from puppet.performance.recorder import StateRecorder
    from puppet.performance.recording import read_recording

    controller, bus = virtual_controller()
    run(controller, bus, 3)
    path = tmp_path / "take.csv"
    recorder = StateRecorder(controller, path)
    run(controller, bus, 50)

    def broken(*args):
        raise TypeError("a writer bug")

    recorder.writer.write_command = broken
    controller.post(puppet.Release())
    run(controller, bus, 5)
    deadline = time.monotonic() + 5
    while recorder.error is None and time.monotonic() < deadline:
        time.sleep(0.01)
    assert recorder.error is not None and "a writer bug" in str(recorder.error)
    recorder.stop()
    assert len(read_recording(path).times) >= 50  # what was written before is kept
