"""Dynamixel packets as the e-Manual defines them, Protocol 1.0 and 2.0.

The simulator's own implementation, shared with nothing else: `hw` speaks the
protocol through dynamixel-sdk, and sharing packet code between the two ends
would hide exactly the mistakes the simulator is there to catch.

Protocol 2.0 instruction packet:
    FF FF FD 00 | ID | LEN_L LEN_H | INST | params | CRC_L CRC_H
LEN = stuffed len(params) + 3; a status packet has INST 0x55 and an ERR byte
before its params (LEN = len(params) + 4). CRC-16 (polynomial 0x8005, init 0,
not reflected) covers every byte from the header to the last param. Inside
the body (ID to the last param) every FF FF FD is sent as FF FF FD FD.

Protocol 1.0 packet:
    FF FF | ID | LEN | INST or ERR | params | CHK,   LEN = len(params) + 2,
    CHK = ~(ID + LEN + INST + sum(params)) & 0xFF.
"""

from __future__ import annotations

import functools
import struct
from typing import NamedTuple

HEADER2 = b"\xff\xff\xfd\x00"
HEADER1 = b"\xff\xff"
STATUS = 0x55
BROADCAST = 0xFE


def _crc_table() -> list[int]:
    table = []
    for byte in range(256):
        crc = byte << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x8005) if crc & 0x8000 else crc << 1
        table.append(crc & 0xFFFF)
    return table


_CRC_TABLE = _crc_table()


def _crc_table16() -> list[int]:
    """The CRC register after two whole bytes: a 16-bit CRC shifts its register out in
    16 bits, so crc' = T16[crc ^ (b0 << 8 | b1)], half the Python steps of T8."""
    table = []
    for word in range(1 << 16):
        crc = ((word << 8) ^ _CRC_TABLE[(word >> 8) & 0xFF]) & 0xFFFF
        table.append(((crc << 8) ^ _CRC_TABLE[(crc >> 8) & 0xFF]) & 0xFFFF)
    return table


# At import (60 ms), not at the first packet: a servo on the real clock must answer
# its first ping within the host's timeout.
_CRC_TABLE16 = _crc_table16()


@functools.lru_cache(maxsize=4096)  # status packets repeat while servos hold still
def crc16(data: bytes, crc: int = 0) -> int:
    """CRC-16 of Protocol 2.0 (polynomial 0x8005, init 0, no reflection, no final xor).
    `crc`: the CRC of the bytes before `data`, to go on from there."""
    even = len(data) & ~1
    table = _CRC_TABLE16
    for (word,) in struct.iter_unpack(">H", data[:even]):
        crc = table[crc ^ word]
    if even != len(data):
        crc = ((crc << 8) ^ _CRC_TABLE[((crc >> 8) ^ data[-1]) & 0xFF]) & 0xFFFF
    return crc


def stuff(body: bytes) -> bytes:
    """Insert FD after every FF FF FD, so that no header appears inside a body."""
    return body.replace(b"\xff\xff\xfd", b"\xff\xff\xfd\xfd")


def unstuff(body: bytes) -> bytes:
    """Remove the FD that stuffing added after every FF FF FD."""
    return body.replace(b"\xff\xff\xfd\xfd", b"\xff\xff\xfd")


def checksum1(body: bytes) -> int:
    """Protocol 1.0 checksum of ID, LEN, INST/ERR and params."""
    return ~sum(body) & 0xFF


class Packet(NamedTuple):
    """A decoded packet: id, instruction (or STATUS), error byte (status only), params.
    (A NamedTuple: made for every packet the bus carries, at a fraction of a frozen
    dataclass's cost.)"""

    id: int
    instruction: int
    params: bytes = b""
    error: int | None = None


def encode2(packet: Packet) -> bytes:
    """Bytes of a Protocol 2.0 instruction or status packet, stuffed, with its CRC."""
    payload = bytes([packet.instruction])
    if packet.error is not None:
        payload += bytes([packet.error])
    return _frame2(packet.id, payload + packet.params)


def status2(id_: int, error: int, params: bytes) -> bytes:
    """Bytes of a Protocol 2.0 status packet: encode2 of Packet(id_, STATUS, params, error)."""
    return _frame2(id_, bytes((STATUS, error)) + params)


def _frame2(id_: int, payload: bytes) -> bytes:
    body = stuff(payload)
    length = len(body) + 2
    frame = HEADER2 + bytes((id_, length & 0xFF, length >> 8)) + body
    crc = crc16(frame)
    return frame + bytes((crc & 0xFF, crc >> 8))


def encode1(packet: Packet) -> bytes:
    """Bytes of a Protocol 1.0 instruction or status packet, with its checksum."""
    first = packet.error if packet.instruction == STATUS else packet.instruction
    body = bytes([packet.id, len(packet.params) + 2, first]) + packet.params
    return HEADER1 + body + bytes([checksum1(body)])


class ProtocolError(ValueError):
    """A packet whose length, CRC or checksum does not add up."""


def decode2(frame: bytes, *, status: bool = False, verified: bool = False) -> Packet:
    """Decode one whole Protocol 2.0 frame (header to CRC); ProtocolError if corrupt.
    `verified`: the caller has checked the CRC already."""
    if len(frame) < 10 or not frame.startswith(HEADER2):
        raise ProtocolError(f"not a Protocol 2.0 packet: {frame.hex(' ')}")
    length = frame[5] | frame[6] << 8
    if len(frame) != 7 + length:
        raise ProtocolError(f"length field {length} does not match {len(frame) - 7} bytes")
    crc = frame[-2] | frame[-1] << 8
    if not verified and crc16(frame[:-2]) != crc:
        raise ProtocolError(f"bad CRC {crc:04x}, expected {crc16(frame[:-2]):04x}")
    body = unstuff(frame[7:-2])
    if status:
        return Packet(frame[4], body[0], bytes(body[2:]), body[1])
    # tuple.__new__: a NamedTuple's own __new__ is a Python call, for every packet
    return tuple.__new__(Packet, (frame[4], body[0], bytes(body[1:]), None))


def decode1(frame: bytes, *, status: bool = False) -> Packet:
    """Decode one whole Protocol 1.0 frame; ProtocolError if corrupt."""
    if len(frame) < 6 or not frame.startswith(HEADER1) or len(frame) != frame[3] + 4:
        raise ProtocolError(f"not a whole Protocol 1.0 packet: {frame.hex(' ')}")
    if checksum1(frame[2:-1]) != frame[-1]:
        raise ProtocolError(f"bad checksum {frame[-1]:02x}, expected {checksum1(frame[2:-1]):02x}")
    if status:
        return Packet(frame[2], STATUS, bytes(frame[5:-1]), frame[4])
    return Packet(frame[2], frame[4], bytes(frame[5:-1]))
