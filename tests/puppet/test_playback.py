"""Playback on the simulated bus: round trip, guards, joints, and the CLI."""

from __future__ import annotations

import re

import numpy as np
import pytest

import puppet
from puppet.app.cli import main
from puppet.control.trajectory import Trajectory
from puppet.performance.playback import ExtraJoints, trajectory_of
from puppet.performance.recorder import StateRecorder, servo_vector
from puppet.performance.recording import Recording, RecordingError, read_recording, write_recording

from .conftest import virtual_controller


def on_time(controller, bus, ticks: int = 1, each=None):
    """Ticks exactly one period apart on the virtual clock (the bus I/O inside it)."""
    state = None
    for k in range(ticks):
        start = bus.now()
        if each is not None:
            each(k)
        state = controller.tick()
        bus.advance(max(0.0, start + controller.period - bus.now()))
    return state


def scripted_drag(controller, bus, path):
    """A teleop drag of l_hand on a circle, recorded (commanded) to `path`."""
    on_time(controller, bus, 3)
    hand = controller.model.link_pose(controller.state.commanded, "l_hand")[:3, 3]
    recorder = StateRecorder(controller, path)

    def drag(k):
        a = 2 * np.pi * k / 150
        controller.drag("l_hand", hand + 0.035 * np.array([0, np.sin(a), 1 - np.cos(a)]))

    on_time(controller, bus, 150, drag)
    controller.release()
    on_time(controller, bus, 10)
    recorder.stop()
    return read_recording(path)


def play_and_watch(controller, bus, trajectory, speed=1.0, ticks=2000):
    """Play; (states while playing, the final state)."""
    controller.play(trajectory, speed)
    playing, state = [], None
    for _ in range(ticks):
        state = on_time(controller, bus)
        if state.playback is not None and state.playback.phase == "playing":
            playing.append(state)
        if state.playback is not None and not state.playback.active:
            return playing, state
    raise AssertionError(f"playback did not end: {state.playback}")


def round_trip(controller, bus, path):
    """Record a scripted drag, go home, play it back: (times, errors, bounds) of every
    measured sample after ramp-in (rad, per joint), aligned in time, with the bound
    max(2 servo ticks, one control period of motion at the recorded speed)."""
    recording = scripted_drag(controller, bus, path)
    controller.home()
    on_time(controller, bus, 600)  # elsewhere: the playback must ramp in
    layout, period = controller.layout, controller.period
    trajectory = trajectory_of(recording, layout, "marionette")
    playing, state = play_and_watch(controller, bus, trajectory)
    assert state.playback.guarded == ()  # a teleop recording needs no guard
    assert len(playing) >= 0.9 * len(recording.times)
    # Align in time: the servo's measured angle lags its command by the servo's own
    # response; find that lag (by the mean error: the first samples read what the
    # ramp-in commanded), then judge every sample after it.
    times = np.array([s.playback.time for s in playing])
    measured = np.array([servo_vector(layout, s, "measured") for s in playing])
    lags = np.arange(0, 4 * period, 0.001)
    cost = [np.nanmean(np.abs(measured - [trajectory.sample(t - g) for t in times])) for g in lags]
    lag = lags[int(np.argmin(cost))]
    tick = max(spec.servo.rad_per_tick for spec in controller.puppet.servos)
    speed = np.abs(np.gradient(trajectory.vectors, trajectory.times, axis=0))
    kept = times >= lag + period  # before it, the servo still reads the ramp-in
    frames = [trajectory.frame(t - lag) for t in times[kept]]  # the speed over a tick or two
    bounds = np.array(
        [np.maximum(2 * tick, speed[max(0, k - 1) : k + 2].max(axis=0) * period) for k in frames]
    )
    errors = np.abs(measured[kept] - [trajectory.sample(t - lag) for t in times[kept]])
    return times[kept], errors, bounds


def test_a_recorded_drag_plays_back_and_the_servos_follow_it(tmp_path):
    controller, bus = virtual_controller()
    times, errors, bounds = round_trip(controller, bus, tmp_path / "drag.csv")
    assert len(times) > 100
    over = np.argwhere(errors > bounds + 1e-9)
    assert len(over) == 0, [(times[i], controller.layout.joints[j]) for i, j in over[:5]]


def test_too_fast_frames_are_slowed_and_out_of_range_ones_clamped_never_sent_raw():
    controller, bus = virtual_controller()
    on_time(controller, bus, 3)
    layout = controller.layout
    start = servo_vector(layout, controller.state, "commanded")
    elbow = layout.slot("l_elbow")
    times = np.arange(0, 0.5, 0.01)
    vectors = np.tile(start, (len(times), 1))
    vectors[:, elbow] = np.linspace(start[elbow], start[elbow] - 1.5, len(times))  # 3 rad/s
    vectors[-10:, elbow] = layout.lower[elbow] - 0.4  # outside the range
    trajectory = Trajectory(times, vectors)
    bus.servo(controller.puppet.servo("l_elbow").id).received.clear()
    _, state = play_and_watch(controller, bus, trajectory, speed=4.0)
    kinds = {episode.kind for episode in state.playback.guarded}
    assert kinds == {"speed", "range"}
    slowed = next(e for e in state.playback.guarded if e.kind == "speed")
    assert "l_elbow" in slowed.joints and 0 < slowed.worst < 0.6  # 12 rad/s asked, 6 allowed
    spec = controller.puppet.servo("l_elbow")
    goals = np.array([g for _, g in bus.servo(spec.id).received])
    low, high = spec.tick_limits
    assert low <= goals.min() and goals.max() <= high
    step = np.abs(np.diff(goals)).max() * spec.servo.rad_per_tick
    assert step <= layout.speed[elbow] * controller.period + spec.servo.rad_per_tick
    assert state.commanded[controller.model.joint_index("l_elbow")] == pytest.approx(
        layout.lower[elbow], abs=1e-6
    )


def test_a_subset_of_joints_plays_and_the_others_hold():
    controller, bus = virtual_controller()
    on_time(controller, bus, 3)
    before = servo_vector(controller.layout, controller.state, "commanded")
    times = np.arange(0, 0.6, 0.01)
    recording = Recording(
        "marionette", ("jaw", "head_pan"), times, np.column_stack([times / 2, -times / 2])
    )
    trajectory = trajectory_of(recording, controller.layout, "marionette")
    _, state = play_and_watch(controller, bus, trajectory)
    after = servo_vector(controller.layout, state, "commanded")
    moved = {controller.layout.joints[k] for k in np.flatnonzero(np.abs(after - before) > 1e-6)}
    assert moved == {"jaw", "head_pan"}
    assert after[controller.layout.slot("jaw")] == pytest.approx(0.295, abs=1e-6)


def test_another_puppets_recording_and_extra_columns_are_refused():
    layout = puppet.JointLayout.of(puppet.load("marionette"))
    times = np.array([0.0, 0.01])
    other = Recording("arm7", ("joint1", "joint2"), times, np.zeros((2, 2)))
    with pytest.raises(RecordingError, match="recording of 'arm7'.*none of its joints"):
        trajectory_of(other, layout, "marionette")
    extra = Recording("marionette", ("jaw", "tail"), times, np.zeros((2, 2)))
    with pytest.raises(ExtraJoints, match="has not: tail"):  # the CLI adds "--ignore-extra"
        trajectory_of(extra, layout, "marionette")
    trajectory = trajectory_of(extra, layout, "marionette", ignore_extra=True)
    assert np.isnan(trajectory.vectors[:, layout.slot("l_elbow")]).all()


def test_puppet_play_on_sim_reports_guards_and_ends_torque_on(tmp_path, capsys):
    times = np.arange(0, 0.9, 0.01)
    fast = Recording("marionette", ("l_elbow",), times, (-0.3 - 2.0 * times)[:, None])
    path = tmp_path / "fast.csv"
    write_recording(path, fast)
    assert main(["play", str(path), "--port", "sim", "--speed", "4"]) == 0
    said = capsys.readouterr()
    assert re.search(r"guarded: [\d.]+-[\d.]+ s: slowed to \d+ % .* for l_elbow", said.out)
    assert "TORQUE ON" in said.out and "Traceback" not in said.err
    slow = ["--from", "0.5", "--speed", "0.5", "--release"]
    assert main(["play", str(path), "--port", "sim", *slow]) == 0
    assert "torque off" in capsys.readouterr().out
    assert main(["play", str(path), "--port", "sim", "--from", "3"]) == 2
    assert "past the recording's end" in capsys.readouterr().err


def nodding(controller) -> Trajectory:
    """2 s of the head panning from where the puppet stands, the rest holding."""
    times = np.arange(0, 2.0, 0.01)
    start = servo_vector(controller.layout, controller.state, "commanded")
    vectors = np.tile(start, (len(times), 1))
    vectors[:, controller.layout.slot("head_pan")] = 0.4 * np.sin(times)
    return Trajectory(times, vectors)


def test_play_holds_torque_on_when_it_stops_and_release_turns_it_off():
    controller, bus = virtual_controller()
    on_time(controller, bus, 3)
    controller.play(nodding(controller))
    on_time(controller, bus, 60)
    controller.hold()
    state = on_time(controller, bus, 3)
    assert not state.playback.active and state.torque
    held = state.commanded.copy()
    on_time(controller, bus, 20)
    np.testing.assert_allclose(controller.state.commanded, held)  # it holds there
    controller.stop(torque_off=False)
    assert all(s.control_table["torque_enable"].value == 1 for s in bus.servos)
    controller.stop()
    assert all(s.control_table["torque_enable"].value == 0 for s in bus.servos)


def torque_on_pty(path: str, ids) -> dict[int, int]:
    """Torque Enable of each servo, read through dynamixel-sdk on the pty."""
    import hw

    bus = hw.Bus(path)
    bus.open()
    try:
        return {i: bus.read_at(i, 64, 1).data[0] for i in ids}
    finally:
        bus.close()


@pytest.mark.parametrize("release", [False, True])
def test_ctrl_c_stops_play_holding_the_pose_torque_on_or_off_with_release(tmp_path, release):
    import signal
    import subprocess
    import sys
    import time

    times = np.arange(0, 20, 0.02)
    slow = Recording("arm7", ("joint1",), times, (0.3 * np.sin(times / 3))[:, None])
    path = tmp_path / "slow.csv"
    write_recording(path, slow)
    command = [sys.executable, "-m", "puppet.app.cli"]
    server = subprocess.Popen([*command, "sim", "arm7"], stdout=subprocess.PIPE, text=True)
    try:
        port = server.stdout.readline().strip()
        argv = ["play", str(path), "arm7", "--port", port] + (["--release"] if release else [])
        player = subprocess.Popen(
            [*command, *argv], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
        )
        deadline = time.monotonic() + 60
        while not player.stderr.readline().startswith("playing"):
            assert time.monotonic() < deadline and player.poll() is None
        time.sleep(2.0)  # into the playback
        player.send_signal(signal.SIGINT)
        out, err = player.communicate(timeout=30)
        assert player.returncode == 130, err
        torque = "torque off" if release else "TORQUE ON"
        assert re.search(rf"stopped at [\d.]+ s, frame \d+ \(.*{torque}\)", err), err
        assert "Traceback" not in err
        ids = [spec.id for spec in puppet.load("arm7").servos]
        assert set(torque_on_pty(port, ids).values()) == {0 if release else 1}
    finally:
        server.send_signal(signal.SIGINT)
        server.communicate(timeout=20)


def standing(seconds: float):
    """The marionette's layout, a pose in range, and `seconds` of frames (10 ms apart)
    holding it: (layout, start, times, vectors), for a Follower on its own."""
    layout = puppet.JointLayout.of(puppet.load("marionette"))
    start = np.clip(np.zeros(len(layout.joints)), layout.lower, layout.upper)
    times = np.arange(0, seconds, 0.01)
    return layout, start, times, np.tile(start, (len(times), 1))


def test_a_loop_goes_back_to_the_first_frame_by_a_planned_move_and_plays_again():
    from ik.plan_smooth import JERK_TIME
    from puppet.control.follow import Follower

    layout, start, times, vectors = standing(0.5)
    jaw = layout.slot("jaw")
    vectors[:, jaw] = np.linspace(0.05, 0.4, len(times))  # ends far from where it starts
    follower = Follower(layout, Trajectory(times, vectors), layout.acceleration, loop=True)
    vector, dt, phases, trace = start.copy(), 0.01, [], []
    for _ in range(600):
        wanted = follower.step(vector, dt)
        vector = layout.limit_step(vector, wanted, dt)
        phases.append(follower.phase)
        trace.append(vector[jaw])
    assert follower.loops >= 2 and "loop" in phases and follower.guarded == ()
    velocity = np.diff(trace) / dt
    acceleration = np.diff(velocity) / dt
    back = [k for k in range(1, len(phases) - 2) if phases[k] == "loop"]
    # The way back leaves at the speed the motion ended with and arrives at the speed
    # it starts with (0.71 rad/s both): no jerk at either end, within the limits.
    assert np.abs(acceleration[back]).max() <= layout.acceleration[jaw] * 1.01
    assert np.abs(np.diff(velocity)).max() <= layout.acceleration[jaw] * dt * 1.01
    # braking past the last frame: v²/2a, plus v times the jerk ramp to full braking
    overshoot = 0.72**2 / (2 * layout.acceleration[jaw]) + 0.72 * JERK_TIME
    assert 0.4 < max(trace) <= 0.4 + overshoot and max(trace) <= layout.upper[jaw]
    assert min(trace[100:]) >= layout.lower[jaw] - 1e-12


def test_an_estop_ends_a_playback_and_the_state_says_so():
    controller, bus = virtual_controller()
    on_time(controller, bus, 3)
    controller.play(nodding(controller))
    state = on_time(controller, bus, 30)
    assert state.playback.active
    controller.estop()
    on_time(controller, bus, 2)
    controller.resume()
    state = on_time(controller, bus, 3)
    assert not state.playback.active and not state.estopped
    held = state.commanded.copy()
    np.testing.assert_allclose(on_time(controller, bus, 10).commanded, held, atol=1e-9)


def test_a_long_guarded_loop_keeps_its_report_short():
    from puppet.control.follow import KEPT, Follower

    layout, start, times, vectors = standing(0.2)
    jaw = layout.slot("jaw")
    vectors[:, jaw] = np.where(np.arange(len(times)) % 10 < 5, 0.0, 0.45)  # jumps: guarded
    follower = Follower(layout, Trajectory(times, vectors), layout.acceleration, loop=True)
    vector = start.copy()
    while follower.loops < 60:
        vector = layout.limit_step(vector, follower.step(vector, 0.01), 0.01)
    status = follower.status()
    assert len(status.guarded) <= KEPT + 2 and status.unkept > 0
    assert all(episode.kind == "speed" for episode in status.guarded)


def test_frames_out_of_range_are_clamped_without_slowing_the_playback():
    from puppet.control.follow import Follower

    layout, start, times, vectors = standing(1.0)
    jaw, pan = layout.slot("jaw"), layout.slot("head_pan")
    vectors[:, jaw] = layout.upper[jaw] + 0.3  # out of range all along
    vectors[:, pan] = 0.3 * times  # slow, in range
    follower = Follower(layout, Trajectory(times, vectors), layout.acceleration)
    vector, steps = start.copy(), 0
    while follower.phase == "ramp-in":
        vector = layout.limit_step(vector, follower.step(vector, 0.01), 0.01)
    while not follower.done:
        vector = layout.limit_step(vector, follower.step(vector, 0.01), 0.01)
        steps += 1
    assert steps <= len(times) + 1  # in real time: the clamp did not slow the clock
    assert {episode.kind for episode in follower.status().guarded} == {"range"}
    assert vector[jaw] == pytest.approx(layout.upper[jaw])
