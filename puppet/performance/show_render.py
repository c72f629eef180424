"""A show rendered: every cue's pose, the moves between them, the lipsync joint, as one
"planned" Recording from t = 0 to the end of the show.

- The pose at 0 is the start keyframe (or home); each cue's pose follows from the
  one before: a keyframe cue sets the joints it names (the others hold); an IK cue
  drags its link to the place with the puppet's own IK (pins, limits, couplings,
  style or reference posture, balance, as teleop sets the solver up): first along
  a straight line from where the link is (ik.plan_track.LinkTracker), then left
  to settle. It must come within REACH of the place with every pin within
  ik.plan_check's slip, else the cue is refused.
- Between two cues the move is eased (puppet.performance.easing) over the whole interval, so
  each cue is reached exactly at its time, at rest; a cue whose interval is
  shorter than its ease's shortest move within every joint's speed and
  acceleration is refused, with the earliest time it could be reached.
- The lipsync joint follows the audio's loudness (puppet.performance.audio.loudness) between
  its closed and open angles, through a follower limited to the servo's speed and
  acceleration (it brakes in time, so it never overshoots its target); it
  overrides that joint in every cue.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ik.plan_check import PoseCheck
from ik.plan_track import LinkTracker

from ..control.joints import JointLayout
from ..control.motion import Motion
from ..description import Puppet
from .audio import loudness
from .easing import EASES, Step
from .keyframes import KeyframeStore
from .recording import Recording
from .show import Cue, Show, ShowError, check_show

REACH = 2e-3  # m: an IK cue's link is at least this near its place
SETTLE_STEPS = 200  # solver steps at most to settle an IK cue
BRAKING = 0.8  # the lipsync follower plans its stops at this fraction of the acceleration


@dataclass(frozen=True)
class CuePose:
    """The servo vector (rad) the show is in at `time` (s); cue None: the start."""

    time: float
    vector: np.ndarray
    cue: Cue | None = None


class ShowRenderer:
    """Renders `show` on `puppet` with the keyframes of `store`, at rate_hz rows a second."""

    def __init__(
        self, show: Show, puppet: Puppet, store: KeyframeStore, rate_hz: float = 100.0,
        solved: dict | None = None,
    ) -> None:  # fmt: skip
        check_show(show, puppet, set(store.load()))
        self.show, self.puppet, self.store, self.rate_hz = show, puppet, store, rate_hz
        self.layout = JointLayout.of(puppet)
        self._motion: Motion | None = None
        # IK cue poses by (pose before, drag, pins): an editor keeps them across renders
        self.solved = {} if solved is None else solved

    def home(self) -> np.ndarray:
        """The servo vector (rad) of the puppet's home pose."""
        layout = self.layout
        home = layout.from_model(np.zeros(len(layout.joints)), self.puppet.home)
        for joint, angle in self.puppet.direct_home.items():
            home[layout.slot(joint)] = angle
        return home

    def poses(self) -> list[CuePose]:
        """The start pose at 0 and each cue's pose; ShowError for a cue out of reach."""
        start = self.home()
        if self.show.start is not None:
            start = self.store.vector(self.show.start, start)
        poses = [CuePose(0.0, start)]
        pins = None
        for cue in self.show.cues:
            before = poses[-1].vector
            if cue.pins is not None:
                pins = cue.pins
            if cue.keyframe is not None:
                vector = self.store.vector(cue.keyframe, before)
            elif cue.pose is not None:
                vector = before.copy()
                for joint, angle in cue.pose:
                    vector[self.layout.slot(joint)] = angle
            else:
                key = (before.tobytes(), cue.drag, pins)
                if key not in self.solved:
                    self.solved[key] = self._solve(cue, before, pins)
                vector = self.solved[key].copy()
            if cue.time <= 1e-9:
                poses[0] = CuePose(0.0, vector, cue)  # a cue at 0 is where the show starts
            else:
                poses.append(CuePose(cue.time, vector, cue))
        return poses

    def _solve(self, cue: Cue, before: np.ndarray, pins) -> np.ndarray:
        """The pose of an IK cue from the pose `before` (module docstring)."""
        solver = self._solver(before, pins)
        layout = self.layout
        q = layout.to_model(before)
        target = np.asarray(cue.drag.position, dtype=float)
        check = PoseCheck(solver)
        tracker = LinkTracker(solver, cue.drag.link, check)
        path = tracker.track(q, target)
        q, error = tracker.settle(q if path is None else path[-1], target, steps=SETTLE_STEPS)
        broken = check.why_not(q)
        held = ", ".join(solver.pins) or "no pins"
        if error > REACH or broken:
            why = f"; {broken}" if broken else ""
            raise ShowError(
                f"{self.show.path}: {cue.describe()}: {cue.drag.link} comes only within "
                f"{1000 * error:.1f} mm of {list(cue.drag.position)} with {held}{why}"
            )
        return layout.from_model(before, q)

    def _solver(self, vector: np.ndarray, pins):
        """The teleop solver, its pins (`pins`, or the description's) held where they
        are at the servo vector `vector`."""
        if self._motion is None:
            self._motion = Motion(self.puppet)
        solver = self._motion.solver
        axes = self._motion.pin_axes
        for link in list(solver.pins):
            solver.unpin(link)
        q = self.layout.to_model(vector)
        kinematics = solver.model.kinematics(q)
        wanted = self.puppet.default_pins if pins is None else pins
        for link in wanted:
            if link == "com":
                solver.pin("com")  # the centre of mass where it is at the first step
                continue
            solver.pin(link, kinematics.pose(link), axes.get(link, "pose"))
        solver.forget()
        return solver

    def render(self) -> Recording:
        """The whole show as a "planned" Recording (module docstring)."""
        poses = self.poses()
        layout, show = self.layout, self.show
        dt = 1.0 / self.rate_hz
        count = int(np.ceil(show.length * self.rate_hz - 1e-9)) + 1
        times = np.minimum(np.arange(count) * dt, show.length)
        rows = np.repeat(poses[-1].vector[None, :], count, axis=0)
        for a, b in zip(poses[:-1], poses[1:], strict=False):
            ease = self._ease(a, b)
            inside = (times >= a.time) & (times <= b.time)
            s = ease((times[inside] - a.time) / (b.time - a.time))
            rows[inside] = a.vector + s[:, None] * (b.vector - a.vector)
        if poses:
            rows[times < poses[0].time] = poses[0].vector
        if show.lipsync is not None:
            rows[:, layout.slot(show.lipsync.joint)] = self.lipsync(times)
        meta = {"show": show.path.name, "cues": str(len(show.cues))}
        if show.audio is not None:
            meta["audio"] = show.audio
        return Recording(
            self.puppet.name, layout.joints, times, rows, "planned", self.rate_hz, meta
        )

    def _ease(self, a: CuePose, b: CuePose):
        """The ease of the move from a to b; ShowError if it cannot fit its interval."""
        layout = self.layout
        ease = EASES[b.cue.ease]
        delta = b.vector - a.vector
        if self.show.lipsync is not None:
            delta[layout.slot(self.show.lipsync.joint)] = 0.0  # the audio moves it
        shortest = ease.shortest(delta, layout.speed, layout.acceleration)
        interval = b.time - a.time
        if shortest > interval + 1e-9:
            raise ShowError(
                f"{self.show.path}: {b.cue.describe()} cannot be reached in time: the "
                f"joints' speed and acceleration limits need {shortest:.2f} s from "
                f"{a.time:g} s, so the earliest is {a.time + shortest:.2f} s"
            )
        if isinstance(ease, Step):
            return ease.within(shortest / interval if interval > 0 else 1.0)
        return ease

    def lipsync(self, times: np.ndarray) -> np.ndarray:
        """The lipsync joint's angle (rad) at each of `times` (module docstring)."""
        sync, layout = self.show.lipsync, self.layout
        k = layout.slot(sync.joint)
        envelope = loudness(self.show.track, self.rate_hz)
        index = np.minimum(np.round(times * self.rate_hz).astype(int), len(envelope) - 1)
        target = sync.closed + (sync.open - sync.closed) * envelope[index]
        return follow(
            target, sync.closed, float(layout.speed[k]), float(layout.acceleration[k]), times
        )


def follow(
    target: np.ndarray, start: float, speed: float, acceleration: float, times
) -> np.ndarray:
    """A joint that chases `target` (rad, at `times` s) from `start` at rest, within
    `speed` (rad/s) and `acceleration` (rad/s²): at each step of dt it asks for the
    fastest speed from which braking at `acceleration`, step by step, still stops it
    at the target (`stopping`), capped at `speed`."""
    out = np.empty(len(target))
    low, high = float(np.min(target, initial=start)), float(np.max(target, initial=start))
    q, v = start, 0.0
    brake = BRAKING * acceleration  # planned below the limit: the last step's rest fits it
    previous = times[0] if len(times) else 0.0
    for k, t in enumerate(times):
        dt = t - previous
        previous = t
        if dt > 0:
            error = target[k] - q
            wanted = np.sign(error) * min(speed, stopping(abs(error), brake, dt))
            # and never past the range of the targets (ripples near the top must not push it)
            wanted = min(max(wanted, -stopping(q - low, brake, dt)), stopping(high - q, brake, dt))
            v += float(np.clip(wanted - v, -acceleration * dt, acceleration * dt))
            reached = min(high, max(low, q + v * dt))
            q, v = reached, (reached - q) / dt
        out[k] = q
    return out


def stopping(distance: float, acceleration: float, dt: float) -> float:
    """The fastest speed (rad/s) from which braking at `acceleration` in steps of dt
    stops within `distance` (rad): v = a (sqrt(dt²/4 + 2 d / a) - dt / 2)."""
    d = max(0.0, distance)
    return acceleration * (np.sqrt(dt * dt / 4 + 2 * d / acceleration) - dt / 2)
