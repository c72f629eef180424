"""hw.protocol: Dynamixel Protocol 1.0 and 2.0 as objects.

A Bus picks one when it is made (`protocol_for`) and asks it everything that
differs between the two: how an instruction packet is laid out and a status
packet read back (a CRC-error status has no data; the SDK would slice it anyway),
what the ERR byte refuses, how many bytes a sync write adds, and what the protocol
has at all (Sync Read, Fast Sync Read, broadcast Ping, Reboot, Factory Reset
options). Values are little-endian; IDs, addresses and sizes are the e-Manual's.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import dynamixel_sdk as dxl

from .errors import BusError
from .packet_handler import StuffingPacketHandler
from .state import BLOCK1, BLOCK2, ServoState, decode1, decode2
from .status import ALERT, Status

if TYPE_CHECKING:  # hints only: mapping asks this module for the protocol's ID range
    from .mapping import ServoSpec


class Protocol:
    """What one protocol's packets look like and what it supports (the e-Manual's
    "Protocol 1.0" and "Protocol 2.0" pages). Subclasses fill in the facts."""

    version: float
    top_id: int  # the highest ID a servo can be given (the rest are broadcast/reserved)
    sync_overhead: int  # bytes a sync write adds to its data: header, ID, length, CRC...
    sync_read: bool  # a Sync Read instruction (else reads go one by one)
    fast_sync_read: bool  # Fast Sync Read: every servo's data in one status packet
    broadcast_ping: bool  # a Ping to the broadcast ID that every servo answers
    reboot: bool  # a Reboot instruction, which clears a hardware error
    torque_locks_eeprom: bool  # EEPROM items refuse writes while Torque Enable is 1
    factory_reset_options: bool  # Factory Reset can keep the ID, or the ID and baud rate
    state_block: tuple[int, int]  # (address, size) of the one read that hw.ServoState needs

    def __str__(self) -> str:
        return f"{self.version}"

    def __repr__(self) -> str:
        return f"Protocol {self.version}"

    def handler(self) -> dxl.PacketHandler:
        """A dynamixel-sdk packet handler for this protocol."""
        raise NotImplementedError

    def ping(self, handler, port, id_: int) -> tuple[int | None, bool]:
        """(model number or None, whether an answer came that was no status packet)."""
        raise NotImplementedError

    def read(self, handler, port, id_: int, address: int, size: int) -> Status | None:
        """One Read instruction; None unless the status packet carries `size` bytes."""
        raise NotImplementedError

    def crc_error(self, error: int) -> bool:
        """Whether the ERR byte says the instruction packet arrived corrupted."""
        raise NotImplementedError

    def refusal(self, error: int) -> str | None:
        """What the ERR byte refuses, or None if the instruction was done."""
        raise NotImplementedError

    def factory_reset(self, handler, port, id_: int, option: int) -> tuple[int, int]:
        """The Factory Reset instruction: (SDK result, ERR byte)."""
        raise NotImplementedError

    def status_of(self, packet: list[int], size: int) -> tuple[int, Status] | None:
        """(ID, Status) of a received status packet carrying `size` bytes, else None."""
        raise NotImplementedError

    def decode_state(self, spec: ServoSpec, status: Status, load_max: float) -> ServoState:
        """ServoState from the `state_block` read (load_max: the load scale, mA or 1)."""
        raise NotImplementedError


class Protocol2(Protocol):
    """Protocol 2.0 (X-series, MX with firmware 2.0): CRC-16, byte stuffing, 4-byte
    header FF FF FD 00, an ERR byte whose low 7 bits number the refusal."""

    version = 2.0
    top_id = 252
    sync_overhead = 14  # header 4, ID, length 2, instruction, address 2, size 2, CRC 2
    sync_read = fast_sync_read = broadcast_ping = reboot = torque_locks_eeprom = True
    factory_reset_options = True
    state_block = BLOCK2
    REFUSALS = {
        1: "result fail",
        2: "instruction error",
        3: "CRC error",
        4: "data range error",
        5: "data length error",
        6: "data limit error",
        7: "access error",
    }

    def handler(self) -> dxl.PacketHandler:
        return StuffingPacketHandler()

    def ping(self, handler, port, id_: int) -> tuple[int | None, bool]:
        packet = [0xFF, 0xFF, 0xFD, 0, id_, 3, 0, dxl.INST_PING, 0, 0]
        status, result, _ = handler.txRxPacket(port, packet)
        garbled = result == dxl.COMM_RX_CORRUPT
        if result != dxl.COMM_SUCCESS or (status[5] | status[6] << 8) != 7:
            return None, garbled
        return status[9] | status[10] << 8, garbled

    def read(self, handler, port, id_: int, address: int, size: int) -> Status | None:
        packet = [0xFF, 0xFF, 0xFD, 0, id_, 7, 0, dxl.INST_READ]
        packet += [address & 0xFF, address >> 8, size & 0xFF, size >> 8, 0, 0]
        status, result, _ = handler.txRxPacket(port, packet)
        if result != dxl.COMM_SUCCESS or (status[5] | status[6] << 8) != size + 4:
            return None
        return Status(status[8], bytes(status[9 : 9 + size]))

    def crc_error(self, error: int) -> bool:
        return error & ~ALERT == 3

    def refusal(self, error: int) -> str | None:
        number = error & ~ALERT
        return self.REFUSALS.get(number, f"error {number}") if number else None

    def factory_reset(self, handler, port, id_: int, option: int) -> tuple[int, int]:
        return handler.factoryReset(port, id_, option)

    def status_of(self, packet: list[int], size: int) -> tuple[int, Status] | None:
        if (packet[5] | packet[6] << 8) != size + 4:
            return None
        return packet[4], Status(packet[8], bytes(packet[9 : 9 + size]))

    def decode_state(self, spec: ServoSpec, status: Status, load_max: float) -> ServoState:
        return decode2(spec, status, load_max)


class Protocol1(Protocol):
    """Protocol 1.0 (AX, MX, RX): a one-byte checksum, a 2-byte header FF FF, an ERR
    byte of flags, no Sync Read (an MX has Bulk Read), no Reboot."""

    version = 1.0
    top_id = 253
    sync_overhead = 8  # header 2, ID, length, instruction, address, size, checksum
    sync_read = fast_sync_read = broadcast_ping = reboot = torque_locks_eeprom = False
    factory_reset_options = False
    state_block = BLOCK1
    REFUSALS = {
        0x02: "angle limit error",
        0x08: "range error",
        0x10: "checksum error",
        0x40: "instruction error",
    }

    def handler(self) -> dxl.PacketHandler:
        return dxl.Protocol1PacketHandler()

    def ping(self, handler, port, id_: int) -> tuple[int | None, bool]:
        _, result, _ = handler.txRxPacket(port, [0xFF, 0xFF, id_, 2, dxl.INST_PING, 0])
        garbled = result == dxl.COMM_RX_CORRUPT
        if result != dxl.COMM_SUCCESS:
            return None, garbled
        model = self.read(handler, port, id_, 0, 2)  # a 1.0 Ping carries no model number
        return (None if model is None else model.value()), garbled

    def read(self, handler, port, id_: int, address: int, size: int) -> Status | None:
        packet = [0xFF, 0xFF, id_, 4, dxl.INST_READ, address, size, 0]
        status, result, _ = handler.txRxPacket(port, packet)
        if result != dxl.COMM_SUCCESS or status[3] != size + 2:
            return None
        return Status(status[4], bytes(status[5 : 5 + size]))

    def crc_error(self, error: int) -> bool:
        return bool(error & 0x10)

    def refusal(self, error: int) -> str | None:
        bits = [name for bit, name in self.REFUSALS.items() if error & bit]
        return ", ".join(bits) or None

    def factory_reset(self, handler, port, id_: int, option: int) -> tuple[int, int]:
        return handler.factoryReset(port, id_)  # 1.0 has no option: everything resets

    def status_of(self, packet: list[int], size: int) -> tuple[int, Status] | None:
        if packet[3] != size + 2:
            return None
        return packet[2], Status(packet[4], bytes(packet[5 : 5 + size]))

    def decode_state(self, spec: ServoSpec, status: Status, load_max: float) -> ServoState:
        return decode1(spec, status)


PROTOCOLS: dict[float, Protocol] = {1.0: Protocol1(), 2.0: Protocol2()}
DEFAULT_PROTOCOL = PROTOCOLS[2.0]  # what every X-series servo speaks from the box


def protocol_for(version: float | Protocol) -> Protocol:
    """The Protocol object of a version (1.0 or 2.0); BusError naming it otherwise."""
    if isinstance(version, Protocol):
        return version
    try:
        return PROTOCOLS[float(version)]
    except (KeyError, TypeError, ValueError):
        raise BusError(f"protocol {version!r} is not 1.0 or 2.0") from None
