"""Dynamixel packets as the e-Manual defines them, Protocol 1.0 and 2.0.

The simulator's own implementation, shared with nothing else: `hw` speaks the
protocol through dynamixel-sdk, and sharing packet code between the two ends
would hide exactly the mistakes the simulator is there to catch. (Both ends
take the CRC from one library, fastcrc; tests/sim/test_protocol.py and
tests/hw/test_packet_handler.py hold each to the SDK's own CRC.)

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

from typing import NamedTuple

from fastcrc.crc16 import umts as crc16_umts

HEADER2 = b"\xff\xff\xfd\x00"
HEADER1 = b"\xff\xff"
STATUS = 0x55
BROADCAST = 0xFE


def crc16(data: bytes, crc: int = 0) -> int:
    """CRC-16 of Protocol 2.0 (polynomial 0x8005, init 0, no reflection, no final xor),
    which is CRC-16/UMTS: fastcrc's, compiled, as every instruction packet's check
    pays it (a table in Python costs many times more). `crc`: the CRC of the bytes
    before `data`, to go on from there."""
    return crc16_umts(data, crc)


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
