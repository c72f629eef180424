"""From physics to control table and back: telemetry items and profile limits.

Units on the table side are the e-Manual's: velocity in Profile/Present Velocity
units (0.229 rpm X-series, 0.111 rpm AX, 0.114 rpm MX), Profile Acceleration in
214.577 rev/min², current in the model's Present Current unit, load in 0.1 %,
voltage in 0.1 V, temperature in °C. Protocol 1.0 speed and load are a
magnitude with bit 10 set for the CW (decreasing) direction.
"""

from __future__ import annotations

import struct
from collections.abc import Callable
from typing import TYPE_CHECKING, NamedTuple

if TYPE_CHECKING:
    from .control_table import Item
    from .servo import SimServo

REV_PER_MIN2 = 214.577  # Profile Acceleration unit (X-series), rev/min²
MX_ACCEL_DEG_S2 = 8.583  # Goal Acceleration unit (MX), deg/s²
Source = Callable[["SimServo"], float]
_FORMATS = {
    (1, False): "<B",
    (1, True): "<b",
    (2, False): "<H",
    (2, True): "<h",
    (4, False): "<I",
    (4, True): "<i",
}


class Telemetry(NamedTuple):
    """One telemetry item: its bytes [start, stop), how it is packed, its raw range,
    and where its value comes from."""

    start: int
    stop: int
    packer: struct.Struct
    lo: int
    hi: int
    source: Source


def _telemetry(item: Item, source: Source) -> Telemetry:
    bits = 8 * item.size
    lo, hi = (-(1 << (bits - 1)), (1 << (bits - 1)) - 1) if item.signed else (0, (1 << bits) - 1)
    packer = struct.Struct(_FORMATS[(item.size, item.signed)])
    return Telemetry(item.address, item.address + item.size, packer, lo, hi, source)


def _direction_bit(value: float) -> int:
    magnitude = min(1023, round(abs(value)))
    return magnitude | 0x400 if value < 0 else magnitude


def _position(servo: SimServo) -> float:
    settings = servo.settings
    return settings.sign * servo.drive.theta + settings.offset


def _velocity(servo: SimServo) -> float:
    return servo.settings.sign * servo.drive.velocity / servo.physics.ticks_per_s_per_unit


def _current(servo: SimServo) -> float:
    return servo.load * servo.spec.stall_current_ma / servo.spec.current_unit_ma


_COMMON: dict[str, Source] = {
    "present_position": _position,
    "present_temperature": lambda servo: servo.temperature,
    "moving": lambda servo: 0 if servo.drive.settled else 1,
    "realtime_tick": lambda servo: int(servo.time * 1000) % 32768,
}
_SOURCES2: dict[str, Source] = {
    **_COMMON,
    "present_velocity": _velocity,
    "velocity_trajectory": _velocity,
    "position_trajectory": lambda servo: servo.position_of(servo.drive.target),
    "present_pwm": lambda servo: servo.load * 885,
    "present_load": lambda servo: servo.load * 1000,
    "present_current": _current,
    "present_input_voltage": lambda servo: servo.volts * 10,
    "moving_status": lambda servo: _moving_status(servo),
}
_SOURCES1: dict[str, Source] = {
    **_COMMON,
    "present_speed": lambda servo: _direction_bit(_velocity(servo)),
    "present_load": lambda servo: _direction_bit(servo.load * 1023),
    "present_voltage": lambda servo: servo.volts * 10,
}
_PLAN: dict[str, list[Telemetry]] = {}
_WINDOWS: dict[tuple[str, int, int], list[Telemetry]] = {}


def _plan_for(servo: SimServo) -> list[Telemetry]:
    plan = _PLAN.get(servo.spec.name)
    if plan is None:
        sources = _SOURCES2 if servo.spec.protocol == 2.0 else _SOURCES1
        plan = [
            _telemetry(item, sources[item.name])
            for item in servo.spec.items
            if item.name in sources
        ]
        _PLAN[servo.spec.name] = plan
    return plan


def publish(servo: SimServo, address: int = 0, length: int = 1 << 16) -> None:
    """Write the telemetry items (present position, velocity, load, voltage,
    temperature, moving, tick) that overlap [address, address + length)."""
    key = (servo.spec.name, address, length)
    window = _WINDOWS.get(key)
    if window is None:
        end = address + length
        window = [t for t in _plan_for(servo) if t.start < end and address < t.stop]
        _WINDOWS[key] = window
    data = servo.table.data
    for telemetry in window:
        value = max(telemetry.lo, min(telemetry.hi, round(telemetry.source(servo))))
        telemetry.packer.pack_into(data, telemetry.start, value)


def _moving_status(servo: SimServo) -> int:
    """Moving Status: bit 0 in position, bit 1 profile ongoing, bits 4-5 profile type."""
    table, drive = servo.table, servo.drive
    in_position = abs(drive.target - drive.theta) <= 1.0
    velocity, accel = table.value("profile_velocity"), table.value("profile_acceleration")
    kind = (0b11 if accel else 0b01) if velocity else 0b00
    return (kind << 4) | (0 if drive.settled else 0b10) | (1 if in_position else 0)


def profile_limits(servo: SimServo, goal: int) -> tuple[float, float]:
    """Velocity (ticks/s) and acceleration (ticks/s²) limits toward a new goal."""
    spec, table = servo.spec, servo.table
    unit = servo.physics.ticks_per_s_per_unit
    v_phys, a_phys = servo.physics.speed, servo.physics.acceleration
    if spec.protocol == 1.0:
        speed = table.value("moving_speed") & 0x3FF
        v = min(v_phys, speed * unit) if speed else v_phys
        accel = table.value("goal_acceleration") if "goal_acceleration" in spec.by_name else 0
        a = accel * MX_ACCEL_DEG_S2 / 360.0 * spec.ticks_per_rev if accel else a_phys
        return v, min(a, a_phys)
    timed = timed_profile(servo)
    if timed is not None:
        return time_based_limits(servo, goal, timed)
    v_cap = _velocity_cap(servo)
    velocity, accel = table.value("profile_velocity"), table.value("profile_acceleration")
    v = min(v_cap, velocity * unit) if velocity else v_cap
    a = accel * REV_PER_MIN2 / 3600.0 * spec.ticks_per_rev if accel else a_phys
    return v, min(a, a_phys)


def time_based(servo: SimServo) -> bool:
    """Drive Mode's time-based profile bit (Protocol 2.0)."""
    return servo.spec.protocol == 2.0 and bool(servo.table.value("drive_mode") & 0b100)


class TimedProfile(NamedTuple):
    """A time-based profile's items: Profile Velocity and Profile Acceleration (ms),
    and the velocity cap (ticks/s) of the Velocity Limit and the motor."""

    total_ms: int
    accel_ms: int
    v_cap: float


def _velocity_cap(servo: SimServo) -> float:
    limit = servo.table.value("velocity_limit")
    v_phys = servo.physics.speed
    return min(v_phys, limit * servo.physics.ticks_per_s_per_unit) if limit else v_phys


def timed_profile(servo: SimServo) -> TimedProfile | None:
    """The time-based profile's items, or None when the profile is velocity-based."""
    if not time_based(servo):
        return None
    table = servo.table
    velocity, accel = table.value("profile_velocity"), table.value("profile_acceleration")
    return TimedProfile(velocity, accel, _velocity_cap(servo))


def time_based_limits(servo: SimServo, goal: int, timed: TimedProfile) -> tuple[float, float]:
    """Drive Mode's time-based profile: reach the goal in Profile Velocity ms,
    accelerating for Profile Acceleration ms (at most half of it)."""
    total_ms, accel_ms, v_cap = timed
    a_phys = servo.physics.acceleration
    distance = abs(servo.theta_of(goal) - servo.drive.theta)
    if total_ms == 0 or distance == 0:
        return v_cap, a_phys
    total, ramp = total_ms / 1000.0, min(accel_ms, total_ms / 2) / 1000.0
    if ramp == 0:
        return min(v_cap, distance / total), a_phys
    v = distance / (total - ramp)
    return min(v_cap, v), min(a_phys, v / ramp)
