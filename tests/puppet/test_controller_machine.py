"""The whole controller under random command sequences, judged by what the servos got.

A hypothesis state machine drives the marionette's controller on the virtual-clock
simulated bus with drags (near, far and out of reach, with and without an
orientation), releases, pins, unpins, home, jogs of IK and direct joints (in and
out of range, numpy-typed too), priority switches, playbacks (too fast, out of
range, looped) and holds, joints released by hand and taken back, emergency
stops, resumes (on a lossy bus too), stop and start, hand moves of torque-off
servos (out of their range too, narrowed servo limits included), and bad
commands; and servo faults: silences, unplug and replug (moved meanwhile),
power bounces shorter than a read, lossy and jittery spells. After every step
it checks, from what the simulated servos received and did:
- every goal a servo took with torque on is within its speed limit of its goal
  before (or of where it stood when torque came on: torque-on sets the goal
  there), and within the servo's and the joint's limits, or between them and
  that goal when it was outside (coming back, never further out);
- after an estop, every servo that hears reads torque-off within a few ticks;
- a joint in state.by_hand has its servo torque-off; a servo released by hand
  receives no goal until it is taken back;
- a home that ended left the puppet within 1 mrad of home, and it stays there
  while nothing else is asked; a jog that says reached is within 1 mrad of its
  target (both while no servo fault has struck since the command);
- no accepted command ever raised in the loop (state.error stays None).
"""

from __future__ import annotations

import os

import numpy as np
import pytest
from hypothesis import HealthCheck, settings
from hypothesis import strategies as st
from hypothesis.stateful import RuleBasedStateMachine, invariant, precondition, rule

import ik
import puppet
import sim
from puppet.control.trajectory import Trajectory

from .conftest import virtual_controller

LINKS = ["l_hand", "r_hand", "head", "torso", "pelvis", "l_foot", "r_foot", "l_shin"]
TOL = 1e-3


def rotation(angle: float, axis: int) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    R = np.eye(3)
    R[i, i] = R[j, j] = c
    R[i, j], R[j, i] = -s, s
    return R


class ServoJudge:
    """One servo's goals and Torque Enable changes, judged in time order (module
    docstring): the reference is the last goal taken with torque on, or where the
    servo stood when torque came on."""

    def __init__(self, spec, servo, speed: float, lower: float, upper: float) -> None:
        self.spec, self.servo, self.speed = spec, servo, speed
        low, high = sorted((spec.to_ticks(lower), spec.to_ticks(upper)))
        tick_low, tick_high = spec.tick_limits
        self.low, self.high = max(low, tick_low), min(high, tick_high)  # ticks
        self.goals = self.torques = 0  # how many of each were judged
        self.on = False
        self.reference: tuple[float, int] | None = None

    def judge(self, released: bool) -> None:
        goals = list(self.servo.received)[self.goals :]
        torques = list(self.servo.torque_changes)[self.torques :]
        self.goals += len(goals)
        self.torques += len(torques)
        assert not (released and goals), (self.spec.joint, "a goal while released by hand")
        events = [(t, 0, on, g) for t, on, g in torques] + [(t, 1, None, g) for t, g in goals]
        for when, kind, on, goal in sorted(events, key=lambda e: (e[0], e[1])):
            if kind == 0:
                self.on, self.reference = on, (when, goal) if on else None
            elif self.on:
                self._step(when, goal)

    def _step(self, when: float, goal: int) -> None:
        joint, tick = self.spec.joint, self.spec.servo.rad_per_tick
        since, held = self.reference
        slack = 1.01  # ticks: the rounding of a goal and of the reference
        assert min(self.low, held) - slack <= goal <= max(self.high, held) + slack, (
            joint, goal, held, self.low, self.high)  # fmt: skip
        step = abs(goal - held) * tick
        assert step <= self.speed * (when - since) + slack * tick, (joint, step, when - since)
        self.reference = (when, goal)


class ControllerMachine(RuleBasedStateMachine):
    def __init__(self) -> None:
        super().__init__()
        self.controller, self.bus = virtual_controller()
        self.c = self.controller
        self.layout = self.c.layout
        self.specs = {spec.joint: spec for spec in self.c.puppet.servos}
        self.servos = {joint: self.bus.servo(spec.id) for joint, spec in self.specs.items()}
        self.judges = {}
        for joint, spec in self.specs.items():
            k = self.layout.slot(joint)
            speed, lower, upper = self.layout.speed[k], self.layout.lower[k], self.layout.upper[k]
            self.judges[joint] = ServoJudge(spec, self.servos[joint], speed, lower, upper)
        self.unplugged: set[str] = set()
        self.released: set[str] = set()  # joints by hand, since the command's tick
        self.home_held = False  # a home ended and nothing has moved the puppet since
        self.disturbed = False  # a servo fault struck since the last jog or home began
        self.ticks(1)

    # ---- helpers ------------------------------------------------------------------------

    def hearing(self) -> list[str]:
        """Joints whose servos are plugged in and hear now."""
        now = self.bus.now()
        return [j for j, s in self.servos.items() if j not in self.unplugged and s.hears(now)]

    def ticks(self, n: int) -> None:
        for _ in range(n):
            state = self.c.tick()
            self.bus.advance(self.c.period)
            assert state.error is None, state.error
            if state.jog is not None and state.jog.reached and not self.disturbed:
                i = self.layout.slot(state.jog.joint)
                assert abs(self.c._commanded[i] - state.jog.target) <= TOL
            if self.home_held:
                assert np.max(np.abs(state.commanded - self.c.puppet.home)) <= TOL
            for joint in state.by_hand:
                if joint not in self.unplugged:
                    assert self.servos[joint].control_table["torque_enable"].value == 0, joint
            for joint, judge in self.judges.items():
                judge.judge(joint in self.released)

    def moved(self) -> None:
        self.home_held = False

    def struck(self) -> None:
        """A servo fault: what the puppet holds may change under the commands."""
        self.home_held = False
        self.disturbed = True

    def fresh_command(self) -> None:
        if not self.unplugged and not self.c.chain.missing and len(self.hearing()) == 18:
            self.disturbed = False

    # ---- rules --------------------------------------------------------------------------

    @rule(
        link=st.sampled_from(LINKS),
        offset=st.tuples(*[st.floats(-0.3, 0.3)] * 3),
        oriented=st.booleans(),
        angle=st.floats(-3.0, 3.0),
        axis=st.integers(0, 2),
        n=st.integers(1, 30),
    )
    def drag(self, link, offset, oriented, angle, axis, n):
        q = self.c.state.commanded
        here = self.c.model.link_pose(q, link)
        R = here[:3, :3] @ rotation(angle, axis) if oriented else None
        self.c.post(puppet.Drag(link, here[:3, 3] + np.array(offset, np.float32), R))
        self.moved()
        self.ticks(n)

    @rule(n=st.integers(1, 20))
    def release(self, n):
        self.c.release()
        self.ticks(n)

    @rule(link=st.sampled_from(LINKS), pin=st.booleans())
    def pin_or_unpin(self, link, pin):
        (self.c.pin if pin else self.c.unpin)(link)
        self.moved()  # a new pin may pull
        self.ticks(1)

    @rule(mode=st.sampled_from(ik.solver.PRIORITIES))
    def priority(self, mode):
        self.c.set_priority(mode)
        self.ticks(1)

    @rule(
        joint=st.sampled_from(
            ["l_knee", "l_elbow", "r_shoulder_pitch", "head_pan", "torso_yaw", "jaw"]
        ),
        angle=st.floats(-4.0, 4.0),
        kind=st.sampled_from([float, np.float32, np.float64]),
        n=st.integers(1, 60),
    )
    def set_joint(self, joint, angle, kind, n):
        self.fresh_command()
        self.c.post(puppet.SetJoint(joint, kind(angle)))
        self.moved()
        self.ticks(n)

    @rule()
    def home(self):
        self.fresh_command()
        self.c.home()
        self.moved()
        for _ in range(600):
            self.ticks(1)
            if not self.c.state.homing:
                break
        state = self.c.state
        if not state.homing and not state.estopped and not self.disturbed:
            assert np.max(np.abs(state.commanded - self.c.puppet.home)) <= TOL
            self.home_held = True
            self.ticks(20)

    @rule()
    def estop(self):
        self.c.estop()
        self.ticks(3)  # a lossy spell may still be on: the loop confirms, tick by tick
        for joint in self.hearing():
            assert self.servos[joint].control_table["torque_enable"].value == 0, joint
        assert self.c.state.estopped and not self.c.state.torque

    @rule(
        n=st.integers(1, 10), loss=st.sampled_from([0.0, 0.0, 0.1, 0.25]), seed=st.integers(0, 99)
    )
    def resume(self, n, loss, seed):
        if self.c.state.estopped:
            self.released = set()  # resume ends by-hand
        self.c.resume()
        self.moved()
        clean = self.bus.faults
        self.bus.faults = sim.Faults(loss=loss, seed=seed) if loss else clean
        self.ticks(1)  # the resume's tick
        self.bus.faults = clean
        self.ticks(n)

    @rule(
        joint=st.sampled_from(["head_tilt", "jaw", "torso_yaw", "l_elbow"]), at=st.floats(-0.5, 1.5)
    )
    def stop_then_start(self, joint, at):
        self.c.stop()
        for name in self.hearing():
            assert self.servos[name].control_table["torque_enable"].value == 0, name
        self.bus.advance(0.05)
        self.place(joint, at)  # powered up out of its range, maybe
        self.released = set()  # a start drives every joint again
        self.moved()
        self.ticks(2)

    @rule(
        frames=st.lists(st.lists(st.floats(-1.5, 1.5), min_size=3, max_size=3), min_size=1),
        joints=st.sampled_from([("l_elbow", "jaw", "head_pan"), ("l_knee", "r_knee", "torso_yaw")]),
        dt=st.floats(0.005, 0.1),
        speed=st.floats(0.25, 4.0),
        loop=st.booleans(),
        n=st.integers(1, 120),
    )
    def play(self, frames, joints, dt, speed, loop, n):
        vectors = np.full((len(frames), len(self.layout.joints)), np.nan)
        for column, joint in enumerate(joints):
            k = self.layout.slot(joint)
            middle, half = (self.layout.lower[k] + self.layout.upper[k]) / 2, 0.75
            vectors[:, k] = [middle + half * row[column] for row in frames]  # past the ends too
        times = np.arange(len(frames)) * dt
        self.c.play(Trajectory(times, vectors), speed, loop)
        self.moved()
        self.ticks(n)

    @rule(n=st.integers(1, 5))
    def hold(self, n):
        self.c.hold()
        self.ticks(n)

    @precondition(lambda self: not self.c.state.estopped)
    @rule(joints=st.sampled_from([(), ("l_knee",), ("l_elbow", "l_shoulder_roll"), ("jaw",)]))
    def by_hand(self, joints):
        self.released = set(joints)  # from the next tick's start: no goal in it
        self.c.by_hand(joints)
        self.moved()
        self.ticks(3)
        for joint in joints:  # released once its servo hears (the loop reads it back)
            if joint in self.hearing() and joint in self.c.state.by_hand:
                assert self.servos[joint].control_table["torque_enable"].value == 0

    def place(self, joint: str, at: float) -> None:
        """Move a servo by hand to `at` of its joint's range (outside: below 0, above 1)."""
        spec = self.specs[joint]
        k = self.layout.slot(joint)
        low, high = self.layout.lower[k], self.layout.upper[k]
        ticks = round(spec.to_ticks(low + at * (high - low)))
        first, last = spec.servo.position_range
        self.servos[joint].move_by_hand(min(max(ticks, first), last))

    @precondition(lambda self: self.c.state.estopped or self.released)
    @rule(
        joint=st.sampled_from(["l_elbow", "r_knee", "head_tilt", "jaw", "torso_yaw"]),
        at=st.floats(-0.5, 1.5),
    )
    def move_by_hand(self, joint, at):
        self.place(joint, at)

    # ---- servo faults -------------------------------------------------------------------

    @rule(
        joint=st.sampled_from(["l_elbow", "jaw", "r_wrist", "l_knee"]),
        silence=st.floats(0.01, 0.6),
        n=st.integers(1, 40),
    )
    def silence(self, joint, silence, n):
        self.servos[joint].inject("silent", silence)
        self.struck()
        self.ticks(n)

    @precondition(lambda self: not self.unplugged)
    @rule(
        joint=st.sampled_from(["torso_yaw", "head_tilt", "l_elbow"]),
        n=st.integers(1, 20),
        at=st.floats(-0.5, 1.5),
        m=st.integers(1, 40),
    )
    def unplug_and_replug(self, joint, n, at, m):
        self.bus.remove(self.specs[joint].id)
        self.unplugged.add(joint)
        self.struck()
        self.ticks(n)
        self.place(joint, at)  # turned by hand while unplugged
        self.bus.add(self.servos[joint])
        self.unplugged.discard(joint)
        self.ticks(m)

    @rule(joint=st.sampled_from(["l_elbow", "jaw", "head_tilt", "r_knee"]), n=st.integers(1, 30))
    def bounce(self, joint, n):
        """A power cycle between two reads: RAM back to defaults, torque off."""
        self.servos[joint].reboot(self.bus.now())
        self.bus.advance(sim.servo.BOOT_S + 0.002)
        self.struck()
        self.ticks(n)

    @rule(
        loss=st.floats(0.0, 0.3),
        jitter=st.sampled_from([0.0, 0.002]),
        seed=st.integers(0, 99),
        n=st.integers(1, 30),
    )
    def lossy_spell(self, loss, jitter, seed, n):
        clean = self.bus.faults
        self.bus.faults = sim.Faults(loss=loss, delay_jitter=jitter, seed=seed)
        self.struck()
        self.ticks(n)
        self.bus.faults = clean

    @rule(
        bad=st.sampled_from(
            [
                lambda c: c.drag("l_hnd", [0, 0, 0]),
                lambda c: c.drag("l_hand", [0, float("nan"), 0]),
                lambda c: c.drag("l_hand", [1e308] * 3),
                lambda c: c.drag("l_hand", [0, 0, 0.1], np.diag([1.0, 1.0, -1.0])),
                lambda c: c.drag("l_hand", [0, 0, 0.1], np.eye(3) * 1.001),
                lambda c: c.drag("l_hand", [0, 0]),
                lambda c: c.set_joint("tail", 0.1),
                lambda c: c.set_joint("l_knee", float("inf")),
                lambda c: c.set_priority("hand_first"),
                lambda c: c.pin("nowhere"),
                lambda c: c.post(puppet.SetJoint("jaw", float("nan"))),
                lambda c: c.play(Trajectory(np.zeros(1), np.zeros((1, 3)))),
                lambda c: c.play(Trajectory(np.zeros(2), np.zeros((2, 18)))),
                lambda c: c.play(Trajectory.single(np.zeros(18)), speed=0.0),
                lambda c: c.play(Trajectory.single(np.full(18, np.inf))),
                lambda c: c.by_hand(["tail"]),
            ]
        )
    )
    def bad_command(self, bad):
        with pytest.raises(ValueError):
            bad(self.c)
        self.ticks(1)

    @invariant()
    def torque_matches_the_servos(self):
        state = self.c.state
        if state.estopped:
            assert not state.torque
        if state.torque:
            assert any(s.control_table["torque_enable"].value for s in self.bus.servos)


ControllerMachine.TestCase.settings = settings(
    # Derandomized, so that CI judges the same sequences every run; more and fresh
    # ones with PUPPET_FUZZ=200 (for instance) in the environment.
    derandomize="PUPPET_FUZZ" not in os.environ,
    max_examples=int(os.environ.get("PUPPET_FUZZ", 25)),
    stateful_step_count=25,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
TestControllerMachine = ControllerMachine.TestCase
