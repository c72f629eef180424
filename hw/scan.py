"""hw.scan: find every servo on a port, over baud rates and protocols.

Protocol 2.0 uses one broadcast ping per baud rate; Protocol 1.0 has none, so
each ID is pinged in turn (on a real bus that is one timeout per silent ID).
`progress(done, total)` is called after each step, for a progress bar.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass

import dynamixel_sdk as dxl

from .bus import Bus
from .models import model_name
from .protocol import protocol_for

BAUDRATES = (57600, 1_000_000, 115200, 2_000_000, 3_000_000, 4_000_000, 9600)
FIRMWARE1 = 2  # Firmware Version address on AX / MX


@dataclass(frozen=True)
class FoundServo:
    id: int
    model: str
    model_number: int
    firmware: int
    baudrate: int
    protocol: float


def scan(
    port: str | dxl.PortHandler,
    *,
    baudrates: Iterable[int] = BAUDRATES,
    protocols: Iterable[float] = (2.0, 1.0),
    ids: Iterable[int] = range(253),
    progress: Callable[[int, int], None] | None = None,
    announce: Callable[[int, float], None] | None = None,
) -> list[FoundServo]:
    """Every servo that answers, by baud rate, protocol and ID. announce(baudrate,
    protocol) is called as each of them begins (for a log where no bar can be drawn)."""
    baudrates, protocols, ids = list(baudrates), list(protocols), list(ids)
    steps = [(b, p) for b in baudrates for p in protocols]
    total = sum(1 if protocol_for(p).broadcast_ping else len(ids) for _, p in steps)
    done, found = 0, []
    buses: dict[float, Bus] = {}
    try:
        for baudrate, protocol in steps:
            if announce:
                announce(baudrate, protocol)
            bus = buses.get(protocol) or Bus(port, baudrate=baudrate, protocol=protocol)
            buses[protocol] = bus
            bus.open()
            bus.set_baudrate(baudrate)
            if bus.protocol.broadcast_ping:
                found += _scan2(bus, set(ids))
                done += 1
                if progress:
                    progress(done, total)
                continue
            for id_ in ids:
                found += _scan1(bus, id_)
                done += 1
                if progress:
                    progress(done, total)
    finally:
        if not isinstance(port, dxl.PortHandler):
            for bus in buses.values():
                bus.close()
    return sorted(found, key=lambda s: (s.id, s.baudrate, s.protocol))


def _scan2(bus: Bus, ids: set[int]) -> list[FoundServo]:
    return [
        FoundServo(id_, model_name(number), number, firmware, bus.baudrate, 2.0)
        for id_, (number, firmware) in sorted(bus.broadcast_ping().items())
        if id_ in ids
    ]


def _scan1(bus: Bus, id_: int) -> list[FoundServo]:
    if id_ > bus.protocol.top_id:
        return []
    number = bus.ping(id_)
    if number is None:
        return []
    status = bus.read_at(id_, FIRMWARE1, 1)
    firmware = status.data[0] if status else 0
    return [FoundServo(id_, model_name(number), number, firmware, bus.baudrate, 1.0)]
