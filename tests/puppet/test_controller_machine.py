"""The whole controller under random command sequences, judged by what the servos got.

A hypothesis state machine drives the marionette's controller on the virtual-clock
simulated bus with drags (near, far and out of reach, with and without an
orientation), releases, pins, unpins, home, jogs of IK and direct joints (in and
out of range), priority switches, playbacks (too fast, out of range, looped) and
holds, joints released by hand and taken back, emergency stops, resumes, stop
and start, hand moves of torque-off servos, and bad commands. After every step
it checks:
- every goal a simulated servo received is within the servo's limits, and within
  the joint's speed limit times the time since the one before (or since the
  servo was last measured, after a torque-off spell);
- after an estop, every servo reads torque-off once the next tick has ended;
- a home that ended left the puppet within 1 mrad of home, and it stays there
  while nothing else is asked;
- a jog that says reached is within 1 mrad of its target;
- a servo released by hand receives no goal until it is taken back;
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
from puppet.trajectory import Trajectory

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


class ControllerMachine(RuleBasedStateMachine):
    def __init__(self) -> None:
        super().__init__()
        self.controller, self.bus = virtual_controller()
        self.c = self.controller
        self.layout = self.c.layout
        self.specs = {spec.joint: spec for spec in self.c.puppet.servos}
        self.checked = {}  # servo id -> how many of its received goals were judged
        self.since = {}  # servo id -> (time, ticks) of the last goal, or of a measurement
        self.stopped = False
        self.released: set[str] = set()  # joints by hand, since the command's tick
        self.home_held = False  # a home ended and nothing has moved the puppet since
        self._mark_measured()  # before the first goal
        self.ticks(1)

    # ---- helpers ------------------------------------------------------------------------

    def _mark_measured(self, joints=None) -> None:
        """After a torque-off spell the next goal starts from where the servo is."""
        for spec in self.c.puppet.servos:
            if joints is not None and spec.joint not in joints:
                continue
            servo = self.bus.servo(spec.id)
            self.since[spec.id] = (self.bus.now(), servo.control_table["present_position"].value)
            self.checked[spec.id] = len(servo.received)

    def ticks(self, n: int) -> None:
        for _ in range(n):
            state = self.c.tick()
            self.bus.advance(self.c.period)
            assert state.error is None, state.error
            if state.jog is not None and state.jog.reached:
                i = self.layout.slot(state.jog.joint)
                assert abs(self.c._commanded[i] - state.jog.target) <= TOL
            if self.home_held:
                assert np.max(np.abs(state.commanded - self.c.puppet.home)) <= TOL
            self.check_goals()

    def moved(self) -> None:
        self.home_held = False

    def check_goals(self) -> None:
        for joint, spec in self.specs.items():
            servo = self.bus.servo(spec.id)
            received = list(servo.received)
            low, high = spec.tick_limits
            speed = self.layout.speed[self.layout.slot(joint)]
            start = self.checked[spec.id]
            if start >= len(received):
                continue
            assert joint not in self.released, (joint, "a goal while released by hand")
            previous = self.since[spec.id]  # the last goal, or where a hand left it
            for when, goal in received[start:]:
                assert low <= goal <= high, (joint, goal)
                dt = when - previous[0]
                step = abs(goal - previous[1]) * spec.servo.rad_per_tick
                assert step <= speed * dt + 1.01 * spec.servo.rad_per_tick, (joint, step, dt)
                previous = (when, goal)
            self.checked[spec.id] = len(received)
            self.since[spec.id] = previous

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
        self.c.drag(link, here[:3, 3] + np.array(offset), R)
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
        n=st.integers(1, 60),
    )
    def set_joint(self, joint, angle, n):
        self.c.set_joint(joint, angle)
        self.moved()
        self.ticks(n)

    @rule()
    def home(self):
        self.c.home()
        self.moved()
        for _ in range(600):
            self.ticks(1)
            if not self.c.state.homing:
                break
        state = self.c.state
        if not state.homing and not state.estopped:
            assert np.max(np.abs(state.commanded - self.c.puppet.home)) <= TOL
            self.home_held = True
            self.ticks(20)

    @rule()
    def estop(self):
        self.c.estop()
        self.ticks(1)
        assert all(s.control_table["torque_enable"].value == 0 for s in self.bus.servos)
        assert self.c.state.estopped and not self.c.state.torque

    @rule(n=st.integers(1, 10))
    def resume(self, n):
        if self.c.state.estopped:
            self._mark_measured()
            self.released = set()  # resume ends by-hand
        self.c.resume()
        self.moved()
        self.ticks(n)

    @rule()
    def stop_then_start(self):
        self.c.stop()
        assert all(s.control_table["torque_enable"].value == 0 for s in self.bus.servos)
        self.bus.advance(0.05)
        self._mark_measured()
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
        back = self.released - set(joints)
        self._mark_measured(back)  # they start again from where the hand left them
        self.released = set(joints)  # from the next tick's start: no goal in it
        self.c.by_hand(joints)
        self.moved()
        self.ticks(3)
        for joint in joints:
            assert self.bus.servo(self.specs[joint].id).control_table["torque_enable"].value == 0

    @precondition(lambda self: self.c.state.estopped or self.released)
    @rule(joint=st.sampled_from(["l_elbow", "r_knee", "head_tilt", "jaw"]), at=st.floats(0, 1))
    def move_by_hand(self, joint, at):
        spec = self.specs[joint]
        k = self.layout.slot(joint)
        low, high = self.layout.lower[k], self.layout.upper[k]
        angle = low + at * (high - low)
        self.bus.servo(spec.id).move_by_hand(round(spec.to_ticks(angle)))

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
