"""A planned path made short and timed (ik.plan).

shortcut: from each kept pose, the farthest later pose that a checked straight
joint-space move reaches (trying the last, then nearer ones, halving the gap)
is the next; then random pairs of the kept poses, joined where the move passes.

timed: ruckig moves from rest to rest between the kept poses, each time-optimal
within |q'| <= v_max, |q''| <= a_max, |q'''| <= a_max / JERK_TIME, phase
synchronised, so that every coordinate moves in proportion and the motion is the
straight move that was checked.
"""

from __future__ import annotations

import math

import numpy as np
import ruckig

from .plan_check import PoseCheck

JERK_TIME = 0.05  # s to build up to the acceleration limit
RANDOM_TRIES = 12  # random shortcuts tried after the greedy pass


def shortcut(path: list[np.ndarray], check: PoseCheck, rng: np.random.Generator) -> list:
    """The poses of `path` kept (the first and last always), fewest first greedily."""
    kept, i = [path[0]], 0
    last = len(path) - 1
    while i < last:
        j = last
        while j > i + 1 and not check.move_ok(path[i], path[j]):
            j = i + (j - i) // 2
        kept.append(path[j])
        i = j
    for _ in range(RANDOM_TRIES):
        if len(kept) < 3:
            break
        i, j = sorted(rng.choice(len(kept), 2, replace=False))
        if j - i >= 2 and check.move_ok(kept[i], kept[j]):
            del kept[i + 1 : j]
    return kept


def timed(
    waypoints: list[np.ndarray], velocity: np.ndarray, acceleration: np.ndarray, rate_hz: float
) -> tuple[np.ndarray, np.ndarray]:
    """(times (K,) s, poses (K, n)) sampled at rate_hz through `waypoints`, at rest at
    each (module docstring); every waypoint is a sample."""
    dt = 1.0 / rate_hz
    rows = [waypoints[0]]
    for a, b in zip(waypoints, waypoints[1:], strict=False):
        move = _move(a, b, velocity, acceleration, 0.0)
        steps = max(1, math.ceil(move.duration / dt - 1e-9))
        move = _move(a, b, velocity, acceleration, steps * dt)
        rows += [np.asarray(move.at_time(k * dt)[0]) for k in range(1, steps)] + [b]
    return np.arange(len(rows)) * dt, np.array(rows)


def _move(a, b, velocity, acceleration, duration: float) -> ruckig.Trajectory:
    n = len(a)
    move = ruckig.InputParameter(n)
    move.current_position, move.target_position = list(a), list(b)
    zero = [0.0] * n
    move.current_velocity = move.target_velocity = zero
    move.current_acceleration = move.target_acceleration = zero
    move.max_velocity, move.max_acceleration = list(velocity), list(acceleration)
    move.max_jerk = list(np.asarray(acceleration) / JERK_TIME)
    move.synchronization = ruckig.Synchronization.Phase
    move.minimum_duration = float(duration)
    out = ruckig.Trajectory(n)
    result = ruckig.Ruckig(n).calculate(move, out)
    if result not in (ruckig.Result.Working, ruckig.Result.Finished):
        raise ValueError(f"ruckig could not time the move ({result.name})")
    return out
