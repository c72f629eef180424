"""The horn's motion: a trapezoidal velocity profile toward the goal.

State is the horn position θ (ticks, the encoder's frame, before Homing Offset
and Drive Mode are applied) and its velocity θ' (ticks/s). Each substep of at
most 1 ms moves θ' toward

    θ'_want = sign(d) · min(v_max, a·h·(sqrt(1/4 + 2|d|/(a·h²)) − 1/2)),   d = θ_goal − θ,

by at most a_max·h (then θ += θ'·h): full acceleration up to v_max, cruise,
then the largest velocity from which braking a·h per substep still stops at
the goal (the discrete form of sqrt(2 a |d|)). From rest this is the
e-Manual's trapezoid (or triangle, when v_max is never reached); a new goal
mid-motion is joined without a velocity jump, as on the servo.

The substeps are compiled (numba, cached in sim/__pycache__): they run for
every servo on every packet that reaches it, on sim.sync_kernel's path and on
the Python one alike, so both move a horn by the same arithmetic.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

SUBSTEP_S = 0.001
THETA, VELOCITY, ACCEL, TARGET, VMAX, AMAX = range(6)  # a Drive's state, by index


@njit(cache=True)
def run_substeps(s: np.ndarray, dt: float) -> None:
    """Advance the state s (THETA ... AMAX) by dt seconds of substeps (module doc)."""
    theta, velocity, accel, target = s[THETA], s[VELOCITY], s[ACCEL], s[TARGET]
    vmax, amax = s[VMAX], s[AMAX]
    while dt > 0.0 and not (theta == target and velocity == 0.0):
        h = dt if dt < SUBSTEP_S else SUBSTEP_S  # min(SUBSTEP_S, dt)
        distance = target - theta
        direction = 1.0 if distance > 0 else -1.0
        step = amax * h
        # The largest speed from which braking by a·h per substep stops at the goal.
        brake = step * (math.sqrt(0.25 + 2.0 * abs(distance) / (step * h)) - 0.5)
        want = direction * (brake if brake < vmax else vmax)  # min(), NaN alike
        dv = want - velocity
        dv = dv if dv < step else step
        dv = dv if dv > -step else -step
        v_new = velocity + dv
        theta_new = theta + v_new * h
        accel = dv / h
        if (target - theta_new) * direction <= 0.0 and abs(v_new) <= 1.5 * step:
            theta, velocity = target, 0.0
        else:
            theta, velocity = theta_new, v_new
        dt -= h
    if theta == target and velocity == 0.0:
        accel = 0.0
    s[THETA], s[VELOCITY], s[ACCEL] = theta, velocity, accel


class Drive:
    """Position θ (ticks), velocity (ticks/s) and acceleration (ticks/s²) of one horn,
    with its target (ticks) and limits (ticks/s, ticks/s²): `state`, an array that
    sim.sync_kernel moves too."""

    __slots__ = ("state",)

    def __init__(self, theta: float, vmax: float, amax: float) -> None:
        self.state = np.array([theta, 0.0, 0.0, theta, vmax, amax], dtype=np.float64)

    theta = property(lambda self: float(self.state[THETA]))
    velocity = property(lambda self: float(self.state[VELOCITY]))
    accel = property(lambda self: float(self.state[ACCEL]))
    target = property(lambda self: float(self.state[TARGET]))
    vmax = property(lambda self: float(self.state[VMAX]))
    amax = property(lambda self: float(self.state[AMAX]))

    @property
    def settled(self) -> bool:
        s = self.state
        return s[THETA] == s[TARGET] and s[VELOCITY] == 0.0

    def plan(self, target: float, vmax: float, amax: float) -> None:
        """Head for `target` (ticks) with velocity and acceleration limits (ticks/s, ticks/s²)."""
        s = self.state
        s[TARGET], s[VMAX], s[AMAX] = target, vmax, amax

    def stop(self) -> None:
        """Decelerate to rest as soon as the acceleration limit allows (Bus Watchdog stop)."""
        s = self.state
        velocity = float(s[VELOCITY])
        if velocity:
            brake = velocity * abs(velocity) / (2.0 * float(s[AMAX]))
            s[TARGET] = float(s[THETA]) + brake
        else:
            s[TARGET] = s[THETA]

    def release(self) -> None:
        """Torque off: the horn stays where it is, at rest, until moved by hand."""
        s = self.state
        s[VELOCITY] = s[ACCEL] = 0.0
        s[TARGET] = s[THETA]

    def place(self, theta: float) -> None:
        """Move the horn by hand to θ (ticks)."""
        s = self.state
        s[THETA] = s[TARGET] = theta
        s[VELOCITY] = s[ACCEL] = 0.0

    def run(self, dt: float, yield_velocity: float = 0.0) -> None:
        """Advance dt seconds. A nonzero yield_velocity (ticks/s) means an external load
        overpowers the motor and drags the horn at that speed instead."""
        if yield_velocity:
            s = self.state
            s[THETA] = float(s[THETA]) + yield_velocity * dt
            s[VELOCITY], s[ACCEL] = yield_velocity, 0.0
            return
        run_substeps(self.state, dt)
