"""Servo-vector trajectories: samples over time, and smooth moves planned by ruckig.

A Trajectory holds servo vectors (rad, one per servo in the puppet's order) at
strictly increasing times (s); NaN in a column means "this joint holds". It is
sampled by linear interpolation: recordings are dense (one row per tick), and
planned moves are sampled at the control rate.

`plan_moves` joins waypoints by rest-to-rest moves that ruckig plans with
limited velocity, acceleration and jerk (ik.plan_smooth.ruckig_move, which times
planned moves too):

    |q'| <= v_max,   |q''| <= a_max,   |q'''| <= a_max / ik.plan_smooth.JERK_TIME

so velocity and acceleration are continuous, and each waypoint is passed
exactly, at rest, at the end of a straight line (phase synchronised over every
joint). ruckig's community version has no intermediate waypoints, hence one
move per pair; stopping at each keyframe is what an animator asks of a keyframe
anyway.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import ruckig

from ik.plan_smooth import ruckig_move


@dataclass(frozen=True)
class Trajectory:
    """times: (N,) s, strictly increasing; vectors: (N, S) rad (NaN: hold)."""

    times: np.ndarray
    vectors: np.ndarray

    def __post_init__(self) -> None:
        times = np.asarray(self.times, dtype=float)
        if times.ndim != 1 or len(times) == 0 or not np.all(np.isfinite(times)):
            raise ValueError("a trajectory's times must be finite numbers (s), one per row")
        if np.any(np.diff(times) <= 0):
            raise ValueError("a trajectory's times must increase")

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

    def end_velocity(self, end: int) -> np.ndarray:
        """rad/s at the first (end 0) or last (end -1) sample; 0 where it holds."""
        if len(self.times) < 2:
            return np.zeros(self.vectors.shape[1])
        k = 0 if end == 0 else len(self.times) - 2
        v = (self.vectors[k + 1] - self.vectors[k]) / (self.times[k + 1] - self.times[k])
        return np.nan_to_num(v)

    def frame(self, t: float) -> int:
        """Index of the last sample at or before t."""
        return max(0, int(np.searchsorted(self.times, t, side="right")) - 1)


def plan_move(
    start: np.ndarray,
    goal: np.ndarray,
    velocity: np.ndarray,
    acceleration: np.ndarray,
    duration: float = 0.0,
    start_velocity: np.ndarray | None = None,
    goal_velocity: np.ndarray | None = None,
) -> ruckig.Trajectory:
    """A move (rad) within `velocity` (rad/s) and `acceleration` (rad/s²) per joint,
    taking at least `duration` s, from rest (or `start_velocity`, rad/s) to rest (or
    `goal_velocity`), a straight line from rest to rest; ValueError if ruckig cannot
    plan it. A move that starts or ends moving may overshoot its ends."""
    return ruckig_move(start, goal, velocity, acceleration, duration, start_velocity, goal_velocity)


def plan_moves(
    waypoints: np.ndarray,
    velocity: np.ndarray,
    acceleration: np.ndarray,
    rate_hz: float,
    durations: Sequence[float] | None = None,
    start_velocity: np.ndarray | None = None,
    goal_velocity: np.ndarray | None = None,
) -> Trajectory:
    """Moves through `waypoints` ((K, S) rad, K >= 1), at rest at each, sampled at
    rate_hz, each within the limits and at least as long as its `durations` entry
    (s); the first may start at `start_velocity` and the last end at `goal_velocity`
    (rad/s) instead of at rest. Each move's length is rounded up to whole samples,
    so every waypoint is a sample. Joints whose waypoints are NaN hold (they must
    be NaN throughout)."""
    waypoints = np.atleast_2d(np.asarray(waypoints, dtype=float))
    held = np.isnan(waypoints).any(axis=0)
    moving = ~held
    dt = 1.0 / rate_hz
    last = len(waypoints) - 1
    times, vectors = [0.0], [waypoints[0]]
    for k in range(1, len(waypoints)):
        wanted = 0.0 if durations is None else durations[k - 1]
        a, b = waypoints[k - 1, moving], waypoints[k, moving]
        ends = (
            None if start_velocity is None or k > 1 else start_velocity[moving],
            None if goal_velocity is None or k < last else goal_velocity[moving],
        )
        limits = velocity[moving], acceleration[moving]
        planned = plan_move(a, b, *limits, wanted, *ends)
        steps = max(1, math.ceil(planned.duration / dt - 1e-9))
        planned = plan_move(a, b, *limits, steps * dt, *ends)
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
