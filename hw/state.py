"""What a servo reports, decoded into joint units: hw.ServoState.

Positions and velocities are in the joint's frame (the spec's offset and
direction applied): rad, rad/s. Load is a fraction of the servo's maximum
(Current Limit, or 100 % load), signed in the joint's direction.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

from .status import Status

if TYPE_CHECKING:  # only for the hints: mapping already depends on what depends on this
    from .mapping import ServoSpec

HARDWARE_ERRORS = {  # Protocol 2.0 Hardware Error Status bits
    0x01: "voltage",
    0x04: "overheating",
    0x08: "encoder",
    0x10: "electrical_shock",
    0x20: "overload",
}
STATUS1_ERRORS = {0x01: "voltage", 0x04: "overheating", 0x20: "overload"}  # 1.0 ERR bits
BLOCK2 = (64, 83)  # Torque Enable (64) .. Present Temperature (146), one read
BLOCK1 = (24, 23)  # Torque Enable (24) .. Moving (46)


@dataclass(frozen=True)
class ServoState:
    """One servo now: position (rad), velocity (rad/s), load (fraction, signed),
    temperature (°C), voltage (V), moving, errors (names; empty when healthy),
    watchdog_tripped (kept apart from errors: the next write re-arms it) and torque
    (Torque Enable as the servo reports it)."""

    position: float
    velocity: float
    load: float
    temperature: float
    voltage: float
    moving: bool
    errors: frozenset[str]
    watchdog_tripped: bool
    torque: bool = True


def error_names(bits: int, table: Mapping[int, str] = HARDWARE_ERRORS) -> frozenset[str]:
    """Names of the error bits: of a 2.0 Hardware Error Status (HARDWARE_ERRORS), or of
    a 1.0 ERR byte (STATUS1_ERRORS)."""
    return frozenset(name for bit, name in table.items() if bits & bit)


def _direction_value(raw: int) -> int:
    """Protocol 1.0 speed and load: 10-bit magnitude, bit 10 set for CW (negative)."""
    magnitude = raw & 0x3FF
    return -magnitude if raw & 0x400 else magnitude


def _field(spec: ServoSpec, status: Status, base: int, name: str) -> int:
    item = spec.servo.items[name]
    return status.value(item.signed, item.address - base, item.size)


def decode2(spec: ServoSpec, status: Status, load_max: float) -> ServoState:
    """ServoState from the BLOCK2 read of an X-series servo."""
    field = functools.partial(_field, spec, status, BLOCK2[0])
    servo = spec.servo
    load_raw = field(servo.load_item)
    load = load_raw / load_max if servo.load_item == "present_current" else load_raw / 1000
    return ServoState(
        position=spec.to_angle(field("present_position")),
        velocity=spec.direction * field("present_velocity") * servo.rad_s_per_unit,
        load=spec.direction * load,
        temperature=float(field("present_temperature")),
        voltage=field("present_input_voltage") / 10,
        moving=bool(field("moving")),
        errors=error_names(field("hardware_error_status")),
        watchdog_tripped=field("bus_watchdog") == -1,
        torque=bool(field("torque_enable")),
    )


def decode1(spec: ServoSpec, status: Status) -> ServoState:
    """ServoState from the BLOCK1 read of an AX / MX servo (errors from its ERR byte)."""
    field = functools.partial(_field, spec, status, BLOCK1[0])
    return ServoState(
        position=spec.to_angle(field("present_position")),
        velocity=spec.direction
        * _direction_value(field("present_speed"))
        * spec.servo.rad_s_per_unit,
        load=spec.direction * _direction_value(field("present_load")) / 1023,
        temperature=float(field("present_temperature")),
        voltage=field("present_voltage") / 10,
        moving=bool(field("moving")),
        errors=error_names(status.error, STATUS1_ERRORS),
        watchdog_tripped=False,
        torque=bool(field("torque_enable")),
    )
