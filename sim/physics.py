"""ServoPhysics: a simulated servo's motor in the simulator's units (ticks, s), from its
model: what telemetry and refusals need to know of the motion without reaching
into the servo.

speed is the no-load speed, ticks/s; acceleration, ticks/s², the unlimited
one: the no-load speed reached in SATURATION_S from rest; ticks_per_s_per_unit
converts the velocity items' unit (e.g. 0.229 rpm) to ticks/s.
"""

from __future__ import annotations

from dataclasses import dataclass, field

SATURATION_S = 0.01  # s: unlimited acceleration reaches the no-load speed in this time


@dataclass(frozen=True)
class ServoPhysics:
    """ticks_per_rev, no_load_rpm and velocity_unit_rpm of a model; the rest follows."""

    ticks_per_rev: float
    no_load_rpm: float
    velocity_unit_rpm: float
    speed: float = field(init=False)
    acceleration: float = field(init=False)
    ticks_per_s_per_unit: float = field(init=False)

    def __post_init__(self) -> None:
        speed = self.no_load_rpm * self.ticks_per_rev / 60.0
        object.__setattr__(self, "speed", speed)
        object.__setattr__(self, "acceleration", speed / SATURATION_S)
        per_unit = self.velocity_unit_rpm * self.ticks_per_rev / 60.0
        object.__setattr__(self, "ticks_per_s_per_unit", per_unit)
