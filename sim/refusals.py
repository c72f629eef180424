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
from typing import TYPE_CHECKING, NamedTuple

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


class WholeItemRule(NamedTuple):
    """What a write of one whole item is checked against, valid while the control
    table's version (every item but Goal Position) stands: a refusal whatever the
    value, or the value's range [lo, hi] and, for Goal Position, the position limits."""

    version: int
    general: bool  # not one whole plain item: take the general path
    refusal: Refusal | None
    signed: bool
    lo: int
    hi: int
    out_of_range: Refusal
    limit_lo: int
    limit_hi: int
    goal: bool = False  # Goal Position, refused only for its value: SimServo's short path


def write_rule(servo: SimServo, address: int, size: int) -> WholeItemRule:
    """The servo's rule for a write of `size` bytes at `address`, kept until its
    control table's version moves on."""
    rule = servo.write_rules.get((address, size))
    if rule is None or rule.version != servo.table.version:
        rule = servo.write_rules[(address, size)] = _whole_item_rule(servo, address, size)
    return rule


def check_write(servo: SimServo, address: int, data: bytes) -> Refusal | None:
    """The refusal a write of `data` at `address` earns, or None if the servo accepts it."""
    rule = write_rule(servo, address, len(data))
    if rule.general:
        return _check_any_write(servo, address, data)
    if rule.refusal is not None:
        return rule.refusal
    return value_refusal(rule, int.from_bytes(data, "little", signed=rule.signed))


def value_refusal(rule: WholeItemRule, value: int) -> Refusal | None:
    """The refusal a write of `value` (raw) earns under a rule with no refusal of its own."""
    if not rule.lo <= value <= rule.hi:
        return rule.out_of_range
    if not rule.limit_lo <= value <= rule.limit_hi:
        return Refusal.DATA_LIMIT
    return None


def _whole_item_rule(servo: SimServo, address: int, size: int) -> WholeItemRule:
    """The rule of a write of exactly one item with no value-specific check (or one
    that sends the write down the general path). Every input it reads is counted by
    the table's version: bounds follow RW items; torque, Lock and the Bus Watchdog
    are RW items."""
    table = servo.table
    version = table.version
    item = table.item_at(address)
    if item is None or item.size != size or item.name in ("protocol_type", "torque_enable"):
        return WholeItemRule(version, True, None, False, 0, 0, Refusal.DATA_RANGE, 0, 0)
    refusal = None
    if not item.writable or _eeprom_locked(servo, item):
        refusal = Refusal.ACCESS
    elif item.name in GOAL_ITEMS and _tripped(servo):
        refusal = Refusal.DATA_RANGE
    lo, hi = table.bounds(item)
    follows = isinstance(item.lo, str) or isinstance(item.hi, str)
    limit_lo, limit_hi = -(1 << 40), 1 << 40
    if item.name == "goal_position" and not _multi_turn(servo):
        limit_lo, limit_hi = _position_limits(servo)
    out = Refusal.DATA_LIMIT if follows else Refusal.DATA_RANGE
    goal = item.name == "goal_position" and refusal is None
    return WholeItemRule(
        version, False, refusal, item.signed, lo, hi, out, limit_lo, limit_hi, goal
    )


def _tripped(servo: SimServo) -> bool:
    return servo.spec.protocol == 2.0 and servo.table.value("bus_watchdog") == -1


def _check_any_write(servo: SimServo, address: int, data: bytes) -> Refusal | None:
    table = servo.table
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
    tripped = _tripped(servo)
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
    if _multi_turn(servo):
        return True
    lo, hi = _position_limits(servo)
    return lo <= goal <= hi


def _multi_turn(servo: SimServo) -> bool:
    """Extended and current-based position modes take any goal (multi-turn)."""
    return servo.spec.protocol == 2.0 and servo.table.value("operating_mode") != 3


def _position_limits(servo: SimServo) -> tuple[int, int]:
    table = servo.table
    if servo.spec.protocol == 2.0:
        return table.value("min_position_limit"), table.value("max_position_limit")
    return table.value("cw_angle_limit"), table.value("ccw_angle_limit")


def _shut_down(servo: SimServo) -> bool:
    """Protocol 2.0: after a shutdown only a reboot gives torque back."""
    return servo.spec.protocol == 2.0 and servo.table.value("hardware_error_status") != 0
