"""What a servo refuses, and with which error, before it changes anything.

The e-Manual's rules: read-only items and EEPROM items while torque is on
(Protocol 2.0) or while Lock is set (1.0) -> access error; a value outside an
item's fixed range -> data range error, outside a bound that follows another
item (Goal Position within Min/Max Position Limit, Goal Velocity within Velocity
Limit ...) -> data limit error; goal items after the Bus Watchdog tripped ->
data range error; in Protocol 2.0, data that covers only part of an item (two
bytes of the 4-byte Goal Position, the e-Manual's own example) -> data length
error. Bounds are checked against the values the same packet writes.
"""

from __future__ import annotations

from enum import IntEnum
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .control_table import Item
    from .servo import SimServo

GOAL_ITEMS = frozenset({"goal_pwm", "goal_current", "goal_velocity", "goal_position"})
PROTOCOL_TYPES = {(1, 2): {1, 2}, (2, 22): {2, 20, 21, 22}}


class Refusal(IntEnum):
    """Why an instruction was refused: the Protocol 2.0 error numbers."""

    RESULT_FAIL = 1
    INSTRUCTION = 2
    CRC = 3
    DATA_RANGE = 4
    DATA_LENGTH = 5
    DATA_LIMIT = 6
    ACCESS = 7

    def bit1(self) -> int:
        """The Protocol 1.0 error bit: instruction 6, checksum 4, angle limit 1, range 3."""
        return {Refusal.INSTRUCTION: 0x40, Refusal.CRC: 0x10, Refusal.DATA_LIMIT: 0x02}.get(
            self, 0x08
        )


def check_write(servo: SimServo, address: int, data: bytes) -> Refusal | None:
    """The refusal a write of `data` at `address` earns, or None if the servo accepts it."""
    table, spec = servo.table, servo.spec
    end = address + len(data)
    if not data:
        return Refusal.DATA_LENGTH
    items = table.items_at(address, len(data))
    if end > len(table.data) or not items:
        return Refusal.ACCESS
    for item in items:
        if not item.writable or _eeprom_locked(servo, item):
            return Refusal.ACCESS
    partial = items[0].address < address or items[-1].address + items[-1].size > end
    if partial and servo.protocol == 2.0:
        return Refusal.DATA_LENGTH
    tripped = spec.protocol == 2.0 and table.value("bus_watchdog") == -1
    if len(items) == 1 and items[0].address == address and items[0].size == len(data):
        item = items[0]  # the common case: one whole item, checked without a trial write
        if tripped and item.name in GOAL_ITEMS:
            return Refusal.DATA_RANGE
        return _check_value(servo, item, int.from_bytes(data, "little", signed=item.signed))
    old = bytes(table.data[address:end])
    table.poke(address, data)
    try:
        for item in items:
            if tripped and item.name in GOAL_ITEMS:
                return Refusal.DATA_RANGE
            refusal = _check_value(servo, item, table.value(item.name))
            if refusal is not None:
                return refusal
        return None
    finally:
        table.poke(address, old)


def _eeprom_locked(servo: SimServo, item: Item) -> bool:
    if item.address >= servo.spec.eeprom_end:
        return False
    if servo.spec.protocol == 2.0:
        return servo.torque_on
    return servo.table.value("lock") == 1


def _check_value(servo: SimServo, item: Item, value: int) -> Refusal | None:
    table = servo.table
    lo, hi = table.bounds(item)
    if not lo <= value <= hi:
        follows = isinstance(item.lo, str) or isinstance(item.hi, str)
        return Refusal.DATA_LIMIT if follows else Refusal.DATA_RANGE
    if item.name == "protocol_type" and value not in PROTOCOL_TYPES[(item.lo, item.hi)]:
        return Refusal.DATA_RANGE
    if item.name == "goal_position" and not _within_position_limits(servo, value):
        return Refusal.DATA_LIMIT
    if item.name == "torque_enable" and value == 1 and _shut_down(servo):
        return Refusal.RESULT_FAIL
    return None


def _within_position_limits(servo: SimServo, goal: int) -> bool:
    table = servo.table
    if servo.spec.protocol == 2.0:
        if table.value("operating_mode") != 3:
            return True  # extended and current-based position modes are multi-turn
        return table.value("min_position_limit") <= goal <= table.value("max_position_limit")
    return table.value("cw_angle_limit") <= goal <= table.value("ccw_angle_limit")


def _shut_down(servo: SimServo) -> bool:
    """Protocol 2.0: after a shutdown only a reboot gives torque back."""
    return servo.spec.protocol == 2.0 and servo.table.value("hardware_error_status") != 0
