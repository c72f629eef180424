"""hw's packet handler against dynamixel-sdk's own: the same bytes, always."""

from __future__ import annotations

import dynamixel_sdk as dxl
from hypothesis import given
from hypothesis import strategies as st

from hw.packet_handler import StuffingPacketHandler

# Bodies made of pieces that put headers inside them often: FF FF FD, already
# stuffed FF FF FD FD, lone FF and FD, and any bytes.
PIECES = st.sampled_from([[0xFF, 0xFF, 0xFD], [0xFF, 0xFF, 0xFD, 0xFD], [0xFF], [0xFD]])
BODIES = st.lists(PIECES | st.lists(st.integers(0, 255), max_size=4), max_size=20).map(
    lambda pieces: [byte for piece in pieces for byte in piece]
)


def instruction_packet(id_: int, instruction: int, params: list[int]) -> list[int]:
    """A Protocol 2.0 packet as the SDK builds one before txPacket: header, ID,
    length, instruction, params, room for the CRC."""
    length = len(params) + 3
    return [0xFF, 0xFF, 0xFD, 0x00, id_, length & 0xFF, length >> 8, instruction, *params, 0, 0]


@given(st.lists(st.integers(0, 255), max_size=300), st.data())
def test_crc_is_the_sdks(data: list[int], draw: st.DataObject) -> None:
    size = draw.draw(st.integers(0, len(data)))
    start = draw.draw(st.integers(0, 0xFFFF))
    ours = StuffingPacketHandler().updateCRC(start, data, size)
    assert ours == dxl.Protocol2PacketHandler().updateCRC(start, data, size)


INSTRUCTIONS = st.sampled_from([0x03, 0x83, 0x8A, 0xFF])


@given(st.integers(0, 0xFF), INSTRUCTIONS, BODIES)
def test_stuffing_is_the_sdks_done_in_place(id_: int, instruction: int, params: list[int]) -> None:
    packet = instruction_packet(id_, instruction, params)
    expected = dxl.Protocol2PacketHandler().addStuffing(list(packet))
    returned = StuffingPacketHandler().addStuffing(packet)
    assert returned is packet  # the caller's list: txPacket never sees another
    assert packet == expected


def test_a_body_with_a_header_in_it_is_stuffed_on_the_wire() -> None:
    packet = instruction_packet(1, 0x03, [0x74, 0x00, 0xFF, 0xFF, 0xFD, 0x01])
    StuffingPacketHandler().addStuffing(packet)
    assert packet[7:14] == [0x03, 0x74, 0x00, 0xFF, 0xFF, 0xFD, 0xFD]
    assert packet[5] | packet[6] << 8 == 10  # one byte longer
