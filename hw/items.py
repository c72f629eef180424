"""hw.items: one servo's control-table items by their e-Manual names (snake case), read
and written by name, each write checked against the item's access and range and,
for an EEPROM item, the torque, before anything is sent."""

from __future__ import annotations

from dataclasses import dataclass

from .bus import Bus
from .errors import BusError
from .models import BY_NUMBER, Item, ServoModel, model_name

ERRORS2 = {1: "result fail", 2: "instruction error", 3: "CRC error", 4: "data range error",
           5: "data length error", 6: "data limit error", 7: "access error"}  # fmt: skip


@dataclass(frozen=True)
class ItemValue:
    """An item's name, definition and raw value as read."""

    name: str
    item: Item
    value: int
    eeprom: bool


def model_at(bus: Bus, id_: int) -> ServoModel:
    """The model of the servo answering at `id_`; BusError if none does, or one hw
    does not know."""
    number = bus.ping(id_, attempts=3)
    if number is None:
        raise BusError(f"no servo answers at ID {id_} on {bus}")
    model = BY_NUMBER.get(number)
    if model is None:
        raise BusError(f"ID {id_} is a {model_name(number)}, whose table hw does not know")
    return model


def item_of(model: ServoModel, name: str) -> Item:
    """The item called `name`; BusError listing the model's items."""
    item = model.items.get(name)
    if item is None:
        known = ", ".join(sorted(model.items))
        raise BusError(f"{model.name} has no item {name!r} (its items: {known})")
    return item


def read_items(bus: Bus, id_: int, model: ServoModel, names=None) -> list[ItemValue]:
    """The items `names` (default: the whole table, by address) as the servo reads them."""
    names = list(names) if names else sorted(model.items, key=lambda n: model.items[n].address)
    out = []
    for name in names:
        item = item_of(model, name)
        status = bus.read(id_, item.address, item.size, attempts=3)
        if status is None:
            raise BusError(f"ID {id_} did not answer the read of {name}")
        out.append(ItemValue(name, item, status.value(item.signed), model.is_eeprom(name)))
    return out


def check_write(model: ServoModel, name: str, value: int, torque_on: bool) -> Item:
    """The item to write `value` (raw) to; BusError (nothing sent) if it is unknown,
    read-only, out of its range or its size, or EEPROM while the torque is on."""
    item = item_of(model, name)
    if not item.writable:
        raise BusError(f"{name} is read-only")
    bits = 8 * item.size
    low = item.low if item.low is not None else (-(1 << (bits - 1)) if item.signed else 0)
    high = item.high if item.high is not None else (1 << (bits - 1 if item.signed else bits)) - 1
    if not low <= value <= high:
        raise BusError(f"{name} = {value} is out of its range {low}..{high}")
    if model.is_eeprom(name) and torque_on:
        raise BusError(
            f"{name} is an EEPROM item, written only with torque off: turn it off "
            "(torque_enable=0, or give --torque-off)"
        )
    return item


def write_item(bus: Bus, id_: int, name: str, item: Item, value: int) -> None:
    """Write a checked item (check_write); BusError with the servo's refusal, if any."""
    status = bus.write(id_, item.address, item.size, value, attempts=3)
    if status is None:
        raise BusError(f"ID {id_} did not answer the write of {name}")
    code = status.error & 0x7F
    if code and bus.protocol == 2.0:
        raise BusError(f"ID {id_} refused {name} = {value}: {ERRORS2.get(code, hex(code))}")
    if status.error and bus.protocol == 1.0:
        raise BusError(f"ID {id_} refused {name} = {value} (error bits 0x{status.error:02x})")
