"""`puppet table read|write`, `puppet reboot`, `puppet factory-reset`: one servo's control
table by item name (hw.items), as Dynamixel Wizard offers it.

    puppet table read 3 --port /dev/ttyUSB0                 # the whole table
    puppet table read 3 present_temperature id --port ...
    puppet table write 3 return_delay_time=0 --port ... [--torque-off]
    puppet reboot 3 --port ...
    puppet factory-reset 3 --keep-id-and-baud --port ... [--yes]

--port sim talks to the marionette's simulated bus. A write is checked before
anything is sent: an unknown item, a read-only one, a value out of the item's
range, or an EEPROM item while the torque is on (--torque-off turns it off first)
is one line and exit 2.
"""

from __future__ import annotations

import argparse

from rich.table import Table

import hw
from hw.items import check_write, read_items

from ..description import DescriptionError
from .common import UsageError, load_checked, out

RESETS = {"all": 0xFF, "keep-id": 0x01, "keep-id-and-baud": 0x02}


def add_commands(commands) -> None:
    """The parsers of table, reboot and factory-reset."""
    table = commands.add_parser("table", help="read or write one servo's control-table items")
    actions = table.add_subparsers(dest="action", required=True, metavar="ACTION")
    read = actions.add_parser("read", help="items by name, with value, unit and access")
    read.add_argument("id", type=int, help="the servo's ID")
    read.add_argument("items", nargs="*", metavar="ITEM", help="default: the whole table")
    write = actions.add_parser("write", help="ITEM=VALUE ..., each checked before sending")
    write.add_argument("id", type=int, help="the servo's ID")
    write.add_argument("items", nargs="+", metavar="ITEM=VALUE")
    write.add_argument("--torque-off", action="store_true", help="turn torque off first")
    reboot = commands.add_parser("reboot", help="reboot one servo (clears a hardware error)")
    reboot.add_argument("id", type=int, help="the servo's ID")
    reset = commands.add_parser("factory-reset", help="one servo's items back to the factory's")
    reset.add_argument("id", type=int, help="the servo's ID")
    keep = reset.add_mutually_exclusive_group()
    keep.add_argument("--keep-id", action="store_true", help="all but the ID")
    keep.add_argument("--keep-id-and-baud", action="store_true", help="all but ID and baud rate")
    reset.add_argument("--yes", action="store_true", help="no confirmation prompt")
    for parser in (read, write, reboot, reset):
        parser.add_argument("--port", required=True, help='a device path, or "sim"')
        parser.add_argument("--baudrate", type=int, default=1_000_000, help="default 1000000")
        parser.add_argument("--protocol", type=float, choices=(1.0, 2.0), default=2.0)


def _bus(args: argparse.Namespace) -> hw.Bus:
    if not 0 <= args.id <= 253:
        raise DescriptionError(f"ID {args.id} is out of range 0-253")
    port = args.port
    if port == "sim":
        from ..control.wiring import sim_bus

        port = sim_bus(load_checked("marionette"), clock="virtual").port_handler()
    bus = hw.Bus(port, baudrate=args.baudrate, protocol=args.protocol)
    bus.open()
    return bus


def cmd_table(args: argparse.Namespace) -> int:

    bus = _bus(args)
    try:
        model = bus.model(args.id)
        if args.action == "read":
            values = read_items(bus, args.id, args.items)
            out.print(_table(args.id, model, values))
            return 0
        wanted = [_pair(text) for text in args.items]
        torque = read_items(bus, args.id, ["torque_enable"])[0].value
        if args.torque_off and torque:
            checked = [(n, check_write(model, n, v, False), v) for n, v in wanted]
            bus.write("torque_enable", {args.id: 0})
        else:
            checked = [(n, check_write(model, n, v, bool(torque)), v) for n, v in wanted]
        for name, _, value in checked:
            if name == "id" and value != args.id and bus.ping(value) is not None:
                raise hw.BusError(f"ID {value} is taken: another servo answers at it")
        _write_all(bus, args.id, checked)
        return 0
    finally:
        bus.close()


def _write_all(bus: hw.Bus, id_: int, checked) -> None:
    """Write and read back each item; the ID, then the Baud Rate, last: after them the
    servo answers elsewhere (the next read goes to the new ID; no read after a new
    baud rate)."""
    order = {"id": 1, "baud_rate": 2}
    for name, _, value in sorted(checked, key=lambda c: order.get(c[0], 0)):
        before = read_items(bus, id_, [name])[0].value
        bus.write(name, {id_: value})
        if name == "baud_rate":
            print(f"ID {id_} {name}: {before} -> {value} (it answers at that rate now)")
            return
        if name == "id":
            id_ = value
        after = read_items(bus, id_, [name])[0].value
        print(f"ID {id_} {name}: {before} -> {after}")


def _pair(text: str) -> tuple[str, int]:
    name, equals, value = text.partition("=")
    if not equals or not name:
        raise DescriptionError(f"{text!r}: give ITEM=VALUE, e.g. return_delay_time=0")
    try:
        return name.strip(), int(value, 0)
    except ValueError:
        raise DescriptionError(f"{text!r}: the value must be a whole number (raw units)") from None


def _table(id_: int, model: hw.ServoModel, values) -> Table:
    table = Table(title=f"ID {id_}: {model.name}")
    for column in ("item", "address", "value", "unit", "access", "area"):
        table.add_column(column, justify="right" if column in ("address", "value") else "left")
    for v in values:
        area = "EEPROM" if v.eeprom else "RAM"
        table.add_row(v.name, str(v.item.address), str(v.value), v.item.unit, v.item.access, area)
    return table


def cmd_reboot(args: argparse.Namespace) -> int:
    bus = _bus(args)
    try:
        model = bus.model(args.id)
        if bus.reboot(args.id) is None:
            raise hw.BusError(f"ID {args.id} did not answer the reboot")
        print(f"rebooted ID {args.id} ({model.name})")
        return 0
    finally:
        bus.close()


def cmd_factory_reset(args: argparse.Namespace) -> int:
    kept = "keep-id-and-baud" if args.keep_id_and_baud else "keep-id" if args.keep_id else "all"
    bus = _bus(args)
    try:
        model = bus.model(args.id)
        if kept != "all" and not bus.protocol.factory_reset_options:
            raise UsageError("Protocol 1.0's Factory Reset resets everything: drop --keep-*")
        after = {"all": "ID 1 at 57600 bps", "keep-id": f"ID {args.id}, baud rate reset",
                 "keep-id-and-baud": f"ID {args.id} at {args.baudrate} bps"}[kept]  # fmt: skip
        if not args.yes:
            answer = input(f"factory-reset ID {args.id} ({model.name}), after it: {after}? [y/N] ")
            if answer.strip().lower() not in ("y", "yes"):
                print("not reset")
                return 1
        if bus.factory_reset(args.id, RESETS[kept]) is None:
            raise hw.BusError(f"ID {args.id} did not answer the factory reset")
        print(f"factory-reset ID {args.id} ({model.name}): {after}")
        return 0
    finally:
        bus.close()
