"""The Protocol 2.0 packet handler hw uses: dynamixel-sdk's, with two of its
methods fixed or made lean (the bytes on the wire are the SDK's, bit for bit).

- `addStuffing`: the SDK's builds the stuffed packet as a new list and rebinds
  it, so its caller (txPacket) never sees it and sends the packet unstuffed.
  Here the caller's list is changed in place. A packet with nothing to stuff
  (every control-loop packet but a rare one) is left alone without the SDK's
  1,024-item scratch list and byte-by-byte scan.
- `updateCRC`: the SDK's builds its 256-entry table as a list on every call,
  three times a control cycle, and steps byte by byte in Python; here fastcrc's
  CRC-16/UMTS, which is Protocol 2.0's, computes it in compiled code.

CRC-16 of Protocol 2.0: polynomial 0x8005, initial value 0, not reflected, no
final XOR, over every byte from the header to the last parameter.
"""

from __future__ import annotations

import dynamixel_sdk as dxl
from fastcrc.crc16 import umts as crc16_umts

STUFFED = b"\xff\xff\xfd"  # a header inside a packet's body gets an extra FD after it
LENGTH_L, LENGTH_H = 5, 6  # where the packet's length field is (the SDK's PKT_LENGTH_*)


class StuffingPacketHandler(dxl.Protocol2PacketHandler):
    """Protocol 2.0 handler whose txPacket really sends the stuffed packet, and whose
    CRC is compiled (see the module docstring)."""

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
        return crc16_umts(bytes(data_blk_ptr[:data_blk_size]), crc_accum)
