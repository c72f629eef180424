"""hw.assign: a servo fresh from the box given the ID, baud rate and protocol its puppet
wants, one servo at a time (what `puppet setup` walks through).

find_lone looks for the one servo on the bus that is not already set up, at every
baud rate and protocol its model supports: a Protocol 2.0 broadcast ping at each
baud rate, then a unicast ping of each ID that answered and of ID 1 (where two
fresh servos would both answer: their status packets collide, which a broadcast
ping drops silently); Protocol 1.0 models are pinged ID by ID. assign then writes,
torque off and in this order, each checked before the next: the ID (the servo
answers at the new one and no longer at the old), the Baud Rate (it answers at
the new rate), the Protocol Type. So a step cut short leaves the servo where the
last verified write put it, never half-written.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass

import dynamixel_sdk as dxl

from .bus import Bus
from .errors import BusError
from .models import ServoModel, model_name
from .protocol import DEFAULT_PROTOCOL, protocol_for

FACTORY_ID = 1


@dataclass(frozen=True)
class Place:
    """Where a servo answers: ID, baud rate (bps), protocol."""

    id: int
    baudrate: int
    protocol: float

    def __str__(self) -> str:
        text = f"ID {self.id} @ {self.baudrate}"
        protocol = protocol_for(self.protocol)
        return text if protocol is DEFAULT_PROTOCOL else f"{text} (Protocol {protocol})"


class AssignError(BusError):
    """A step of the setup that cannot go on as things are; `kind`: "none" (no new
    servo answers), "several" (more than one does), "model" (the wrong model) or
    "write" (a write was refused or not verified)."""

    def __init__(self, kind: str, message: str) -> None:
        super().__init__(message)
        self.kind = kind


def baud_value(model: ServoModel, bps: int) -> int:
    """The Baud Rate item's value that selects `bps`; BusError if none does."""
    if not model.supports_baudrate(bps):
        raise BusError(f"{model.name} cannot run at {bps} bps")
    if model.baud_rates:  # a table of values (X-series), else 2 Mbps / (value + 1)
        return model.baud_rates.index(bps)
    return round(2_000_000 / bps) - 1


def find_lone(
    port: str | dxl.PortHandler, model: ServoModel, known: Iterable[Place] = (),
    first: Iterable[int] = (), progress: Callable[[int, float], None] | None = None,
) -> Place:  # fmt: skip
    """Where the one servo that is not in `known` (set up already) answers; AssignError
    if none does, if more than one does, or if it is not a `model`.

    The baud rates in `first` (the bus's, say) and the factory's 57600 are searched
    whole (every ID); where a new servo answers there, the model's other rates are
    only pinged at ID 1 and its ID, since a whole search of one costs a second
    (the broadcast ping's window), seconds at 9600 bps. Protocol 1.0 is searched
    only when 2.0 finds nothing. progress(baud rate, protocol) as each is tried."""
    known = set(known)
    found: list[tuple[Place, int]] = []
    collided: list[Place] = []
    # a model with a Protocol Type item may have been set to the other protocol
    protocols = (2.0, 1.0) if "protocol_type" in model.items else (model.protocol,)
    for protocol in protocols:
        rates = model.baud_rates if protocol_for(protocol).broadcast_ping else _p1_rates(model)
        whole = [b for b in (57600, *first) if b in rates]
        rates = list(dict.fromkeys(whole + list(rates)))
        for bps in rates:
            if progress is not None:
                progress(bps, protocol)
            ids = None if bps in whole or not found else {FACTORY_ID, *(p.id for p, _ in found)}
            hits, garbled = _answering(port, bps, protocol, ids)
            found += [(p, n) for p, n in hits if p not in known]
            collided += [p for p in garbled if p not in known]
        if found or collided:
            break
    return _the_one(model, found, collided)


def _the_one(model: ServoModel, found: list, collided: list) -> Place:
    if collided:
        where = ", ".join(str(p) for p in collided)
        raise AssignError(
            "several", f"more than one servo answers at {where} (their replies collide)"
        )
    if len(found) > 1:
        where = ", ".join(f"{model_name(n)} at {p}" for p, n in found)
        raise AssignError("several", f"{len(found)} new servos answer: {where}")
    if not found:
        raise AssignError("none", "no new servo answers at any baud rate")
    place, number = found[0]
    if number != model.number:
        raise AssignError(
            "model", f"the servo at {place} is a {model_name(number)}, not a {model.name}"
        )
    return place


def _p1_rates(model: ServoModel) -> list[int]:
    """The Protocol 1.0 baud rates worth a scan, ID by ID (each silent ID costs a
    timeout): the factory's 57600 and 1 Mbps, where the model has them."""
    return [bps for bps in (57600, 1_000_000) if model.supports_baudrate(bps)]


def _answering(port, bps: int, protocol: float, ids=None):
    """(places answering, with model numbers; places where answers collide) at one
    baud rate and protocol: at `ids`, or wherever a servo answers (None)."""
    bus = Bus(port, baudrate=bps, protocol=protocol)
    try:
        try:
            bus.open()
            bus.set_baudrate(bps)
        except BusError:  # a rate the port cannot run (the SDK's 4.5 Mbps): nobody to hear
            return [], []
        if ids is not None:
            pinged = ids
        elif bus.protocol.broadcast_ping:
            pinged = set(bus.broadcast_ping()) | {FACTORY_ID}
        else:
            pinged = range(bus.protocol.top_id + 1)
        hits, garbled = [], []
        for id_ in sorted(pinged):
            number = bus.ping(id_)
            if bus.garbled:
                garbled.append(Place(id_, bps, protocol))
            elif number is not None:
                hits.append((Place(id_, bps, protocol), number))
        return hits, garbled
    finally:
        if not isinstance(port, dxl.PortHandler):
            bus.close()


def assign(port: str | dxl.PortHandler, model: ServoModel, at: Place, to: Place) -> Place:
    """Move the servo answering at `at` to `to` (torque off first), each write verified
    before the next (module docstring); the place it answers at after. AssignError
    ("write") naming the write that failed."""
    top = protocol_for(to.protocol).top_id
    if not 0 <= to.id <= top:
        raise AssignError("write", f"ID {to.id} is out of range 0-{top}")
    bus = Bus(port, baudrate=at.baudrate, protocol=at.protocol)
    bus.open()
    try:
        bus.set_baudrate(at.baudrate)
        _write(bus, model, at.id, "torque_enable", 0)
        now = at
        if to.id != at.id:
            _write(bus, model, at.id, "id", to.id)
            if bus.ping(to.id, attempts=3) != model.number or bus.ping(at.id) is not None:
                raise AssignError("write", f"the ID write ({at} -> ID {to.id}) did not take")
            now = Place(to.id, at.baudrate, at.protocol)
        if to.baudrate != at.baudrate:
            _write(bus, model, now.id, "baud_rate", baud_value(model, to.baudrate))
            bus.set_baudrate(to.baudrate)
            if bus.ping(now.id, attempts=3) != model.number:
                raise AssignError("write", f"the servo does not answer at {to.baudrate} bps")
            now = Place(now.id, to.baudrate, at.protocol)
    finally:
        if not isinstance(port, dxl.PortHandler):
            bus.close()
    if to.protocol != now.protocol:
        now = _switch_protocol(port, model, now, to.protocol)
    return now


def _switch_protocol(port, model: ServoModel, at: Place, protocol: float) -> Place:
    if "protocol_type" not in model.items:
        raise AssignError("write", f"{model.name} has no Protocol Type: it speaks {at.protocol}")
    bus = Bus(port, baudrate=at.baudrate, protocol=at.protocol)
    bus.open()
    try:
        bus.set_baudrate(at.baudrate)
        _write(bus, model, at.id, "protocol_type", int(protocol))
    finally:
        if not isinstance(port, dxl.PortHandler):
            bus.close()
    check = Bus(port, baudrate=at.baudrate, protocol=protocol)
    check.open()
    try:
        check.set_baudrate(at.baudrate)
        if check.ping(at.id, attempts=3) != model.number:
            raise AssignError("write", f"the servo does not answer in Protocol {protocol}")
    finally:
        if not isinstance(port, dxl.PortHandler):
            check.close()
    return Place(at.id, at.baudrate, protocol)


def _write(bus: Bus, model: ServoModel, id_: int, name: str, value: int) -> None:
    bus.models[id_] = model
    try:
        bus.write(name, {id_: value})
    except BusError as error:
        raise AssignError("write", str(error)) from None
