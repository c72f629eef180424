"""`puppet show play`: the motion clocked to the audio, judged by what the simulated
servos received. In process on the virtual clock (each cue's pose sent at its audio
time), and as a user runs it: a real sound output (a JACK server on its dummy
driver, which consumes samples at the real rate as a card does) and the
simulated bus served on a pty, the drift measured."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import time

import numpy as np
import pytest

import ik
import puppet
from puppet.app.show_cli import recording_of
from puppet.control.trajectory import Trajectory
from puppet.performance.playback import trajectory_of

from .conftest import virtual_controller
from .test_playback import on_time

SERVER = f"puppet-test-{os.getpid()}"


def goals_of(bus, chain) -> dict[str, list[tuple[float, float]]]:
    """joint -> [(bus time s, goal rad)] as each servo received them."""
    out = {}
    for spec in chain.specs:
        servo = bus.servo(spec.id)
        out[spec.joint] = [(t, spec.to_angle(g)) for t, g in servo.received]
    return out


def test_the_servos_get_each_cue_at_its_audio_time_on_the_virtual_clock():
    assert ik.kernel_ready(timeout=None)
    recording = recording_of("marionette-hello")
    controller, bus = virtual_controller()
    trajectory = trajectory_of(recording, controller.layout, "marionette")
    on_time(controller, bus, 3)
    began: list[float] = []

    def audio() -> float:  # the track's position: it starts once the ramp-in ends
        return bus.now() - began[0] if began else 0.0

    controller.play(trajectory, clock=audio)
    for servo in bus.servos:
        servo.received.clear()
    state = None
    for _ in range(3000):
        state = on_time(controller, bus)
        if state.playback is not None and state.playback.phase == "playing" and not began:
            began.append(bus.now())
        if state.playback is not None and not state.playback.active and began:
            break
    assert state.playback.phase == "done" and state.playback.guarded == ()
    goals = goals_of(bus, controller.chain)
    period = controller.period
    expected = Trajectory(recording.times, recording.angles)
    for joint in ("l_shoulder_roll", "l_elbow", "jaw", "r_shoulder_pitch"):
        k = recording.joints.index(joint)
        limit = controller.layout.speed[controller.layout.slot(joint)]
        sent = [(t - began[0], g) for t, g in goals[joint] if t >= began[0] + period]
        assert len(sent) > 0.9 * recording.duration / period
        errors = [abs(g - expected.sample(t)[k]) for t, g in sent if t <= recording.duration]
        # a goal is for the audio's time at its tick: within one tick of motion of it
        assert max(errors) <= limit * period * 1.5 + 2e-3, (joint, max(errors))


def _jack() -> subprocess.Popen:
    if shutil.which("jackd") is None:
        message = "jackd is not installed (apt-get install -y jackd2 libportaudio2)"
        if os.environ.get("CI"):
            pytest.fail(message)
        pytest.skip(message)
    server = subprocess.Popen(
        ["jackd", "--no-realtime", "-n", SERVER, "-d", "dummy", "-r", "48000", "-p", "256"],
        env=os.environ | {"JACK_NO_AUDIO_RESERVATION": "1"},
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    time.sleep(1.0)  # the server up before a client looks for it
    assert server.poll() is None, "jackd did not start"
    return server


@pytest.fixture(scope="module")
def jack():
    server = _jack()
    yield SERVER
    server.terminate()
    server.wait(10)


def play_served(server: str | None, *extra: str):
    """`puppet show play marionette-hello` on the marionette's simulated bus served on
    a pty: (the finished process, joint -> [(time s, goal rad)], the bus)."""
    description = puppet.load("marionette")
    bus = puppet.sim_bus(description)
    env = os.environ | {"JACK_DEFAULT_SERVER": server or "no-such-server"}
    with bus.serve_pty() as path:
        done = subprocess.run(
            [sys.executable, "-m", "puppet.app.cli", "show", "play", "marionette-hello",
             "--port", path, "--release", *extra],
            capture_output=True, text=True, timeout=120, env=env,
        )  # fmt: skip
    chain_specs = description.servos
    goals = {}
    for spec in chain_specs:
        goals[spec.joint] = [(t, spec.to_angle(g)) for t, g in bus.servo(spec.id).received]
    return done, goals


def aligned(goals, recording, joint: str) -> tuple[float, np.ndarray]:
    """(offset s, residuals rad): the time offset at which the goals `joint` received
    best match the rendered show, and each goal's difference from it there."""
    times, values = np.array(goals[joint]).T
    expected = recording.column(joint)
    show = recording.times

    def residuals(offset: float) -> np.ndarray:
        inside = (times >= offset) & (times <= offset + show[-1])
        return values[inside] - np.interp(times[inside] - offset, show, expected)

    def cost(offset: float) -> float:
        r = residuals(offset)
        return float(np.mean(r * r)) if len(r) > 0.8 * len(show) else np.inf

    coarse = np.arange(times[0], times[-1] - show[-1], 0.01)
    best = min(coarse, key=cost)
    best = min(np.arange(best - 0.01, best + 0.01, 0.0005), key=cost)
    return best, residuals(best)


def test_show_play_keeps_the_motion_on_the_audio_through_a_real_sound_output(jack):
    done, goals = play_served(jack)
    assert done.returncode == 0, done.stderr
    assert "warning" not in done.stderr, done.stderr
    drift = float(re.search(r"apart by at most ([\d.]+) ms", done.stdout).group(1))
    assert drift < 10.0
    # The goals follow the show on the audio's clock (the card's, at its real rate):
    # aligned once, every goal is within a tick's motion of the rendered show.
    recording = recording_of("marionette-hello")
    for joint in ("l_shoulder_roll", "l_elbow", "r_shoulder_pitch", "jaw"):
        offset, residual = aligned(goals, recording, joint)
        assert np.sqrt(np.mean(residual**2)) < 0.01, joint
        assert np.max(np.abs(residual)) < 0.05, joint


def test_show_play_without_a_sound_output_warns_and_plays_on_the_host_clock():
    done, goals = play_served(None)
    assert done.returncode == 0, done.stderr
    assert "warning: no sound output" in done.stderr
    assert len(goals["jaw"]) > 400 and np.ptp([g for _, g in goals["jaw"]]) > 0.3


def test_no_audio_plays_the_motion_alone():
    done, goals = play_served(None, "--no-audio")
    assert done.returncode == 0, done.stderr
    assert "warning" not in done.stderr and "apart by at most" in done.stdout
