"""The Protocol 2.0 packet handler hw uses: dynamixel-sdk's, with two of its
methods fixed or made lean (the bytes on the wire are the SDK's, bit for bit).

- `addStuffing`: the SDK's builds the stuffed packet as a new list and rebinds
  it, so its caller (txPacket) never sees it and sends the packet unstuffed.
  Here the caller's list is changed in place. A packet with nothing to stuff
  (every control-loop packet but a rare one) is left alone without the SDK's
  1,024-item scratch list and byte-by-byte scan.
- `updateCRC`: the SDK's builds its 256-entry table as a list on every call,
  three times a control cycle, and steps byte by byte; here a table of two-byte
  steps is built once (on the first packet: 65,536 entries, 60-90 ms) and the
  bytes are taken in pairs, half the Python steps (18 -> 9 us for a 152-byte
  fast read reply).

CRC-16 of Protocol 2.0: polynomial 0x8005, initial value 0, not reflected,
over every byte from the header to the last parameter.
"""

from __future__ import annotations

import functools
import struct

import dynamixel_sdk as dxl

STUFFED = b"\xff\xff\xfd"  # a header inside a packet's body gets an extra FD after it
LENGTH_L, LENGTH_H = 5, 6  # where the packet's length field is (the SDK's PKT_LENGTH_*)


def _crc_table() -> tuple[int, ...]:
    """The CRC register after one byte that enters it as its top byte."""
    table = []
    for top in range(256):
        register = top << 8
        for _ in range(8):
            register = (register << 1) ^ 0x8005 if register & 0x8000 else register << 1
        table.append(register & 0xFFFF)
    return tuple(table)


CRC_TABLE = _crc_table()


@functools.cache
def _crc_table16() -> tuple[int, ...]:
    """The CRC register after two whole bytes: a 16-bit CRC shifts its register out in
    16 bits, so crc' = T16[crc ^ (b0 << 8 | b1)]."""
    table, step = [], CRC_TABLE
    for word in range(1 << 16):
        crc = ((word << 8) ^ step[(word >> 8) & 0xFF]) & 0xFFFF
        table.append(((crc << 8) ^ step[(crc >> 8) & 0xFF]) & 0xFFFF)
    return tuple(table)


class StuffingPacketHandler(dxl.Protocol2PacketHandler):
    """Protocol 2.0 handler whose txPacket really sends the stuffed packet, with a
    CRC table built once (see the module docstring)."""

    def addStuffing(self, packet: list[int]) -> list[int]:  # noqa: N802 (the SDK's name)
        # The SDK looks for FF FF FD whose FD is at the instruction or after it, up to
        # the last parameter: the pattern starts at the length field at the earliest.
        length = packet[LENGTH_L] | packet[LENGTH_H] << 8
        if STUFFED not in bytes(packet[LENGTH_L : LENGTH_L + length]):
            return packet  # the SDK would copy every byte back where it was
        stuffed = super().addStuffing(packet)
        if stuffed is not packet:
            packet[:] = stuffed  # the SDK rebinds a new list and its caller never sees it
        return packet

    def updateCRC(self, crc_accum: int, data_blk_ptr: list[int], data_blk_size: int) -> int:  # noqa: N802
        even = data_blk_size & ~1
        pairs = _crc_table16()
        for (word,) in struct.iter_unpack(">H", bytes(data_blk_ptr[:even])):
            crc_accum = pairs[crc_accum ^ word]
        if even != data_blk_size:
            last = data_blk_ptr[even]
            crc_accum = ((crc_accum << 8) ^ CRC_TABLE[((crc_accum >> 8) ^ last) & 0xFF]) & 0xFFFF
        return crc_accum
