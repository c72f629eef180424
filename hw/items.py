"""hw.items: one servo's control-table items by their e-Manual names (snake case), read
and written by name, each write checked against the item's access and range and,
for an EEPROM item, the torque, before anything is sent."""

from __future__ import annotations

from dataclasses import dataclass

from .bus import Bus
from .errors import BusError
from .models import Item, ServoModel


@dataclass(frozen=True)
class ItemValue:
    """An item's name, definition and raw value as read."""

    name: str
    item: Item
    value: int
    eeprom: bool


def item_of(model: ServoModel, name: str) -> Item:
    """The item called `name`; BusError listing the model's items."""
    item = model.items.get(name)
    if item is None:
        known = ", ".join(sorted(model.items))
        raise BusError(f"{model.name} has no item {name!r} (its items: {known})")
    return item


def read_items(bus: Bus, id_: int, names=None) -> list[ItemValue]:
    """The items `names` (default: the whole table, by address) of the servo at `id_`,
    as it reads them; BusError if it stops answering."""
    model = bus.model(id_)
    names = list(names) if names else sorted(model.items, key=lambda n: model.items[n].address)
    out = []
    for name in names:
        item = item_of(model, name)
        got = bus.read(name, id_)
        if id_ not in got:
            raise BusError(f"ID {id_} did not answer the read of {name}")
        out.append(ItemValue(name, item, got[id_], model.is_eeprom(name)))
    return out


def check_write(model: ServoModel, name: str, value: int, torque_on: bool) -> Item:
    """The item to write `value` (raw) to; BusError (nothing sent) if it is unknown,
    read-only, out of its range or its size, or EEPROM while the torque is on."""
    item = item_of(model, name)
    if not item.writable:
        raise BusError(f"{name} is read-only")
    low, high = item.bounds
    if not low <= value <= high:
        raise BusError(f"{name} = {value} is out of its range {low}..{high}")
    if model.is_eeprom(name) and torque_on:
        raise BusError(
            f"{name} is an EEPROM item, written only with torque off: turn it off "
            "(torque_enable=0, or give --torque-off)"
        )
    return item
