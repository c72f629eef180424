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
"""

from __future__ import annotations

import math

SUBSTEP_S = 0.001


class Drive:
    """Position θ (ticks), velocity (ticks/s) and acceleration (ticks/s²) of one horn."""

    def __init__(self, theta: float, vmax: float, amax: float) -> None:
        self.theta = float(theta)
        self.velocity = 0.0
        self.accel = 0.0
        self.target = float(theta)
        self.vmax = vmax
        self.amax = amax

    @property
    def settled(self) -> bool:
        return self.theta == self.target and self.velocity == 0.0

    def plan(self, target: float, vmax: float, amax: float) -> None:
        """Head for `target` (ticks) with velocity and acceleration limits (ticks/s, ticks/s²)."""
        self.target, self.vmax, self.amax = float(target), vmax, amax

    def stop(self) -> None:
        """Decelerate to rest as soon as the acceleration limit allows (Bus Watchdog stop)."""
        if self.velocity:
            brake = self.velocity * abs(self.velocity) / (2.0 * self.amax)
            self.target = self.theta + brake
        else:
            self.target = self.theta

    def release(self) -> None:
        """Torque off: the horn stays where it is, at rest, until moved by hand."""
        self.velocity = self.accel = 0.0
        self.target = self.theta

    def place(self, theta: float) -> None:
        """Move the horn by hand to θ (ticks)."""
        self.theta = self.target = float(theta)
        self.velocity = self.accel = 0.0

    def run(self, dt: float, yield_velocity: float = 0.0) -> None:
        """Advance dt seconds. A nonzero yield_velocity (ticks/s) means an external load
        overpowers the motor and drags the horn at that speed instead."""
        if yield_velocity:
            self.theta += yield_velocity * dt
            self.velocity, self.accel = yield_velocity, 0.0
            return
        # The substep's arithmetic, on locals: this loop runs for every servo on every
        # packet that reaches it.
        theta, velocity, accel, target = self.theta, self.velocity, self.accel, self.target
        vmax, amax = self.vmax, self.amax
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
        self.theta, self.velocity, self.accel = theta, velocity, accel
