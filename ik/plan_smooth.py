"""A planned path made short and timed (ik.plan).

shortcut: from each kept pose, the farthest later pose that a checked straight
joint-space move reaches (trying the last, then nearer ones, halving the gap)
is the next; then random pairs of the kept poses, joined where the move passes.

timed: ruckig moves between the kept poses, each time-optimal within
|q'| <= v_max, |q''| <= a_max and |q'''| <= a_max / JERK_TIME. A move from rest
to rest is phase synchronised: every coordinate moves in proportion, along the
straight move that was checked. Through an inner pose the motion keeps going, at
the mean of the mean velocities of the two rest-to-rest moves beside it (at most
PASS_SPEED of each limit), which rounds the corner off; such a move is checked
again, sample to sample, and one that fails stops at both its ends instead.
"""

from __future__ import annotations

import math

import numpy as np
import ruckig

from .plan_check import PoseCheck

JERK_TIME = 0.05  # s to build up to the acceleration limit
RANDOM_TRIES = 12  # random shortcuts tried after the greedy pass
PASS_SPEED = 0.8  # of a coordinate's speed limit, at most, through an inner pose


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
    waypoints: list[np.ndarray], velocity: np.ndarray, acceleration: np.ndarray,
    rate_hz: float, check: PoseCheck,
) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """(times (K,) s, poses (K, n)) sampled at rate_hz through `waypoints` (module
    docstring); every waypoint is a sample."""
    dt = 1.0 / rate_hz
    points = [np.asarray(w, dtype=float) for w in waypoints]
    limits = (velocity, acceleration)
    rest = [
        ruckig_move(a, b, *limits, 0.0).duration for a, b in zip(points, points[1:], strict=False)
    ]
    through = [np.zeros_like(points[0]) for _ in points]
    for k in range(1, len(points) - 1):
        mean = (points[k] - points[k - 1]) / rest[k - 1] + (points[k + 1] - points[k]) / rest[k]
        through[k] = np.clip(0.5 * mean, -PASS_SPEED * velocity, PASS_SPEED * velocity)
    parts: list = [None] * len(rest)
    k = 0
    while k < len(rest):
        ends = through[k], through[k + 1]
        parts[k] = _sampled(points[k], points[k + 1], *limits, dt, *ends)
        moving = bool(np.any(ends[0]) or np.any(ends[1]))
        if moving and not _checked(parts[k], check):
            through[k][:] = 0.0
            through[k + 1][:] = 0.0
            k = max(0, k - 1)  # the move before now ends at rest: made again
            continue
        k += 1
    rows = [points[0]] + [row for part in parts for row in part[1:]]
    return np.arange(len(rows)) * dt, np.array(rows)


def _sampled(a, b, velocity, acceleration, dt: float, leave, arrive) -> list[np.ndarray]:
    """The move from a (leaving at `leave`, rad/s) to b (arriving at `arrive`) in
    whole samples dt apart: a first, b last."""
    move = ruckig_move(a, b, velocity, acceleration, 0.0, leave, arrive)
    steps = max(1, math.ceil(move.duration / dt - 1e-9))
    move = ruckig_move(a, b, velocity, acceleration, steps * dt, leave, arrive)
    return [a] + [np.asarray(move.at_time(i * dt)[0]) for i in range(1, steps)] + [b]


def _checked(rows: list[np.ndarray], check: PoseCheck) -> bool:
    return all(check.move_ok(a, b) for a, b in zip(rows, rows[1:], strict=False))


def ruckig_move(a, b, velocity, acceleration, duration: float = 0.0, leave=None, arrive=None):
    """ruckig's time-optimal move from a to b (rad or m) within `velocity` (rad/s) and
    `acceleration` (rad/s²) per coordinate, jerk-limited (module docstring),
    leaving at `leave` and arriving at `arrive` (rad/s; None: at rest), taking at
    least `duration` s; phase synchronised (a straight line) when both ends are
    at rest. ValueError if ruckig cannot plan it."""
    n = len(a)
    move = ruckig.InputParameter(n)
    move.current_position, move.target_position = list(a), list(b)
    zero = [0.0] * n
    move.current_velocity = zero if leave is None else list(leave)
    move.target_velocity = zero if arrive is None else list(arrive)
    move.current_acceleration = move.target_acceleration = zero
    move.max_velocity, move.max_acceleration = list(velocity), list(acceleration)
    move.max_jerk = list(np.asarray(acceleration) / JERK_TIME)
    if not (np.any(move.current_velocity) or np.any(move.target_velocity)):
        move.synchronization = ruckig.Synchronization.Phase
    move.minimum_duration = float(duration)
    out = ruckig.Trajectory(n)
    result = ruckig.Ruckig(n).calculate(move, out)
    if result not in (ruckig.Result.Working, ruckig.Result.Finished):
        raise ValueError(f"ruckig could not plan the move ({result.name})")
    return out
