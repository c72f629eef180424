"""Following a trajectory (a playback, or a planned move to a keyframe), guarded.

    ramp-in -> playing -> (loop: back to the first frame -> playing ...) -> done

The ramp-in is a ruckig move from wherever the puppet is to the first frame,
at the safe speed and within each joint's acceleration limit; so is the move
back to the first frame of a loop. While playing, the trajectory's clock runs
at `speed` times real time, *slowed where a frame would need more than a
joint's speed limit*: the time advance of a step is divided by the largest
ratio of needed to allowed step,

    advance = speed · dt / max(1, max_j |q_j(t + speed · dt) - q_j| / (v_j · dt)),

so the motion keeps its shape and only its timing changes. Frames outside a
joint's range are clamped into it. Each episode of either is kept (Guarded) for
the report. JointLayout.limit_step stays the last guard after this one.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .joints import JointLayout
from .state import Guarded, Playback
from .trajectory import Trajectory, plan_moves

KEPT = 100  # guarded episodes a Follower reports; later ones are only counted


class Follower:
    """Follows `trajectory` (servo vectors, NaN: hold) from the puppet's pose.

    speed: the playback rate (1 = as recorded); loop: start again at the end;
    ramp_speed: rad/s cap of the ramps (each joint's own limit caps it too);
    acceleration: rad/s² per servo, for the ramps; clock: while playing, the
    trajectory's time (s from its start) comes from it instead of from the steps
    (still slowed where a joint's speed limit needs it, catching up after)."""

    def __init__(
        self,
        layout: JointLayout,
        trajectory: Trajectory,
        acceleration: np.ndarray,
        *,
        speed: float = 1.0,
        loop: bool = False,
        ramp_speed: float = 0.5,
        clock: Callable[[], float] | None = None,
    ) -> None:
        self.layout, self.trajectory = layout, trajectory
        self.speed, self.loop, self.clock = speed, loop, clock
        self.acceleration = acceleration
        self.ramp_speed = np.minimum(ramp_speed, layout.speed)
        self.phase = "ramp-in"
        self.time = trajectory.start
        self.loops = 0
        self.guarded: tuple[Guarded, ...] = ()  # the first KEPT episodes that ended
        self.unkept = 0  # episodes past those (a long loop repeats the same ones)
        self._ramp: Trajectory | None = None
        self._ramp_time = 0.0
        self._open: dict[str, Guarded] = {}  # episodes still going, by kind

    @property
    def done(self) -> bool:
        return self.phase == "done"

    def status(self) -> Playback:
        trajectory = self.trajectory
        return Playback(
            self.phase,
            self.time - trajectory.start,
            trajectory.duration,
            trajectory.frame(self.time),
            len(trajectory.times),
            self.speed,
            self.loops,
            self.guarded + tuple(self._open.values()),
            unkept=self.unkept,
        )

    def step(self, vector: np.ndarray, dt: float) -> np.ndarray:
        """The wanted servo vector after `dt` s from `vector` (rad)."""
        if self.phase in ("ramp-in", "loop"):
            return self._ramp_step(vector, dt)
        if self.phase == "done":
            return self._hold(vector, self.trajectory.vectors[-1])
        return self._play_step(vector, dt)

    def _ramp_step(self, vector: np.ndarray, dt: float) -> np.ndarray:
        if self._ramp is None:
            self._ramp = self._plan_ramp(vector, dt)
            self._ramp_time = 0.0
        self._ramp_time += dt
        wanted = self._ramp.sample(self._ramp_time)
        if self._ramp_time >= self._ramp.duration - 1e-9:
            self._ramp = None
            self.phase, self.time = "playing", self.trajectory.start
        return wanted

    def _plan_ramp(self, vector: np.ndarray, dt: float) -> Trajectory:
        """To the first frame, arriving at the speed the trajectory starts with; a loop's
        way back also leaves at the speed the trajectory ended with (so neither end
        jerks), each within the joint's speed and acceleration."""
        trajectory, layout = self.trajectory, self.layout
        goal = np.clip(self._hold(vector, trajectory.vectors[0]), layout.lower, layout.upper)
        arrive = np.clip(trajectory.end_velocity(0) * self.speed, -layout.speed, layout.speed)
        leave = np.zeros_like(arrive)
        if self.phase == "loop":
            leave = np.clip(trajectory.end_velocity(-1) * self.speed, -layout.speed, layout.speed)
        cap = np.minimum(
            layout.speed, np.maximum(self.ramp_speed, np.maximum(abs(arrive), abs(leave)))
        )
        start = np.clip(vector, layout.lower, layout.upper)
        points = np.array([start, goal])
        ramp = plan_moves(points, cap, self.acceleration, 1.0 / dt, None, leave, arrive)
        outside = np.any(
            (ramp.vectors < layout.lower - 1e-9) | (ramp.vectors > layout.upper + 1e-9), axis=0
        )
        if outside.any():  # too near a range's end to arrive (or leave) moving: at rest
            arrive, leave = np.where(outside, 0.0, arrive), np.where(outside, 0.0, leave)
            ramp = plan_moves(points, cap, self.acceleration, 1.0 / dt, None, leave, arrive)
        return ramp

    def _play_step(self, vector: np.ndarray, dt: float) -> np.ndarray:
        layout = self.layout
        advance = self.speed * dt
        if self.clock is not None:  # where the clock is; never back (a late reading holds)
            advance = max(0.0, self.trajectory.start + self.clock() - self.time)
        wanted, excess = self._frame(vector, self.time + advance)
        # Clamped first: a frame out of range must not slow the clock, only a fast one.
        need = np.max(np.abs(wanted - vector) / (layout.speed * dt), initial=0.0)
        if need > 1.0 + 1e-9:
            advance /= need
            wanted, excess = self._frame(vector, self.time + advance)
            slow = np.abs(wanted - vector) >= 0.99 * layout.speed * dt
            self._note("speed", self.time, np.flatnonzero(slow), 1.0 / need, min)
        else:
            self._close("speed")
        if np.any(excess > 1e-9):
            self._note("range", self.time, np.flatnonzero(excess > 1e-9), excess.max(), max)
        else:
            self._close("range")
        self.time += advance
        if self.time >= self.trajectory.times[-1] - 1e-9:
            self._at_end()
        return wanted

    def _frame(self, vector: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray]:
        """The trajectory at t, holding where it is NaN and clamped into the ranges;
        and by how much each joint was clamped (rad)."""
        wanted = self._hold(vector, self.trajectory.sample(t))
        clamped = np.clip(wanted, self.layout.lower, self.layout.upper)
        return clamped, np.abs(clamped - wanted)

    def _at_end(self) -> None:
        self.time = self.trajectory.times[-1]
        if self.loop:
            self.loops += 1
            self.phase = "loop"
        else:
            self.phase = "done"
            self._close("speed")
            self._close("range")

    def _note(self, kind: str, t: float, slots: np.ndarray, worst: float, pick) -> None:
        """Extend (or open) the episode of `kind` to time t with these joints."""
        joints = tuple(self.layout.joints[k] for k in slots)
        start = self.trajectory.start
        episode = self._open.get(kind)
        if episode is None:
            episode = Guarded(kind, t - start, t - start, joints, worst)
        else:
            merged = tuple(dict.fromkeys(episode.joints + joints))
            episode = Guarded(kind, episode.start, t - start, merged, pick(episode.worst, worst))
        self._open[kind] = episode

    def _close(self, kind: str) -> None:
        episode = self._open.pop(kind, None)
        if episode is not None:
            if len(self.guarded) < KEPT:  # the status is built every tick: keep it short
                self.guarded += (episode,)
            else:
                self.unkept += 1

    @staticmethod
    def _hold(vector: np.ndarray, target: np.ndarray) -> np.ndarray:
        return np.where(np.isnan(target), vector, target)
