"""Bring one servo's control table to what its ServoSpec asks, writing only what differs.

Order matters on the X-series: Drive Mode and Operating Mode first (changing
the mode resets goals), then Homing Offset, position and velocity limits
(EEPROM: written with torque off, the only time connect() drops torque), then
RAM items. Every write is read back; a servo that refuses or does not keep a
value raises ServoError naming the ID, joint, item and value.
"""

from __future__ import annotations

from .bus import Bus
from .errors import BusError, ServoError
from .mapping import ServoSpec

WATCHDOG_UNIT_S = 0.02
POSITION_LIMITS1 = ("cw_angle_limit", "ccw_angle_limit")
POSITION_LIMITS2 = ("min_position_limit", "max_position_limit")
ATTEMPTS = 10  # a lost or corrupted packet during set-up is retried (each try is short)


def who(spec: ServoSpec) -> str:
    return f"ID {spec.id} (joint {spec.joint!r})"


def desired_items(spec: ServoSpec) -> list[tuple[str, int]]:
    """(item, raw value) pairs in the order they must be written."""
    settings = dict(spec.settings or {})
    low, high = spec.tick_limits
    units = spec.velocity_units
    if POSITION_LIMITS1[0] in spec.servo.items:  # an AX / MX table (Protocol 1.0)
        items = [("return_delay_time", 0), *zip(POSITION_LIMITS1, (low, high), strict=True)]
        items.append(("moving_speed", settings.pop("moving_speed", units)))
        return items + sorted(settings.items())
    mode = settings.pop("operating_mode", operating_mode(spec))
    drive = settings.pop("drive_mode", 0)
    items = [
        ("drive_mode", drive),
        ("operating_mode", mode),
        ("homing_offset", 0),
        ("return_delay_time", 0),
        ("velocity_limit", units),
    ]
    if mode == 3:
        items += list(zip(POSITION_LIMITS2, (low, high), strict=True))
    eeprom = sorted((k, v) for k, v in settings.items() if spec.servo.is_eeprom(k))
    ram = sorted((k, v) for k, v in settings.items() if not spec.servo.is_eeprom(k))
    if not drive & 0b100 and "profile_velocity" not in settings:
        ram.insert(0, ("profile_velocity", units))  # the servo itself never outruns the limit
    return items + eeprom + ram


def operating_mode(spec: ServoSpec) -> int:
    """Protocol 2.0 Operating Mode: the settings', else 3 (position) or 4 (extended)."""
    return (spec.settings or {}).get("operating_mode", 4 if spec.continuous else 3)


def position_limit_items(spec: ServoSpec) -> tuple[str, str] | None:
    """The two items (EEPROM) within which the servo itself takes a Goal Position, or
    None where it takes any (extended, current-based position, wheel modes)."""
    if spec.continuous:
        return None
    if POSITION_LIMITS1[0] in spec.servo.items:
        return POSITION_LIMITS1
    return POSITION_LIMITS2 if operating_mode(spec) == 3 else None


def ram_items(spec: ServoSpec) -> list[tuple[str, int]]:
    """The RAM items desired_items sets: a power cycle puts them back to defaults."""
    return [(name, value) for name, value in desired_items(spec) if not spec.servo.is_eeprom(name)]


def read_item(bus: Bus, spec: ServoSpec, name: str) -> int:
    item = spec.servo.item(name)
    status = bus.read_at(spec.id, item.address, item.size, attempts=ATTEMPTS)
    if status is None:
        raise BusError(f"{who(spec)} on {bus} does not answer a read of {name}")
    return status.value(item.signed)


def write_item(bus: Bus, spec: ServoSpec, name: str, value: int) -> None:
    """Write one item and read it back; ServoError if refused or not kept."""
    item = spec.servo.item(name)
    status = bus.write_at(spec.id, item.address, item.size, value, attempts=ATTEMPTS)
    if status is None:
        raise BusError(f"{who(spec)} on {bus} does not answer a write of {name}")
    reason = bus.protocol.refusal(status.error)
    if reason:
        raise ServoError(
            f"{who(spec)} refused {name}={value}: {reason}", id=spec.id, joint=spec.joint
        )
    kept = read_item(bus, spec, name)
    if kept != value:
        raise ServoError(
            f"{who(spec)} was written {name}={value} but reads {kept}", id=spec.id, joint=spec.joint
        )


def configure(bus: Bus, spec: ServoSpec) -> list[str]:
    """Write the items that differ from the spec's; returns their names."""
    changes = [
        (name, value) for name, value in desired_items(spec) if read_item(bus, spec, name) != value
    ]
    eeprom = any(spec.servo.is_eeprom(name) for name, _ in changes)
    if eeprom and bus.protocol.torque_locks_eeprom and read_item(bus, spec, "torque_enable"):
        write_item(bus, spec, "torque_enable", 0)
    for name, value in changes:
        write_item(bus, spec, name, value)
    return [name for name, _ in changes]


def watchdog_units(seconds: float) -> int:
    """Bus Watchdog item value for a timeout in s (20 ms units, 1-127)."""
    return max(1, min(127, round(seconds / WATCHDOG_UNIT_S)))


def arm_watchdog(bus: Bus, spec: ServoSpec, seconds: float) -> None:
    """Arm the Bus Watchdog (X-series): 0 first, which also clears a tripped one."""
    if "bus_watchdog" not in spec.servo.items or seconds <= 0:
        return
    units = watchdog_units(seconds)
    write_item(bus, spec, "bus_watchdog", 0)
    write_item(bus, spec, "bus_watchdog", units)
