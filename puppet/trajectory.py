"""Servo-vector trajectories: samples over time, and smooth moves planned by ruckig.

A Trajectory holds servo vectors (rad, one per servo in the puppet's order) at
strictly increasing times (s); NaN in a column means "this joint holds". It is
sampled by linear interpolation: recordings are dense (one row per tick), and
planned moves are sampled at the control rate.

`plan_moves` joins waypoints by rest-to-rest moves that ruckig plans with
limited velocity, acceleration and jerk, time-synchronised over every joint:

    |q'| <= v_max,   |q''| <= a_max,   |q'''| <= a_max / JERK_TIME

so velocity and acceleration are continuous, and each waypoint is passed
exactly, at rest. ruckig's community version has no intermediate waypoints,
hence one move per pair; stopping at each keyframe is what an animator asks
of a keyframe anyway.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import ruckig

JERK_TIME = 0.05  # s to build up to the acceleration limit


@dataclass(frozen=True)
class Trajectory:
    """times: (N,) s, strictly increasing; vectors: (N, S) rad (NaN: hold)."""

    times: np.ndarray
    vectors: np.ndarray

    @classmethod
    def single(cls, vector: Sequence[float]) -> Trajectory:
        """One pose to go to (NaN: hold)."""
        return cls(np.zeros(1), np.asarray(vector, dtype=float).reshape(1, -1))

    @property
    def duration(self) -> float:
        return float(self.times[-1] - self.times[0])

    @property
    def start(self) -> float:
        return float(self.times[0])

    def sample(self, t: float) -> np.ndarray:
        """The servo vector at time t (s), clamped to the ends; NaN where it holds."""
        times = self.times
        if t <= times[0]:
            return self.vectors[0].copy()
        if t >= times[-1]:
            return self.vectors[-1].copy()
        k = int(np.searchsorted(times, t, side="right"))
        w = (t - times[k - 1]) / (times[k] - times[k - 1])
        return (1.0 - w) * self.vectors[k - 1] + w * self.vectors[k]

    def frame(self, t: float) -> int:
        """Index of the last sample at or before t."""
        return max(0, int(np.searchsorted(self.times, t, side="right")) - 1)


def plan_move(
    start: np.ndarray,
    goal: np.ndarray,
    velocity: np.ndarray,
    acceleration: np.ndarray,
    duration: float = 0.0,
) -> ruckig.Trajectory:
    """A rest-to-rest move (rad) within `velocity` (rad/s) and `acceleration` (rad/s²)
    per joint, taking at least `duration` s; ValueError if ruckig cannot plan it."""
    n = len(start)
    move = ruckig.InputParameter(n)
    move.current_position, move.target_position = list(start), list(goal)
    move.current_velocity = move.current_acceleration = [0.0] * n
    move.target_velocity = move.target_acceleration = [0.0] * n
    move.max_velocity, move.max_acceleration = list(velocity), list(acceleration)
    move.max_jerk = list(np.asarray(acceleration) / JERK_TIME)
    move.minimum_duration = float(duration)
    planned = ruckig.Trajectory(n)
    result = ruckig.Ruckig(n).calculate(move, planned)
    if result not in (ruckig.Result.Working, ruckig.Result.Finished):
        raise ValueError(f"ruckig could not plan the move ({result.name})")
    return planned


def plan_moves(
    waypoints: np.ndarray,
    velocity: np.ndarray,
    acceleration: np.ndarray,
    rate_hz: float,
    durations: Sequence[float] | None = None,
) -> Trajectory:
    """Rest-to-rest moves through `waypoints` ((K, S) rad, K >= 1), sampled at
    rate_hz, each within the limits and at least as long as its `durations` entry
    (s). Each move's length is rounded up to whole samples, so every waypoint is
    a sample. Joints whose waypoints are NaN hold (they must be NaN throughout)."""
    waypoints = np.atleast_2d(np.asarray(waypoints, dtype=float))
    held = np.isnan(waypoints).any(axis=0)
    moving = ~held
    dt = 1.0 / rate_hz
    times, vectors = [0.0], [waypoints[0]]
    for k in range(1, len(waypoints)):
        wanted = 0.0 if durations is None else durations[k - 1]
        a, b = waypoints[k - 1, moving], waypoints[k, moving]
        planned = plan_move(a, b, velocity[moving], acceleration[moving], wanted)
        steps = max(1, math.ceil(planned.duration / dt - 1e-9))
        planned = plan_move(a, b, velocity[moving], acceleration[moving], steps * dt)
        for i in range(1, steps + 1):
            row = np.full(waypoints.shape[1], np.nan)
            row[moving] = b if i == steps else planned.at_time(i * dt)[0]
            times.append(times[-1] + dt)
            vectors.append(row)
    return Trajectory(np.array(times), np.array(vectors))


def minimum_duration(
    start: np.ndarray, goal: np.ndarray, velocity: np.ndarray, acceleration: np.ndarray
) -> float:
    """s: the shortest rest-to-rest move between two poses within the limits."""
    moving = ~(np.isnan(start) | np.isnan(goal))
    if not moving.any():
        return 0.0
    return plan_move(start[moving], goal[moving], velocity[moving], acceleration[moving]).duration
